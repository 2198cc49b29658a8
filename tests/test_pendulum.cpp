#include <doctest/doctest.h>

#include <cmath>

#include "lirf/envs/pendulum.hpp"

using lirf::Pendulum;

TEST_CASE("pendulum follows gym's Pendulum-v1 equations under fixed actions") {
  // Reference values computed independently in Python (float64, floored modulo), gym's formulas.
  struct Ref { int step; double theta, theta_dot, reward; };
  const Ref refs[] = {
      {0, 2.5186927054038986, 0.37385410807796743, -6.2612500000000004},
      {1, 2.5442626452860209, 0.51139879764244922, -6.3617896336674873},
      {5, 2.9090917642336667, 2.4668007326920716, -8.1275120705624353},
      {10, 3.5097689686529092, 2.3576958996315294, -8.8669338377802145},
      {20, 3.6301055062496181, -1.7260149309543533, -6.7343020068648123},
      {39, 2.9763140549069989, 2.2498948899612436, -8.6193501526023031},
  };
  const float actions[] = {0.75f, -1.0f, 1.0f, 0.25f, -0.375f, 2.5f, -3.0f, 0.0f};
  Pendulum env;
  env.set_state(2.5, -0.3);
  int r = 0;
  for (int i = 0; i < 40; ++i) {
    const auto s = env.step(Pendulum::Action(actions[i % 8]));
    if (i == refs[r].step) {
      CHECK(env.theta() == doctest::Approx(refs[r].theta).epsilon(1e-12));
      CHECK(env.theta_dot() == doctest::Approx(refs[r].theta_dot).epsilon(1e-12));
      CHECK(s.reward == doctest::Approx(refs[r].reward).epsilon(1e-6));
      CHECK(s.observation[0] == doctest::Approx(std::cos(refs[r].theta)).epsilon(1e-6));
      CHECK(s.observation[1] == doctest::Approx(std::sin(refs[r].theta)).epsilon(1e-6));
      CHECK(s.observation[2] == doctest::Approx(refs[r].theta_dot).epsilon(1e-6));
      CHECK_FALSE(s.terminal);
      ++r;
    }
  }
  CHECK(r == 6);
}

TEST_CASE("pendulum clips speed at 8 rad/s and rejects a NaN action") {
  Pendulum env;
  env.set_state(M_PI / 2, 7.9);  // 7.9 + (15 + 6) * 0.05 would be 8.95
  env.step(Pendulum::Action(1.0f));
  CHECK(env.theta_dot() == 8.0);
  CHECK(env.theta() == doctest::Approx(M_PI / 2 + 0.4));
  CHECK_THROWS_AS(env.step(Pendulum::Action(std::nanf(""))), lirf::Error);
}

TEST_CASE("pendulum reset draws theta within pi and speed within 1") {
  lirf::Rng rng(3);
  Pendulum env;
  for (int i = 0; i < 100; ++i) {
    env.reset(rng);
    CHECK(std::abs(env.theta()) <= 3.14159266);
    CHECK(std::abs(env.theta_dot()) <= 1.0);
  }
  CHECK(Pendulum::angle_normalize(2.0 + 4.0 * M_PI) == doctest::Approx(2.0));
  CHECK(Pendulum::angle_normalize(-4.0) == doctest::Approx(-4.0 + 2.0 * M_PI));
}
