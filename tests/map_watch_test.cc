// tools/map_watch.h: the shared map `uavloc watch` and `uavloc serve` rebuild
// from the wire. Readings of the drones of one world arrive as separate
// messages, so one drone's can run episodes ahead of another's.
#include "tools/map_watch.h"

#include <gtest/gtest.h>

namespace uavloc::cli {
namespace {

bus::ObservationMsg Reading(int drone, int64_t episode, int step, Cell at, bool done = false) {
  bus::ObservationMsg m;
  m.world_id = 0;
  m.drone_id = drone;
  m.tick = episode * 10 + step;
  m.incarnation = 1;
  SensorReading r;
  r.position = at;
  r.episode = episode;
  r.step = step;
  r.map_rows = 6;
  r.map_cols = 7;
  r.done = done;
  m.reading = {r};
  return m;
}

// GIVEN drone 0's readings of episodes 1, 2 and 3 WHEN drone 1's first reading
// of episode 1 arrives late THEN it is dropped: the two newest episodes stay,
// episode 3 is current, untouched. (The use-after-free this guarded against
// left the same visible state; only valgrind or ASan would see it.)
TEST(MapWatch, LateFirstReadingOfAnOldEpisodeIsDropped) {
  MapWatch w(/*world_id=*/0, /*env=*/0, /*drones=*/2);
  for (int64_t e = 1; e <= 3; ++e) w.OnObservation(Reading(0, e, 0, {1, int(e)}));
  w.OnObservation(Reading(1, 1, 0, {4, 4}));
  int64_t id = -1;
  const WatchedEpisode* ep = w.Current(&id);
  ASSERT_NE(ep, nullptr);
  EXPECT_EQ(id, 3);
  ASSERT_EQ(ep->paths.size(), 2u);
  EXPECT_EQ(ep->paths[0].size(), 1u);
  EXPECT_TRUE(ep->paths[1].empty());
}

// GIVEN both drones' readings of one episode WHEN the swarm succeeds with
// drone 1 localizing THEN the episode records it as the finder, ended with
// success, with each drone's path.
TEST(MapWatch, RecordsTheFinderOfASuccess) {
  MapWatch w(0, 0, 2);
  w.OnObservation(Reading(0, 5, 0, {1, 1}));
  w.OnObservation(Reading(1, 5, 0, {2, 2}));
  bus::ObservationMsg found = Reading(1, 5, 1, {2, 3}, /*done=*/true);
  found.reading[0].success = found.reading[0].localized = true;
  w.OnObservation(found);
  int64_t id = -1;
  const WatchedEpisode* ep = w.Current(&id);
  ASSERT_NE(ep, nullptr);
  EXPECT_EQ(id, 5);
  EXPECT_TRUE(ep->done);
  EXPECT_TRUE(ep->success);
  EXPECT_EQ(ep->found_by, 1);
  EXPECT_EQ(ep->paths[1].back(), (Cell{2, 3}));
}

}  // namespace
}  // namespace uavloc::cli
