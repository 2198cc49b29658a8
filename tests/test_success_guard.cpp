// SuccessGuard (lirf/testing.hpp) forwards what a wrapped world offers, resume() among it.
#include <doctest/doctest.h>

#include "lirf/core/concepts.hpp"
#include "lirf/core/history.hpp"
#include "lirf/testing.hpp"

namespace {

using lirf::testing::MiniDoor;
using lirf::testing::SuccessGuard;

// MiniDoor with a hand-over of its own: resume() swings the slider fully open, which observe()
// on the world as it is would not show. Counts its calls.
struct ReopeningDoor : MiniDoor {
  int resumes = 0;
  Observation resume(lirf::Rng&) {
    ++resumes;
    State s = state();
    s[0] = 1.0;
    return restore(s);
  }
};

const MiniDoor::State shut_and_locked(0.0, 0.0);

template <class E>
concept HasResume = requires(E& e, lirf::Rng& rng) { e.resume(rng); };

}  // namespace

static_assert(lirf::InteractiveEnvironment<SuccessGuard<ReopeningDoor>>);
// The guard offers resume() exactly when the world does, so lirf::resume takes the same branch.
static_assert(HasResume<SuccessGuard<ReopeningDoor>>);
static_assert(!HasResume<SuccessGuard<MiniDoor>>);

TEST_CASE("SuccessGuard forwards resume to a world that has one") {
  lirf::Rng rng(1);
  SuccessGuard<ReopeningDoor> guard;
  guard.restore(shut_and_locked);
  const auto o = lirf::resume(guard, rng);
  CHECK(guard.base().resumes == 1);
  CHECK(o[0] == 1);  // the world's own hand-over, not observe() of the shut door
  CHECK(o == guard.observe());
  CHECK(guard.calls() == 0);  // resuming reads no ground truth
}

TEST_CASE("a history over the guard resumes as it does over the bare world") {
  lirf::Rng rng_bare(2), rng_guarded(2);
  lirf::History<ReopeningDoor, 2> bare;
  lirf::History<SuccessGuard<ReopeningDoor>, 2> guarded;
  bare.restore(shut_and_locked);
  guarded.restore(shut_and_locked);
  const auto step = MiniDoor::Action(0.5f, 0.0f);
  bare.step(step);
  guarded.step(step);
  const auto expected = bare.resume(rng_bare);
  {
    lirf::testing::ArmedScope armed(guarded.base());
    CHECK(guarded.resume(rng_guarded) == expected);
  }
  CHECK(guarded.base().base().resumes == 1);
}

TEST_CASE("SuccessGuard over a world without resume falls back to observe as the world does") {
  lirf::Rng rng(3);
  SuccessGuard<MiniDoor> guard;
  MiniDoor bare;
  guard.restore(shut_and_locked);
  bare.restore(shut_and_locked);
  CHECK(lirf::resume(guard, rng) == lirf::resume(bare, rng));
  CHECK(lirf::resume(guard, rng) == guard.observe());
}
