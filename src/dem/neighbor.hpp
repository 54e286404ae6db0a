#pragma once
// Neighbour search: a cell list builds a Verlet list of pairs whose segments are closer than
// the interaction range plus a skin; the list is reused until some platelet end has moved more
// than half the skin (counting rotation and the cell's strain). Pairs are kept sorted by (i, j)
// so that contact histories carry over a rebuild deterministically. O(N) per build.
#include <cstdint>
#include <vector>

#include "dem/cell.hpp"
#include "dem/contact.hpp"
#include "dem/platelets.hpp"

namespace claydem::dem {

struct NeighborPair {
  std::uint32_t i = 0, j = 0;
  ContactHistory history;
};

class NeighborList {
 public:
  // range_m: the largest segment-segment distance at which any pair law acts.
  void build(const Platelets& p, const PeriodicCell& cell, double range_m, double skin_m);
  bool needs_rebuild(const Platelets& p, const PeriodicCell& cell) const;

  std::vector<NeighborPair> pairs;
  // Reference state of the last build (checkpointed: restarts must rebuild at the same steps).
  std::vector<Vec2> reference_position_m;
  std::vector<double> reference_angle_rad;
  double reference_height_m = 0.0;
  double range_m = 0.0, skin_m = 0.0, max_length_m = 0.0;
  long builds = 0;
};

// All pairs closer than range_m by brute force, sorted: the oracle for tests.
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const Platelets& p,
                                                                       const PeriodicCell& cell,
                                                                       double range_m);

}  // namespace claydem::dem
