// Seeded, deterministic building floor plans and scenario placements (DESIGN §2
// map suites). A plan is an outer wall around rooms made by recursive binary
// space partitioning (rooms 4–12 cells across, 1-cell interior walls), with some
// long splits turned into corridors, doorways 1–2 cells wide between adjacent
// rooms (a random spanning tree of the room graph, so every room is reachable,
// plus extra doors that make loops as real buildings have), a few open-plan
// wall gaps, and furniture blocks inside rooms. The free cells always form one
// connected region (checked by BFS; clutter that would cut it off is undone).
// Obstacle density is tuned to the authors' maps (world/suites/paper_train:
// 12–19 % of the interior, walls and blocks in mostly open space); the defaults
// below give ~15 % at 20x30, ~17 % at 40x40, ~19 % at 96x96.
//
// Determinism: the same (rows, cols, seed) gives the same grid on every
// platform — only std::mt19937_64 (fully specified by the standard) and our own
// integer mapping below are used, never std::uniform_int_distribution or
// std::shuffle, whose outputs are implementation-defined.
#pragma once

#include <cstdint>
#include <random>

#include "common/grid.h"
#include "common/hash.h"
#include "common/proto/config.pb.h"
#include "common/map/shortest_path.h"

namespace uavloc {

// ---------------------------------------------------------------- seeding
// SplitMix64 (common/hash.h) seeds every generated layout.
// Uniform integer in [lo, hi] (lo <= hi), platform independent.
int UniformInt(std::mt19937_64& rng, int lo, int hi);
// Uniform double in [0, 1) from the top 53 bits.
double Uniform01(std::mt19937_64& rng);

// Independent seed streams: layout i of a stream is seeded
// SplitMix64(SplitMix64(stream ^ SplitMix64(base)) + i). Train layouts and the
// two test suites use different stream tags, so a train seed never coincides
// with a test seed (tests/map_gen_test.cc checks the first 10 000 train layouts
// against every test layout).
inline constexpr uint64_t kTrainStream = 0x747261696e000001ULL;      // "train"
inline constexpr uint64_t kTestStream = 0x7465737400000002ULL;       // "test"
inline constexpr uint64_t kTestLargeStream = 0x746c617267000003ULL;  // "tlarg"
inline constexpr uint64_t kTestRadioStream = 0x7472616469000006ULL;  // "tradi"
inline constexpr uint64_t kTestMultiStream = 0x746d756c74000007ULL;  // "tmult"
inline constexpr uint64_t kTestMovingStream = 0x746d6f7665000008ULL; // "tmove"
inline constexpr uint64_t kValStream = 0x76616c0000000009ULL;         // "val"
inline constexpr uint64_t kValWideStream = 0x76616c776964650aULL;     // "valwide"
inline constexpr uint64_t kValLargeStream = 0x76616c6c6172670bULL;    // "vallarg"
inline constexpr uint64_t kValRadioStream = 0x7672616469000010ULL;    // "vradi"
inline constexpr uint64_t kValMultiStream = 0x766d756c74000011ULL;    // "vmult"
inline constexpr uint64_t kValMovingStream = 0x766d6f7665000012ULL;   // "vmove"
// Placements on a suite's layouts and on loaded bare maps (world/suites.cc).
inline constexpr uint64_t kMapPlacementStream = 0x706c616365000004ULL;  // "place"
uint64_t StreamSeed(uint64_t stream, uint64_t base, uint64_t index);

// Size and generator seed of layout `index` of a stream, rows uniform in
// [min_rows, max_rows] and cols in [min_cols, max_cols].
struct LayoutSpec {
  int rows = 0;
  int cols = 0;
  uint64_t seed = 0;  // GenerateFloorPlan seed
};
LayoutSpec MakeLayoutSpec(uint64_t stream, uint64_t base, int index, int min_rows, int max_rows,
                          int min_cols, int max_cols);
// Train layout `index` for env's train_min/max_rows/cols, from source seed `seed`.
LayoutSpec TrainLayoutSpec(const proto::EnvConfig& env, uint64_t seed, int index);

// ---------------------------------------------------------------- floor plans
struct FloorPlanOptions {
  int min_room = 4;                 // cells; smallest room side (interior)
  int max_room = 12;                // cells; larger regions are always split
  double split_prob = 0.4;          // chance to split a region that could be one room
  int corridor_min_span = 22;       // cells; a split of a region this long may be a corridor
  double corridor_prob = 0.5;       // chance that such a split is a corridor (width 2–3)
  double extra_door_prob = 0.3;     // chance of a door between rooms beyond the spanning tree
  double corridor_door_prob = 0.8;  // chance of a door from a room into an adjacent corridor
  double wide_door_prob = 0.4;      // chance that a doorway is 2 cells wide
  double open_wall_prob = 0.25;     // chance that a chosen door is an open-plan gap (3–6 cells)
  double merge_prob = 0.2;          // chance that a chosen door removes the whole shared wall
  double clutter_fraction = 0.025;  // furniture cells / free interior cells (target)
};

// Throws std::invalid_argument unless 8 <= rows, cols <= 1024 (config allows 8).
Grid GenerateFloorPlan(int rows, int cols, uint64_t seed);
Grid GenerateFloorPlan(int rows, int cols, uint64_t seed, const FloorPlanOptions& options);

// ---------------------------------------------------------------- placements
struct PlacementOptions {
  // Starts lie strictly farther (Euclidean, cells) than this from the target:
  // the weak radius, so the signal is 0 at every start (DESIGN §2).
  float min_start_distance = 6.f;
  // Drones 1.. start within this many moves of drone 0 (same entry point); the
  // radius grows one move at a time until there are enough cells.
  int cluster_radius = 2;
  int max_attempts = 100;  // target draws before giving up
};

// Fills scenario->grid, target and `drones` starts (name and layout untouched):
// target uniform over free cells; drone 0 uniform over free cells that reach
// the target and lie outside min_start_distance; drones 1.. uniform among such
// cells within cluster_radius moves of drone 0 (like drones launched from one
// entry point; the authors' maps also put the starts a few cells apart).
// Returns false if no valid placement was found in max_attempts target draws.
bool PlaceScenario(const Grid& grid, int drones, std::mt19937_64& rng, Scenario* scenario);
bool PlaceScenario(const Grid& grid, int drones, std::mt19937_64& rng, Scenario* scenario,
                   const PlacementOptions& options, BfsScratch* scratch);

// Appends starts near scenario->starts[0] by the rule above until there are
// `drones` (for maps that ship fewer starts than the swarm). The existing
// starts are kept. Precondition: starts[0] reaches the target (as
// ValidateScenario and PlaceScenario guarantee), so the new starts do too.
// Returns false if starts[0]'s region has too few valid cells.
bool AddStartsNear(int drones, std::mt19937_64& rng, Scenario* scenario,
                   const PlacementOptions& options, BfsScratch* scratch);

// Appends extra targets to scenario->extra_targets until it holds `count`:
// uniform over free cells the target reaches, farther than min_start_distance
// from every start and every other target (so no start hears a signal and two
// targets never share a detection). Appended after the starts' draws, so
// scenarios with one target are drawn exactly as before. Returns false if
// too few cells qualify.
bool AddExtraTargets(int count, std::mt19937_64& rng, Scenario* scenario,
                     const PlacementOptions& options, BfsScratch* scratch);

}  // namespace uavloc
