#include "dem/double_layer_pair.hpp"

#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "dem/double_layer_field.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/world.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::dem {

namespace {

// The exact law and the cutoff where Pi is 1e-9 of Pi at the closest approach (or the table's
// end).
struct IsolatedLaw {
  std::shared_ptr<const pb::TabulatedPressureLaw> law;
  double cutoff_m = 0.0;
};

IsolatedLaw pair_law(const pb::Fluid& fluid, const pb::Surface& surface, const pb::PairGeometry& g,
                     const std::vector<pb::Placement>& more = {}) {
  auto law = std::make_shared<pb::TabulatedPressureLaw>(pb::TabulatedPressureLaw::exact(fluid, surface));
  const pb::FinitePairProblem problem(fluid, surface, g, more);
  const double gap = problem.min_gap() / problem.kappa_per_m();
  const double h_close = std::max(0.5 * gap, law->min_half_gap_m());
  const double p_close = law->pressure_pa(h_close);
  double cutoff = h_close;
  while (cutoff < law->max_half_gap_m() && law->pressure_pa(cutoff) > 1e-9 * p_close)
    cutoff = std::min(law->max_half_gap_m(), cutoff * 1.1 + 1e-10);
  return {law, cutoff};
}

// The forces on A, B and the further platelets in a world of their own with the double layer
// `ddl` (its law and cutoff set here).
std::vector<DoubleLayerPairForces> forces_on_all(const pb::PairGeometry& g,
                                                 const std::vector<pb::Placement>& more,
                                                 const IsolatedLaw& pl, DoubleLayer ddl) {
  const std::vector<pb::Placement> placed = pb::placements(g, more);
  const double reach = g.length_m + g.thickness_m + 2.0 * pl.cutoff_m;
  double spread = 0.0;
  for (const auto& m : placed) spread = std::max(spread, std::hypot(m.x_m, m.y_m));
  const double cell = 4.0 * (reach + spread);
  Platelets p;
  p.resize(placed.size());
  for (size_t i = 0; i < placed.size(); ++i) {
    p.position_m[i] = Vec2(0.5 * cell + placed[i].x_m, 0.5 * cell + placed[i].y_m);
    p.angle_rad[i] = placed[i].angle_rad;
    p.length_m[i] = g.length_m;
  }
  World w(p, PeriodicCell{cell, cell}, g.thickness_m, 2750.0, ContactLaw{}, Numerics{});
  ddl.law = pl.law;
  ddl.cutoff_half_gap_m = pl.cutoff_m;
  ddl.floor_half_gap_m = 0.05e-9;
  w.set_double_layer(ddl);
  // set_double_layer evaluated every source afresh: the held sums are the forces now.
  const auto& held = w.double_layer_field()->held();
  std::vector<DoubleLayerPairForces> on(placed.size());
  for (size_t i = 0; i < placed.size(); ++i) {
    on[i] = {held.force[i].x(), held.force[i].y(), held.torque[i]};
  }
  return on;
}

DoubleLayerPairForces forces_on_b(const pb::PairGeometry& g, const IsolatedLaw& pl, DoubleLayer ddl) {
  return forces_on_all(g, {}, pl, std::move(ddl))[1];
}

DoubleLayer local_gap_model() {
  DoubleLayer ddl;
  ddl.panels = 4;
  ddl.quadrature = DoubleLayer::Quadrature::pieces;
  return ddl;
}

// The kernel model for the pair: the pieces rule at 16 points a piece (its energy within
// 1.4e-6 of the brute-force double integral in test IsolatedPairIsTheDoubleIntegralOfTheKernel).
DoubleLayer kernel_model(std::shared_ptr<const EndKernels> ends) {
  DoubleLayer ddl;
  ddl.pair = DoubleLayer::Pair::kernel;
  ddl.quadrature = DoubleLayer::Quadrature::pieces;
  ddl.kernel_piece_points = 16;
  ddl.end_kernel = std::move(ends);
  return ddl;
}

}  // namespace

DoubleLayerPairForces double_layer_pair(const pb::Fluid& fluid, const pb::Surface& surface,
                                        const pb::PairGeometry& g) {
  return double_layer_assembly(fluid, surface, g, {})[1];
}

std::vector<DoubleLayerPairForces> double_layer_assembly(const pb::Fluid& fluid,
                                                         const pb::Surface& surface,
                                                         const pb::PairGeometry& g,
                                                         const std::vector<pb::Placement>& more) {
  return forces_on_all(g, more, pair_law(fluid, surface, g, more), local_gap_model());
}

