#pragma once
// Two lanes of work: run(f0, f1) runs f0 on the calling thread and f1 on a worker thread, and
// returns when both are done. Sac uses it to update its twin critics side by side; the work is
// split the same way every time, so results do not depend on which lane finishes first.
//
// The worker starts on the first run() and sleeps between jobs after a short spin (so a second
// process on the same cores is not starved). A copy gets its own worker, started on its first
// run(); nothing is shared. An exception in f1 is rethrown by run() on the calling thread.
#include <atomic>
#include <exception>
#include <thread>
#include <type_traits>
#include <utility>

namespace lirf {

class TwoLanes {
 public:
  TwoLanes() = default;
  TwoLanes(const TwoLanes&) noexcept {}
  TwoLanes& operator=(const TwoLanes&) noexcept { return *this; }
  ~TwoLanes() {
    if (!worker_.joinable()) return;
    state_.store(stop, std::memory_order_release);
    state_.notify_one();
    worker_.join();
  }

  template <class F0, class F1> void run(F0&& f0, F1&& f1) {
    if (!worker_.joinable()) worker_ = std::thread([this] { serve(); });
    job_ = [](void* f) { (*static_cast<std::remove_reference_t<F1>*>(f))(); };
    arg_ = const_cast<void*>(static_cast<const void*>(&f1));
    state_.store(posted, std::memory_order_release);
    state_.notify_one();
    std::exception_ptr mine;
    try {
      f0();
    } catch (...) {
      mine = std::current_exception();
    }
    await(done);
    state_.store(idle, std::memory_order_relaxed);
    if (mine) std::rethrow_exception(mine);
    if (failure_) std::rethrow_exception(std::exchange(failure_, nullptr));
  }

 private:
  enum : int { idle, posted, done, stop };

  // Spin briefly, because a lane's job is short next to a sleep and a wake-up, then sleep until
  // notified.
  int await_change(int from) {
    int s = state_.load(std::memory_order_acquire);
    for (int i = 0; s == from && i < 4000; ++i) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      s = state_.load(std::memory_order_acquire);
    }
    while (s == from) {
      state_.wait(from, std::memory_order_acquire);
      s = state_.load(std::memory_order_acquire);
    }
    return s;
  }
  void await(int target) {
    int s = state_.load(std::memory_order_acquire);
    while (s != target) s = await_change(s);
  }

  void serve() {
    for (;;) {
      int s = state_.load(std::memory_order_acquire);
      while (s == idle || s == done) s = await_change(s);
      if (s == stop) return;
      try {
        job_(arg_);
      } catch (...) {
        failure_ = std::current_exception();
      }
      state_.store(done, std::memory_order_release);
      state_.notify_one();
    }
  }

  std::thread worker_;
  std::atomic<int> state_{idle};
  void (*job_)(void*) = nullptr;
  void* arg_ = nullptr;
  std::exception_ptr failure_;
};

}  // namespace lirf
