#pragma once
// Double-layer repulsion between platelets (docs/dem.md, "Double layer"). Along each face of a
// platelet, at Gauss points, a ray along the face normal finds the nearest neighbouring
// platelet on that side (the others are shielded by it: the double layers of a stack do not
// reach through a platelet). The local surface gap along the ray gives the half-gap h, and the
// parallel-plate pressure Pi(h) from the PB module acts along the ray on both platelets, equal
// and opposite on one line (so momentum and angular momentum are conserved). Both platelets of
// a gap sample it, each with half weight: for parallel plates the two samplings are identical
// and sum to Pi times the facing length.
#include <memory>

#include "dem/geometry.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::dem {

struct DoubleLayer {
  std::shared_ptr<const pb::PressureLaw> law;
  double cutoff_half_gap_m = 0.0;  // no pressure beyond this half-gap
  double floor_half_gap_m = 0.0;   // below this the pressure is held at Pi(floor)
  int panels = 8;                  // per platelet face; 4 Gauss-Legendre points each
  // Largest segment distance at which it acts: t + 2 cutoff.
  double range_m(double thickness_m) const { return thickness_m + 2.0 * cutoff_half_gap_m; }
};

}  // namespace claydem::dem
