// Steps the bundled door world through the installed lirf::envs target.
#include <cstdio>

#include <lirf/envs/bullet/door.hpp>

int main() {
  lirf::Rng rng(1);
  lirf::envs::DoorLock door;
  door.reset(rng);
  lirf::envs::DoorLockExpert expert;
  for (int t = 0; t < lirf::envs::DoorLock::horizon; ++t) door.step(expert.act(door, rng));
  std::printf("consumer_envs locked=%d\n", door.success() ? 1 : 0);
  return door.success() ? 0 : 1;
}
