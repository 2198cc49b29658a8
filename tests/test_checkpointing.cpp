// Unit tests of include/lirf/reward/checkpointing.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("learners round trip through a checkpoint bit for bit") {
  TempDir dir("reward_learners");
  lirf::Rng rng(8);
  World env;
  TinyTask agent(tiny_sac(), rng);
  lirf::ViceConfig vc;
  vc.classifier.batch_size = 16;
  TinyVice vice(vc, rng);
  lirf::train_vice(env, agent, vice, lirf::draw_positives(env, 5, rng), 200, rng);
  REQUIRE(agent.stats().updates > 0);
  REQUIRE(vice.classifier().stats().updates > 0);
  lirf::CheckpointWriter w;
  lirf::save_learner(w, "task", agent);
  lirf::save_learner(w, "d", vice.classifier());
  lirf::save_frames(w, "d/frames", vice.classifier());
  w.write(dir.path / "l.ckpt");

  lirf::Rng other(99);
  TinyTask agent2(tiny_sac(), other);
  TinyVice vice2(vc, other);
  CHECK(learned_numbers(agent2) != learned_numbers(agent));
  const lirf::CheckpointReader r(dir.path / "l.ckpt");
  lirf::load_learner(r, "task", agent2);
  lirf::load_learner(r, "d", vice2.classifier());
  lirf::load_frames(r, "d/frames", vice2.classifier());
  const auto a = learned_numbers(agent), b = learned_numbers(agent2);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK((a[i].array() == b[i].array()).all());
  CHECK(learned_numbers(vice.classifier()) == learned_numbers(vice2.classifier()));
  CHECK(vice2.classifier().negatives().contents() == vice.classifier().negatives().contents());
  CHECK(vice2.classifier().positives().contents() == vice.classifier().positives().contents());
  CHECK(vice2.classifier().stats().updates == vice.classifier().stats().updates);
  // Same numbers, same behaviour.
  lirf::Rng r1(5), r2(5);
  const Vec<12> o = Vec<12>::Constant(0.2f);
  CHECK(agent.act(o, r1, false) == agent2.act(o, r2, false));
}

TEST_CASE("states round trip through the StateCodec customisation point") {
  TempDir dir("reward_states");
  lirf::Rng rng(1);
  MiniDoor world;
  std::vector<MiniDoor::State> doors;
  for (int i = 0; i < 7; ++i) doors.push_back(MiniDoor::State(rng.uniform(), rng.uniform(-3, 3)));
  const std::vector<Blob> blobs{{0.1, 0.2f}, {-1e300, 3.5e-38f}};
  const std::vector<Pair> pairs{{3, 0.25}, {-7, 1e-310}};
  lirf::CheckpointWriter w;
  lirf::put_states(w, "doors", doors);
  lirf::put_states(w, "blobs", blobs);
  lirf::put_states(w, "pairs", pairs);
  lirf::put_states(w, "none", std::vector<MiniDoor::State>{});
  w.write(dir.path / "s.ckpt");
  const lirf::CheckpointReader r(dir.path / "s.ckpt");
  CHECK(lirf::get_states<MiniDoor::State>(r, "doors") == doors);
  const auto b = lirf::get_states<Blob>(r, "blobs");
  CHECK((b[1].a == blobs[1].a && b[1].b == blobs[1].b && b[0].b == blobs[0].b));
  const auto p = lirf::get_states<Pair>(r, "pairs");
  CHECK((p[0].i == 3 && p[1].i == -7 && p[1].x == 1e-310));
  CHECK(lirf::get_states<MiniDoor::State>(r, "none").empty());
  CHECK_THROWS_WITH_AS(lirf::get_states<Eigen::Vector3d>(r, "doors"), doctest::Contains("state size"), lirf::Error);
}

TEST_CASE("bad checkpoints are rejected when loading learners and pipelines") {
  TempDir dir("reward_bad");
  lirf::Rng rng(2);
  TinyTask agent(tiny_sac(), rng);
  lirf::CheckpointWriter w;
  lirf::save_learner(w, "task", agent);
  w.write(dir.path / "task.ckpt");
  const lirf::CheckpointReader r(dir.path / "task.ckpt");
  // Another network shape.
  lirf::Sac<12, 2, lirf::Mlp<12, 8, 4>, lirf::Mlp<14, 8, 1>> smaller(tiny_sac(), rng);
  CHECK(contains(error_text([&] { lirf::load_learner(r, "task", smaller); }), "shape mismatch"));
  // Another prefix.
  CHECK(contains(error_text([&] { lirf::load_learner(r, "probe", agent); }), "no entry named 'probe/actor'"));
  // A torn file and a flipped byte.
  const auto path = dir.path / "task.ckpt";
  std::vector<char> bytes(fs::file_size(path));
  std::ifstream(path, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  std::ofstream(dir.path / "torn.ckpt", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(dir.path / "flipped.ckpt", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  World env;
  TinyLirf a(env, tiny_pipeline());
  CHECK(contains(error_text([&] { a.load(dir.path / "torn.ckpt"); }), "truncated"));
  CHECK(contains(error_text([&] { a.load(dir.path / "flipped.ckpt"); }), "checksum"));
  CHECK(contains(error_text([&] { a.load(dir.path / "task.ckpt"); }), "not a LIRF pipeline checkpoint"));
  CHECK(contains(error_text([&] { a.load(dir.path / "missing.ckpt"); }), "cannot open"));
  CHECK(a.stages_done() == lirf::Stage::none);
}