std::vector<DoubleLayerPairForces> kernel_assembly(const pb::Fluid& fluid,
                                                   const pb::Surface& surface,
                                                   const pb::PairGeometry& g,
                                                   const std::vector<pb::Placement>& more,
                                                   const KernelEnds& ends) {
  const IsolatedLaw pl = pair_law(fluid, surface, g, more);
  const GapEnergy gap(*pl.law, 0.05e-9, pl.cutoff_m);
  return forces_on_all(g, more, pl, kernel_model(end_kernel(ends, gap)));
}

std::shared_ptr<const EndKernels> end_kernel(const KernelEnds& ends, const GapEnergy& gap) {
  if (ends.separation_m.empty()) return nullptr;
  return EndKernels::of_nodes(ends.separation_m, ends.calibration_length_m, ends.ratio_m, gap);
}

KernelEnds calibrate_kernel_ends(const pb::Fluid& fluid, const pb::Surface& surface,
                                 double thickness_m, int threads) {
  const double debye = fluid.debye_length_m();
  KernelEnds ends;
  for (double l : {2.0, 5.0}) {
    const double lm = std::max(l * debye, 4.0 * thickness_m);
    if (ends.calibration_length_m.empty() || lm > 1.25 * ends.calibration_length_m.back())
      ends.calibration_length_m.push_back(lm);
    else
      ends.calibration_length_m.back() = lm;  // the two within 25 %: the longer alone
  }
  std::vector<double> half_gaps;
  for (double h : {0.05, 0.1, 0.3, 1.0, 3.0}) {
    const double hm = std::max(h * debye, 0.06e-9);
    if (half_gaps.empty() || hm > 1.01 * half_gaps.back()) half_gaps.push_back(hm);
  }
  const size_t n = half_gaps.size(), lengths = ends.calibration_length_m.size();
  ends.separation_m.resize(n);
  ends.half_gap_m = half_gaps;
  // An end term is sampled at the middle of the end face: t / 2 + 2 h from the other face.
  for (size_t i = 0; i < n; ++i) ends.separation_m[i] = 0.5 * thickness_m + 2.0 * half_gaps[i];
  std::vector<pb::PairGeometry> geometry(n * lengths);
  for (size_t l = 0; l < lengths; ++l) {
    for (size_t i = 0; i < n; ++i) {
      geometry[l * n + i] = {ends.calibration_length_m[l], thickness_m, 0.0,
                             thickness_m + 2.0 * half_gaps[i], 0.0};
    }
  }
  std::vector<double> stacked(geometry.size(), 0.0);
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(dynamic, 1)
  for (long i = 0; i < static_cast<long>(geometry.size()); ++i) {
    const pb::FinitePairProblem problem(fluid, surface, geometry[i]);
    stacked[i] = pb::solve_pair(problem).on_b.fy_n_per_m;
  }
  // At each length the end terms' force is linear in the node ratios: one basis kernel per
  // node. (A pair at a calibration length takes that length's kernel alone.) Row i of length
  // l: what the end terms must add at gap i, and what each basis kernel adds there.
  std::vector<Eigen::VectorXd> row(geometry.size(), Eigen::VectorXd(n + 1));
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(dynamic, 1)
  for (long k = 0; k < static_cast<long>(geometry.size()); ++k) {
    const pb::PairGeometry& g = geometry[k];
    const IsolatedLaw pl = pair_law(fluid, surface, g);
    const GapEnergy gap(*pl.law, 0.05e-9, pl.cutoff_m);
    const double bare = forces_on_b(g, pl, kernel_model(nullptr)).fy_n_per_m;
    row[k][n] = stacked[k] - bare;
    for (size_t j = 0; j < n; ++j) {
      std::vector<double> unit(n, 0.0);
      unit[j] = 1.0;
      auto one = std::make_shared<EndKernels>(PairKernel::end_terms(ends.separation_m, unit, gap));
      row[k][j] = forces_on_b(g, pl, kernel_model(one)).fy_n_per_m - bare;
    }
  }
  for (size_t l = 0; l < lengths; ++l) {
    ends.stacked_2d_n_per_m.emplace_back(stacked.begin() + l * n, stacked.begin() + (l + 1) * n);
    Eigen::MatrixXd basis(n, n);
    Eigen::VectorXd need(n);
    for (size_t i = 0; i < n; ++i) {
      basis.row(i) = row[l * n + i].head(n).transpose();
      need[i] = row[l * n + i][n];
    }
    const Eigen::VectorXd ratio = basis.fullPivLu().solve(need);
    ends.ratio_m.emplace_back(ratio.data(), ratio.data() + n);
  }
  return ends;
}

}  // namespace claydem::dem
