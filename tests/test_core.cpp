#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <thread>

#include "lirf/core/action.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/core/lanes.hpp"
#include "lirf/core/random.hpp"

TEST_CASE("Rng gives the same stream for the same seed and another for another seed") {
  lirf::Rng a(42), b(42), c(43);
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal(), y = b.normal();
    CHECK(x == y);
  }
  CHECK(a.uniform() != c.uniform());
}

TEST_CASE("Rng uniform and normal variates have the right moments") {
  lirf::Rng rng(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    CHECK_MESSAGE((u >= 0.0 && u < 1.0), u);
    su += u;
    const double z = rng.normal();
    sn += z;
    sn2 += z * z;
  }
  CHECK(su / n == doctest::Approx(0.5).epsilon(0.01));
  CHECK(sn / n == doctest::Approx(0.0).epsilon(0.01));
  CHECK(sn2 / n == doctest::Approx(1.0).epsilon(0.01));
  int counts[5] = {};
  for (int i = 0; i < 50000; ++i) ++counts[rng.index(5)];
  for (int k : counts) CHECK(k == doctest::Approx(10000).epsilon(0.05));
  CHECK_THROWS_AS(rng.index(0), lirf::Error);
}

TEST_CASE("Error says what and where and the value") {
  try {
    lirf::require(false, "SacConfig", "batch_size must be positive", -3);
    FAIL("require did not throw");
  } catch (const lirf::Error& e) {
    CHECK(std::string(e.what()) == "SacConfig: batch_size must be positive (got -3)");
    CHECK(e.where() == "SacConfig");
    CHECK(e.value() == "-3");
  }
}

TEST_CASE("TwoLanes runs both jobs every time and hands back the worker's exceptions") {
  lirf::TwoLanes lanes;
  long a = 0, b = 0;
  for (int i = 0; i < 20000; ++i) lanes.run([&] { a += i; }, [&] { b += 2 * i; });
  CHECK(a == 199990000L);
  CHECK(b == 2 * a);
  CHECK_THROWS_WITH_AS(lanes.run([] {}, [] { throw lirf::Error("lane", "worker failed", "1"); }),
                       doctest::Contains("worker failed"), lirf::Error);
  CHECK_THROWS_WITH_AS(lanes.run([] { throw lirf::Error("lane", "caller failed", "0"); }, [] {}),
                       doctest::Contains("caller failed"), lirf::Error);
  int left = 0, right = 0;  // one counter per lane: the lanes run at the same time
  lanes.run([&] { ++left; }, [&] { ++right; });  // still usable
  CHECK(left + right == 2);
  lirf::TwoLanes copy = lanes;  // its own worker
  copy.run([&] { ++left; }, [&] { ++right; });
  CHECK(left == 2);
  CHECK(right == 2);
  // The second job runs off the calling thread, and the copy's on a thread of its own: a copy
  // that shared the original's worker would give the same id.
  std::thread::id caller, original, copied;
  lanes.run([&] { caller = std::this_thread::get_id(); }, [&] { original = std::this_thread::get_id(); });
  copy.run([] {}, [&] { copied = std::this_thread::get_id(); });
  CHECK(caller == std::this_thread::get_id());
  CHECK(original != caller);
  CHECK(copied != caller);
  CHECK(copied != original);
}

TEST_CASE("clip_action clips out-of-range components and names a non-finite one") {
  const std::array<const char*, 3> names{"push", "turn", "grip"};
  const lirf::Vec<3> wild(-3.0f, 0.25f, 1.5f);
  CHECK(lirf::clip_action<3>(wild, "World::step", names) == lirf::Vec<3>(-1.0f, 0.25f, 1.0f));
  for (const float bad : {std::nanf(""), std::numeric_limits<float>::infinity()}) {
    try {
      lirf::clip_action<3>(lirf::Vec<3>(0.0f, bad, 0.0f), "World::step", names);
      FAIL("no throw");
    } catch (const lirf::Error& e) {
      CHECK(e.where() == "World::step");
      CHECK(e.problem() == "action[1] (turn) must be finite");
      CHECK(e.value() == lirf::to_text(bad));
    }
  }
}

namespace {
struct Two {
  int a = 1;
  double b = 2;
  static constexpr int not_a_field = 3;
  void validate() const {}
};
struct Nested {
  Two two;
  std::optional<Two> maybe;
  bool flag = false;
  enum class Kind { x, y } kind = Kind::x;
};
struct Derived : Two {
  long extra = 0;
};
struct WithOneMore {  // Two as it would be after someone adds a field
  int a = 1;
  double b = 2;
  float added = 0;
};
}  // namespace

// The visit_fields static_asserts rest on field_count: a field added to a config changes its count.
TEST_CASE("field_count counts an aggregate's fields whatever their types and its bases as one") {
  static_assert(lirf::field_count<Two>() == 2);
  static_assert(lirf::field_count<Nested>() == 4);  // a nested aggregate is one field, not its two
  static_assert(lirf::field_count<Derived>() == 2);
  static_assert(lirf::field_count<WithOneMore>() == 3);
  static_assert(!lirf::VisitsFields<Two>);
  CHECK(lirf::field_count<WithOneMore>() != lirf::field_count<Two>());
}
