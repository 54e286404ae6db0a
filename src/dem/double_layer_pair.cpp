#include "dem/double_layer_pair.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "dem/world.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::dem {

DoubleLayerPairForces double_layer_pair(const pb::Fluid& fluid, const pb::Surface& surface,
                                        const pb::PairGeometry& g) {
  auto law = std::make_shared<pb::TabulatedPressureLaw>(pb::TabulatedPressureLaw::exact(fluid, surface));
  // The cutoff: where Pi is 1e-9 of Pi at the closest approach (or the table's end).
  const pb::FinitePairProblem problem(fluid, surface, g);
  const double h_close = std::max(0.5 * problem.min_gap() / problem.kappa_per_m(), law->min_half_gap_m());
  const double p_close = law->pressure_pa(h_close);
  double cutoff = h_close;
  while (cutoff < law->max_half_gap_m() && law->pressure_pa(cutoff) > 1e-9 * p_close)
    cutoff = std::min(law->max_half_gap_m(), cutoff * 1.1 + 1e-10);
  const double reach = g.length_m + g.thickness_m + 2.0 * cutoff;
  const double cell = 4.0 * (reach + std::hypot(g.offset_m, g.center_distance_m));
  Platelets p;
  p.resize(2);
  p.position_m = {Vec2(0.5 * cell, 0.5 * cell),
                  Vec2(0.5 * cell + g.offset_m, 0.5 * cell + g.center_distance_m)};
  p.angle_rad = {0.0, g.angle_rad};
  p.length_m = {g.length_m, g.length_m};
  World w(p, PeriodicCell{cell, cell}, g.thickness_m, 2750.0, ContactLaw{}, Numerics{});
  DoubleLayer ddl;
  ddl.law = law;
  ddl.cutoff_half_gap_m = cutoff;
  ddl.floor_half_gap_m = 0.05e-9;
  ddl.panels = 4;
  ddl.quadrature = DoubleLayer::Quadrature::pieces;
  w.set_double_layer(ddl);
  // set_double_layer evaluated every source afresh: the held sums are the forces now.
  const auto& held = w.double_layer_field()->held();
  return {held.force[1].x(), held.force[1].y(), held.torque[1]};
}

}  // namespace claydem::dem
