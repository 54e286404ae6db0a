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

struct NeighborPair {  // raw bytes in checkpoints: no padding (see ContactHistory)
  std::uint32_t i = 0, j = 0;
  std::uint64_t unused = 0;
  ContactHistory history;
};
static_assert(sizeof(NeighborPair) == 16 + sizeof(ContactHistory), "NeighborPair has padding");

class NeighborList {
 public:
  // range_m: the largest segment-segment distance at which any pair law acts. Throws
  // InputError when the cell is not twice the reach of the list in each direction.
  void build(const Platelets& p, const PeriodicCell& cell, double range_m, double skin_m);
  bool needs_rebuild(const Platelets& p, const PeriodicCell& cell, int threads = 1) const;
  // The two halves of needs_rebuild, so a caller can fuse the per-platelet part into its own
  // loop: how far platelet i's ends may have moved since the build (with the cell's affine
  // motion taken out), and whether the worst such move calls for a rebuild.
  double end_displacement_m(size_t i, const Vec2& position, double angle, double length,
                            const PeriodicCell& cell) const {
    Vec2 ref = reference_position_m[i];
    ref.y() *= cell.height_m / reference_height_m;  // the affine part moves neighbours together
    const Vec2 d = minimum_image(position - ref, cell.width_m, cell.height_m);
    return d.norm() + 0.5 * length * std::abs(angle - reference_angle_rad[i]);
  }
  bool rebuild_due(double worst_end_displacement_m, const PeriodicCell& cell) const {
    // Two ends approaching each other, plus the change of separations by the cell's strain.
    const double strain = std::abs(cell.height_m / reference_height_m - 1.0) * reach_y_m;
    return 2.0 * worst_end_displacement_m + strain >= skin_m;
  }

  std::vector<NeighborPair> pairs;
  // Reference state of the last build (checkpointed: restarts must rebuild at the same steps).
  std::vector<Vec2> reference_position_m;
  std::vector<double> reference_angle_rad;
  double reference_height_m = 0.0;
  double range_m = 0.0, skin_m = 0.0;
  double reach_x_m = 0.0, reach_y_m = 0.0;  // centre-separation bounds of listed pairs
  long builds = 0;
};

// All pairs closer than range_m by brute force, sorted: the oracle for tests.
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const Platelets& p,
                                                                       const PeriodicCell& cell,
                                                                       double range_m);

}  // namespace claydem::dem
