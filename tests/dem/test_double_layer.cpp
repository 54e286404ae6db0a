// The double layer in the DEM against the PB module (issue 4, verification 1): an ordered,
// periodic, frictionless stack of parallel platelets loaded through the stress stages 10 kPa
// .. 10 MPa (doubling) must reproduce the Gouy-Chapman void ratio e = 2d/t, Pi(d) = sigma_v,
// within 0.5 % at every stage.
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <ostream>
#include <vector>

#include "dem/double_layer_pair.hpp"
#include "dem/gauss.hpp"
#include "dem/generation.hpp"
#include "dem/neighbor.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/oedometer.hpp"
#include "pb/plate_pair.hpp"
#include "pb/pressure_law.hpp"
#include "scale.hpp"

using namespace claydem;
using namespace claydem::dem;

// The fluids of the ParallelStack test: named (not file-local), since the test fixture that
// carries them is.
namespace stack_test {
struct StackCase {
  const char* electrolyte;
  double eps_r;
  double stern_nm = 0.0, stern_eps_r = 0.0;  // a Stern layer (docs/pb.md, section 5a)
  double sites_per_nm2 = 0.0, adsorption_kt = 0.0;  // and adsorption in it
  double hamaker_j = 0.0;  // van der Waals (docs/numerics.md, "Attraction")
};
// How ctest and gtest show a fluid (instead of its bytes).
void PrintTo(const StackCase& c, std::ostream* os) {
  *os << c.electrolyte << " eps_r " << c.eps_r;
  if (c.stern_nm > 0) *os << ", Stern " << c.stern_nm << " nm (eps " << c.stern_eps_r << ")";
  if (c.sites_per_nm2 > 0) {
    *os << ", " << c.sites_per_nm2 << " sites/nm^2 at " << c.adsorption_kt << " kT";
  }
  if (c.hamaker_j > 0) *os << ", A_H " << c.hamaker_j << " J";
}
}  // namespace stack_test
using stack_test::StackCase;

namespace {
constexpr double kT = 1e-9, kL = 2e-6, kRho = 2750.0;

// rows of three platelets of length L = 2 um end to end (1.1 t gaps: the uncovered share of a
// row, 0.06 %, is the geometric error of the check), alternate rows offset by L/2,
// rows 2 d0 + t apart.
World parallel_stack(int rows, double d0, std::shared_ptr<const pb::PressureLaw> law,
                     Solver solver = Solver::dynamics, double floor_half_gap_m = 0.05e-9) {
  PeriodicCell cell;
  Platelets p = dem::parallel_stack(rows, 3, kL, kT, d0, 1.1 * kT, cell);
  ContactLaw contact;
  contact.friction = 0.0;  // the verification switches friction off
  // Never engaged (the double layer keeps the plates apart); soft, so that the time step is
  // set by the double layer.
  contact.normal_stiffness_pa = 1e5;
  contact.tangential_stiffness_pa = 5e4;
  contact.damping_ratio = 0.3;
  Numerics num;
  num.damping = Damping::local;
  num.damping_coefficient = 0.7;
  num.solver = solver;
  World w(p, cell, kT, kRho, contact, num);
  DoubleLayer ddl;
  ddl.law = std::move(law);
  ddl.cutoff_half_gap_m = 3 * d0;
  ddl.floor_half_gap_m = floor_half_gap_m;
  w.set_double_layer(ddl);
  return w;
}

// Rows enough that the cell is more than twice the double layer's reach at every stage's
// cutoff (where Pi falls to 1e-3 sigma): the highest stage needs most.
template <class HalfGap>
int stack_rows(const std::vector<double>& stages, const HalfGap& theory_d) {
  int rows = 16;
  for (double sigma : stages) {
    const double reach = 2 * theory_d(1e-3 * sigma) + 2.5 * kT;
    rows = std::max(rows, static_cast<int>(std::ceil(2.2 * reach / (2 * theory_d(sigma) + kT))));
  }
  return rows;
}

StageControl stack_control() {
  StageControl control;
  control.inertial_number = 20.0;  // a stack has no inertial path to lose: load it fast
  control.servo_band = 0.1;
  control.servo_tolerance = 0.002;
  control.min_steps = 500;
  control.check_every = 250;
  control.max_steps = 40000;
  return control;
}
}  // namespace

class ParallelStack : public ::testing::TestWithParam<StackCase> {};

namespace {
// The exact PB law of montmorillonite (1 meq/g over 800 m^2/g) in a fluid, and the theory's
// half-gap at a stress: Pi(d) = sigma.
// With van der Waals, `law` is the table plus the slab attraction, and the theory is the outer
// branch of that total pressure (docs/theory.md, 3.8).
struct StackTheory {
  std::shared_ptr<const pb::TabulatedPressureLaw> table;
  std::shared_ptr<const pb::PressureLaw> law;  // what the DEM uses
  bool attraction = false;
  double operator()(double sigma) const {
    return attraction ? pb::outermost_half_gap(*law, sigma, table->min_half_gap_m(),
                                               table->max_half_gap_m(), false)
                      : pb::half_gap_for_pressure(*table, sigma, table->min_half_gap_m(),
                                                  table->max_half_gap_m());
  }
};
StackTheory stack_theory(const StackCase& c) {
  pb::Fluid fluid;
  fluid.eps_r = c.eps_r;
  fluid.ions = pb::parse_electrolyte(c.electrolyte, 0.0);
  pb::Surface surface = pb::Surface::from_cec(1.0, 800.0);
  surface.stern.thickness_m = c.stern_nm * 1e-9;
  surface.stern.relative_permittivity = c.stern_eps_r;
  surface.stern.site_density_per_m2 = c.sites_per_nm2 * 1e18;
  surface.stern.adsorption_energy_kt = c.adsorption_kt;
  auto table =
      std::make_shared<pb::TabulatedPressureLaw>(pb::TabulatedPressureLaw::exact(fluid, surface));
  if (c.hamaker_j == 0.0) return {table, table, false};
  return {table,
          std::make_shared<pb::WithVanDerWaals>(table, pb::VanDerWaals{c.hamaker_j, kT}), true};
}
}  // namespace

TEST_P(ParallelStack, ReproducesGouyChapmanVoidRatio) {
  const StackTheory theory_d = stack_theory(GetParam());
  const auto& table = theory_d.table;
  std::vector<double> stages;  // 10 kPa to 10.24 MPa, or as far as the law reaches
  double top_pa = table->pressure_pa(table->min_half_gap_m());
  if (theory_d.attraction) {  // below the barrier of the total pressure, with a margin
    top_pa = 0.0;
    for (double h = 0.15e-9; h < 20e-9; h *= 1.01) top_pa = std::max(top_pa, theory_d.law->pressure_pa(h));
    top_pa *= 0.8;
  }
  // (Under the sanitizers every third stage: 1e4, 8e4, 6.4e5, 5.12e6 Pa; tests/scale.hpp.)
  const double factor = claydem::test::kSceneDivisor > 1 ? 8.0 : 2.0;
  for (double sigma = 1e4; sigma < std::min(1.1e7, top_pa); sigma *= factor) stages.push_back(sigma);
  const int rows = stack_rows(stages, theory_d);
  // (The floor: 0.05 nm beyond any Stern layer, where the law starts.)
  World w = parallel_stack(rows, theory_d(stages.front()), theory_d.law, Solver::dynamics,
                           theory_d.attraction ? 0.15e-9 : table->min_half_gap_m());
  const StageControl control = stack_control();
  double worst = 0.0;
  int cutoff_measured = 0;
  for (size_t k = 0; k < stages.size(); ++k) {
    const double sigma = stages[k];
    const StageRecord r = run_stage(w, static_cast<int>(k), sigma, control);
    const double e_theory = 2 * theory_d(sigma) / kT;
    worst = std::max(worst, std::abs(r.void_ratio / e_theory - 1));
    EXPECT_TRUE(r.converged) << GetParam().electrolyte << " at " << sigma << " Pa after "
                             << r.steps;
    EXPECT_NEAR(r.void_ratio / e_theory, 1.0, 0.005)
        << GetParam().electrolyte << " eps " << GetParam().eps_r << " at " << sigma << " Pa";
    EXPECT_LT(r.contact_share, 1e-9);              // the double layer carries the load
    EXPECT_NEAR(r.sigma_h_pa, 0.0, 1e-6 * sigma);  // no lateral stress in a flat stack
    // Face gaps: each platelet faces two in the row above (rows offset by L/2), across the
    // row spacing less t; the rows beyond are shielded by the one between. With an odd number
    // of rows the last and the first (across the period) are not offset: three pairs there.
    const double gap_m = w.cell().height_m / rows - kT;
    EXPECT_EQ(r.face_gaps_m.size(), 6u * rows - (rows % 2 ? 3u : 0u)) << "at " << sigma << " Pa";
    for (double g : r.face_gaps_m) ASSERT_NEAR(g / gap_m, 1.0, 1e-3) << "at " << sigma << " Pa";
    // Widening the cutoff adds nothing but the show-through at the rows' end gaps: the rows
    // behind the adjacent one are shielded (unshielded, they would add up to 1e-3 sigma).
    if (std::isfinite(r.cutoff_stress_error)) {
      EXPECT_LT(std::abs(r.cutoff_stress_error), 1e-8) << "at " << sigma << " Pa";
      ++cutoff_measured;
    }
  }
  EXPECT_EQ(cutoff_measured, static_cast<int>(stages.size()));
  RecordProperty("worst_relative_void_ratio_error", std::to_string(worst));
}

// The same oracle with the relaxation solver (FIRE on per-platelet masses) and the balance
// criterion: the equilibria it finds are those of the physics, to the same 0.5 %, and every
// stage is certified balanced (forces, torques, no drift).
TEST(ParallelStackFire, ReproducesGouyChapmanVoidRatio) {
  const StackTheory theory_d = stack_theory({"NaCl:1e-3", 78.54});
  const std::vector<double> stages{1e4, 1e5, 1e6, 1e7};
  World w = parallel_stack(stack_rows(stages, theory_d), theory_d(stages.front()),
                           theory_d.table, Solver::fire);
  StageControl control = stack_control();
  control.criterion = StageControl::Criterion::balance;
  control.max_unbalanced_force_ratio = 1e-3;
  control.drift_window = 500;
  for (size_t k = 0; k < stages.size(); ++k) {
    const double sigma = stages[k];
    const StageRecord r = run_stage(w, static_cast<int>(k), sigma, control);
    EXPECT_TRUE(r.converged) << sigma << " Pa after " << r.steps;
    EXPECT_LT(r.unbalanced_force_ratio, 1e-3);
    EXPECT_LT(r.max_force_ratio, 1e-2);
    EXPECT_LT(r.void_ratio_drift, control.max_void_ratio_drift);
    EXPECT_NEAR(r.void_ratio / (2 * theory_d(sigma) / kT), 1.0, 0.005) << "at " << sigma << " Pa";
  }
}

INSTANTIATE_TEST_SUITE_P(Fluids, ParallelStack,
                         ::testing::Values(StackCase{"NaCl:1e-4", 78.54},
                                           StackCase{"NaCl:1e-3", 78.54},
                                           StackCase{"NaCl:1e-2", 78.54},
                                           StackCase{"CaCl2:1e-3", 78.54},
                                           StackCase{"NaCl:1e-3", 40.0},
                                           // its own theory with a Stern layer, and adsorption
                                           StackCase{"NaCl:1e-3", 78.54, 0.5, 6.0},
                                           StackCase{"CaCl2:1e-3", 78.54, 0.5, 20.0, 0.3, 2.0},
                                           // its own theory with attraction, below the barrier
                                           StackCase{"NaCl:3e-1", 78.54, 0, 0, 0, 0, 2.2e-20}),
                         [](const ::testing::TestParamInfo<StackCase>& info) {
                           // NaCl_1e_3_eps78: letters, digits and '_' only (gtest's rule)
                           std::string name = std::string(info.param.electrolyte) + "_eps" +
                                              std::to_string(static_cast<int>(info.param.eps_r));
                           if (info.param.stern_nm > 0) name += "_stern";
                           if (info.param.sites_per_nm2 > 0) name += "_adsorbing";
                           if (info.param.hamaker_j > 0) name += "_vdw";
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

namespace {
// Platelets of thickness 1 nm given as (x, y, angle, length) in nm, in a 1 um cell, with
// every pair listed.
std::vector<double> gaps_nm(const std::vector<std::array<double, 4>>& spec) {
  Platelets p;
  p.resize(spec.size());
  for (size_t i = 0; i < spec.size(); ++i) {
    p.position_m[i] = Vec2(spec[i][0], spec[i][1]) * 1e-9;
    p.angle_rad[i] = spec[i][2];
    p.length_m[i] = spec[i][3] * 1e-9;
  }
  PeriodicCell cell;
  cell.width_m = cell.height_m = 1e-6;
  std::vector<NeighborPair> pairs;
  for (auto [i, j] : brute_force_pairs(p, cell, 1e-7)) {
    NeighborPair pair;
    pair.i = i;
    pair.j = j;
    pairs.push_back(pair);
  }
  std::vector<double> gaps = face_gaps_m(p, cell, 1e-9, pairs);
  for (double& g : gaps) g *= 1e9;
  std::sort(gaps.begin(), gaps.end());
  return gaps;
}
}  // namespace

TEST(FaceGaps, OnlyNeighboursThatSeeEachOtherCount) {
  using G = std::vector<double>;
  const auto near = [](const G& got, const G& want) {
    if (got.size() != want.size()) return false;
    for (size_t k = 0; k < got.size(); ++k)
      if (std::abs(got[k] - want[k]) > 1e-9) return false;
    return true;
  };
  // Three parallel platelets 3 nm apart: a-c and c-b, not a-b behind c.
  const G stack = gaps_nm({{{0, 0, 0, 20}, {0, 3, 0, 20}, {0, 6, 0, 20}}});
  EXPECT_TRUE(near(stack, {2, 2})) << ::testing::PrintToString(stack);
  // Without the middle one, a-b across 6 nm.
  EXPECT_TRUE(near(gaps_nm({{{0, 0, 0, 20}, {0, 6, 0, 20}}}), G{5}));
  // A steep platelet (not a face neighbour itself) across the whole facing region shields.
  EXPECT_TRUE(gaps_nm({{{0, 0, 0, 20}, {0, 6, 0, 20}, {0, 3, 0.2, 24}}}).empty());
  // A short one over a quarter of it does not: a-b, a-c, c-b.
  const G partial = gaps_nm({{{0, 0, 0, 20}, {0, 6, 0, 20}, {7.5, 3, 0, 5}}});
  EXPECT_TRUE(near(partial, {2, 2, 5})) << ::testing::PrintToString(partial);
  // Offset halves: the facing region is the overlap, and its middle sets the gap.
  EXPECT_TRUE(near(gaps_nm({{{0, 0, 0, 20}, {10, 4, 0, 20}}}), G{3}));
  // Too inclined to count (sin 0.2), or not facing at all (end to end).
  EXPECT_TRUE(gaps_nm({{{0, 0, 0, 20}, {0, 4, 0.2014, 20}}}).empty());
  EXPECT_TRUE(gaps_nm({{{0, 0, 0, 20}, {21, 0, 0, 20}}}).empty());
}

namespace {
// Two parallel platelets of length L, the lower one 1e12 times heavier, in a cell big enough
// that no image interacts; the upper one is pushed down by force_n_per_m.
struct Pair {
  std::shared_ptr<pb::TabulatedPressureLaw> law;
  std::unique_ptr<World> world;
};
// The upper one may be tilted anticlockwise by tilt_rad, with its lower (left) end kept at the
// given half-gap: the closest approach stays fixed.
// With max_interval > 1 the double layer is held between evaluations (multiple time steps).
// With third_length_m > 0 a third, free platelet of that length lies 300 nm below the pair,
// beyond its cutoff.
Pair two_platelets(double half_gap_m, double tilt_rad, const char* salt = "NaCl:1e-3",
                   int max_interval = 1, double hold_fraction = 0.25,
                   Solver solver = Solver::dynamics, FireMasses masses = FireMasses::stiffness,
                   double third_length_m = 0.0) {
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte(salt, 0.0);
  auto law = std::make_shared<pb::TabulatedPressureLaw>(
      pb::TabulatedPressureLaw::exact(fluid, pb::Surface::from_cec(1.0, 800.0)));
  const double length = 200e-9;
  Platelets p;
  p.resize(2);
  p.position_m = {Vec2(400e-9, 400e-9),
                  Vec2(400e-9, 400e-9 + kT + 2 * half_gap_m + 0.5 * length * std::sin(tilt_rad))};
  p.angle_rad = {0.0, tilt_rad};
  p.length_m = {length, length};
  if (third_length_m > 0.0) {
    p.resize(3);
    p.position_m[2] = Vec2(400e-9, 100e-9);
    p.angle_rad[2] = 0.0;
    p.length_m[2] = third_length_m;
  }
  ContactLaw contact;
  contact.friction = 0.0;
  Numerics num;
  num.damping = Damping::local;
  num.damping_coefficient = 0.7;
  num.double_layer_max_interval = max_interval;
  num.double_layer_hold_fraction = hold_fraction;
  num.solver = solver;
  num.fire.masses = masses;
  auto w = std::make_unique<World>(p, PeriodicCell{800e-9, 800e-9}, kT, kRho, contact, num);
  DoubleLayer ddl;
  ddl.law = law;
  ddl.cutoff_half_gap_m = 60e-9;
  ddl.floor_half_gap_m = 0.05e-9;
  ddl.panels = 16;
  w->set_double_layer(ddl);
  return {law, std::move(w)};
}
}  // namespace

// Verification 2: under a normal force per length F, two platelets settle at the half-gap the
// PB module gives for the pressure F / L; also with the double layer held between evaluations
// (multiple time steps), which must not move the equilibrium.
TEST(DoubleLayerPair, SettlesAtThePbHalfGap) {
  for (int max_interval : {1, 64}) {
    for (double pressure : {2e4, 1e6}) {  // soft and stiff double layer
      const double length = 200e-9;
      auto pair = two_platelets(5e-9, 0.0, "NaCl:1e-3", max_interval);
      World& w = *pair.world;
      w.platelets().mass_kg_per_m[0] *= 1e12;
      w.platelets().inertia_kg_m[0] *= 1e12;
      w.platelets().external_force_n_per_m[1] = Vec2(0.0, -pressure * length);
      w.refresh_forces();
      // Until the gap stops moving: less than 1e-12 of it over 500 steps. (The load acts on one
      // platelet, so the pair as a whole keeps accelerating and its kinetic energy grows: a
      // test on it never ended the loop before its 400 rounds.)
      auto gap_of = [&] {
        return w.platelets().position_m[1].y() - w.platelets().position_m[0].y() - kT;
      };
      double last = HUGE_VAL;
      int rounds = 0;
      for (; rounds < 400; ++rounds) {
        w.run(500);
        if (rounds > 20 && std::abs(gap_of() - last) < 1e-12 * gap_of()) break;
        last = gap_of();
      }
      EXPECT_LT(rounds, 400) << pressure << " Pa, max interval " << max_interval;
      const double gap = gap_of();
      const double expected = pb::half_gap_for_pressure(
          *pair.law, pressure, pair.law->min_half_gap_m(), pair.law->max_half_gap_m());
      EXPECT_NEAR(0.5 * gap / expected, 1.0, 0.005)
          << pressure << " Pa, max interval " << max_interval;
      EXPECT_NEAR(w.platelets().angle_rad[1], 0.0, 1e-9);
      if (max_interval > 1 && pressure < 1e5) {  // the hold was used (at 1 MPa dt is the
                                                  // double layer's: n = 1)
        EXPECT_GT(2 * w.step_count(), 8 * w.double_layer_evaluations()) << pressure << " Pa";
      }
    }
  }
}

// The same with the relaxation solver, which scales the masses itself: the pair squeezed by
// opposite forces (no platelet is held) comes to balance at the PB half-gap, also with the
// double layer held between evaluations.
TEST(DoubleLayerPair, FireSettlesAtThePbHalfGap) {
  for (int max_interval : {1, 64}) {
    for (double pressure : {2e4, 1e6}) {
      const double length = 200e-9;
      auto pair = two_platelets(5e-9, 0.0, "NaCl:1e-3", max_interval, 0.25, Solver::fire);
      World& w = *pair.world;
      w.platelets().external_force_n_per_m[0] = Vec2(0.0, pressure * length);
      w.platelets().external_force_n_per_m[1] = Vec2(0.0, -pressure * length);
      w.refresh_forces();
      w.reset_fire();
      double residual = HUGE_VAL;
      for (int k = 0; k < 200 && !(residual < 1e-9); ++k) {
        w.run(100);
        w.refresh_double_layer();  // judged on fresh forces, as a stage is
        residual = w.platelets().force_n_per_m[1].norm() / (pressure * length);
      }
      EXPECT_LT(residual, 1e-9) << pressure << " Pa, max interval " << max_interval;
      const double gap = w.platelets().position_m[1].y() - w.platelets().position_m[0].y() - kT;
      const double expected = pb::half_gap_for_pressure(
          *pair.law, pressure, pair.law->min_half_gap_m(), pair.law->max_half_gap_m());
      EXPECT_NEAR(0.5 * gap / expected, 1.0, 0.005)
          << pressure << " Pa, max interval " << max_interval;
      EXPECT_NEAR(w.platelets().angle_rad[1], 0.0, 1e-9);
      RecordProperty("steps_" + std::to_string(max_interval) + "_" +
                         std::to_string(static_cast<int>(pressure)),
                     std::to_string(w.step_count()));
      if (max_interval > 1 && pressure < 1e5) {  // the hold was used
        EXPECT_GT(2 * w.step_count(), 8 * w.double_layer_evaluations()) << pressure << " Pa";
      }
    }
  }
}

// FIRE's masses (docs/numerics.md, "Relaxation solver"). From rest its first step sets v = dt F
// / m' for every platelet. The pair at a 0.3 nm half-gap is held stiffly by its double layer, a
// free platelet half as long is not. With numerics.fire_masses = "stiffness" each is scaled to
// its own stiffness, so v m / F differs between them; with "true" the masses keep their true
// ratios, so v m / F is one number for all three (as a = F / m under dynamics), and the free
// platelet is as much heavier than its true mass as the stiff pair needs.
TEST(DoubleLayerPair, FireTrueMassRatiosAccelerateAsDynamics) {
  auto ratios = [](FireMasses masses) {
    auto pair = two_platelets(0.3e-9, 0.0, "NaCl:1e-3", 1, 0.25, Solver::fire, masses, 100e-9);
    World& w = *pair.world;
    const double load = 1e5 * 200e-9;
    w.platelets().external_force_n_per_m = {Vec2(0.0, load), Vec2(0.0, -0.5 * load),
                                             Vec2(0.0, 0.1 * load)};
    w.refresh_forces();
    w.reset_fire();
    const std::vector<Vec2> force = w.platelets().force_n_per_m;
    w.run(1);
    std::vector<double> out;
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_GT(std::abs(force[i].y()), 0.0);
      out.push_back(w.platelets().velocity_m_per_s[i].y() * w.platelets().mass_kg_per_m[i] /
                    (force[i].y() * w.time_step_s()));
    }
    return out;
  };
  const auto own = ratios(FireMasses::stiffness), true_ratios = ratios(FireMasses::true_ratios);
  // stiffness: the free platelet moves with the lightest mass, its own (m / m' = 1); the pair
  // is heavier than its true mass, by its stiffness.
  EXPECT_NEAR(own[2], 1.0, 1e-12);
  EXPECT_LT(own[0], 0.9);
  EXPECT_NEAR(own[0], own[1], 1e-12 * own[0]);
  // true: one factor for all, set by the pair, so the free platelet is heavier than its mass.
  EXPECT_NEAR(true_ratios[0], own[0], 1e-12 * own[0]);
  for (size_t i = 1; i < 3; ++i) EXPECT_NEAR(true_ratios[i], true_ratios[0], 1e-12 * own[0]);
}

// Inclined platelets at the same closest approach: the repulsion falls with the inclination and
// its line of action moves toward the closer ends (Anandarajah & Lu 1991).
TEST(DoubleLayerPair, InclinationLowersTheForceAndMovesItTowardTheCloserEnds) {
  double last_force = HUGE_VAL, last_arm = -1.0;
  for (double degrees : {0.0, 1.0, 2.0, 4.0}) {
    auto pair = two_platelets(3e-9, degrees * M_PI / 180.0);
    const World& w = *pair.world;
    // Tilted anticlockwise about its centre, the upper platelet's left end is the closer one.
    const double force = w.platelets().force_n_per_m[1].y();
    const double arm =
        -w.platelets().torque_n[1] / force;  // lever of the resultant from the centre
    EXPECT_GT(force, 0.0);
    EXPECT_LT(force, last_force) << degrees;
    if (degrees == 0.0) {
      EXPECT_NEAR(arm, 0.0, 1e-12);
    } else {
      EXPECT_GT(arm, last_arm) << degrees;  // the resultant moves toward the closer (left) end
    }
    // Equal and opposite, and the moments balance about any point (one line of action).
    EXPECT_NEAR((w.platelets().force_n_per_m[0] + w.platelets().force_n_per_m[1]).norm(), 0.0,
                1e-12 * force);
    const Vec2 c0 = w.platelets().position_m[0], c1 = w.platelets().position_m[1];
    const double total_moment = w.platelets().torque_n[0] + w.platelets().torque_n[1] +
                                cross(c1 - c0, w.platelets().force_n_per_m[1]);
    EXPECT_NEAR(total_moment, 0.0, 1e-9 * force * 200e-9);
    last_force = force;
    last_arm = arm;
  }
}

// The time step follows the double layer's stiffness: as the gap closes dPi/dh grows and dt
// falls below the contact law's, to factor x 2 / omega of the stiffest sampled mode.
TEST(DoubleLayerPair, TimeStepFollowsTheDoubleLayerStiffness) {
  auto far = two_platelets(20e-9, 0.0);
  auto near = two_platelets(0.3e-9, 0.0);
  EXPECT_LT(near.world->time_step_s(), 0.7 * far.world->time_step_s());
  // Independent bound: the pair's stiffness from the law's slope, k = |dPi/dh| L / 2 per
  // platelet side, sampled twice; omega^2 = 12 (2k/m)(1 + 3) for a rod.
  const double length = 200e-9, m = kRho * length * kT;
  const double k = 0.5 * std::abs(near.law->evaluate(0.3e-9).dpressure_dh_pa_per_m) * length * 0.5;
  const double omega = std::sqrt(12.0 * 2.0 * k / m * 4.0);
  EXPECT_NEAR(near.world->time_step_s() / (0.5 * 2.0 / omega), 1.0, 0.02);
  // And it is stable: pushed hard at a small gap, the pair settles instead of blowing up.
  World& w = *near.world;
  w.platelets().mass_kg_per_m[0] *= 1e12;
  w.platelets().inertia_kg_m[0] *= 1e12;
  w.platelets().external_force_n_per_m[1] = Vec2(0.0, -near.law->pressure_pa(0.2e-9) * length);
  w.refresh_forces();
  EXPECT_NO_THROW(w.run(20000));
  const double gap = w.platelets().position_m[1].y() - w.platelets().position_m[0].y() - kT;
  EXPECT_NEAR(0.5 * gap / 0.2e-9, 1.0, 0.01);
}

// Multiple time steps: each platelet's double layer is held for n steps, n the largest with
// n dt within a quarter of its own stable step (factor x 2 / omega, omega from the law's slope
// as above), so the hold shortens as the gap closes and dPi/dh grows. Pushed from 5 to 4 nm,
// the pair settles where it should; held 128 times as long (hold fraction 32), the same pair
// diverges. (The line printed gives the margin, docs/numerics.md, "Multiple time steps".)
TEST(DoubleLayerMultipleTimeSteps, HoldFollowsTheStiffnessAndKeepsThePairStable) {
  const double length = 200e-9, m = kRho * length * kT;
  int last_interval = 1 << 30;
  for (double h : {20e-9, 10e-9, 5e-9, 3e-9, 0.3e-9}) {  // measured n = 38, 12, 4, 2, 1
    auto pair = two_platelets(h, 0.0, "NaCl:1e-3", 100000);
    const World& w = *pair.world;
    const double k = 0.5 * std::abs(pair.law->evaluate(h).dpressure_dh_pa_per_m) * length * 0.5;
    const double dt_ddl = 0.5 * 2.0 / std::sqrt(12.0 * 2.0 * k / m * 4.0);
    const int n = w.double_layer_interval();
    if (n > 1) {
      EXPECT_LE(n * w.time_step_s(), 0.25 * dt_ddl * 1.02) << h;
    }
    EXPECT_GT((n + 1) * w.time_step_s(), 0.25 * dt_ddl * 0.98) << h;
    EXPECT_LT(n, last_interval) << h;
    last_interval = n;
  }
  EXPECT_EQ(last_interval, 1);  // at 0.3 nm the double layer sets dt itself: no hold
  const double h_end = 4e-9;  // pushed from 5 nm to settle at 4 nm
  auto settle = [&](double hold_fraction) {
    auto pair = two_platelets(5e-9, 0.0, "NaCl:1e-3", 100000, hold_fraction);
    World& w = *pair.world;
    w.platelets().mass_kg_per_m[0] *= 1e12;
    w.platelets().inertia_kg_m[0] *= 1e12;
    w.platelets().external_force_n_per_m[1] = Vec2(0.0, -pair.law->pressure_pa(h_end) * length);
    w.refresh_forces();
    double worst = 0.0;  // the largest relative gap error over the last 10000 steps
    try {
      w.run(20000);
      for (int k = 0; k < 20; ++k) {
        w.run(500);
        const double gap = w.platelets().position_m[1].y() - w.platelets().position_m[0].y() - kT;
        worst = std::max(worst, std::abs(0.5 * gap / h_end - 1.0));
      }
    } catch (const DivergenceError&) {
      worst = HUGE_VAL;
    }
    return std::pair{worst, w.double_layer_interval()};
  };
  const auto [stable, n_stable] = settle(0.25);
  EXPECT_GE(n_stable, 2);  // held, not evaluated every step
  EXPECT_LT(stable, 0.01);
  const double unstable = settle(32.0).first;
  EXPECT_GT(unstable, 0.05);
  // For the record (docs/numerics.md): the margin, at hold fraction 8.
  std::printf("hold 0.25: n %d, gap error %.2g; hold 8: gap error %.2g; hold 32: gap error %.2g\n",
              n_stable, stable, settle(8.0).first, unstable);
}

// The tabulated law against `pb-direct` (a CVODE solve at every ray) in the loaded stack: at each
// stage's configuration the two give the same stress to 1e-8, so the stage's void ratio moves
// by |d ln e / d ln sigma| times that, far below the 1e-6 asked for.
TEST(DoubleLayerDirect, TabulatedLawMatchesDirectSolvesInTheStack) {
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl:1e-3", 0.0);
  const pb::Surface surface = pb::Surface::from_cec(1.0, 800.0);
  auto table =
      std::make_shared<pb::TabulatedPressureLaw>(pb::TabulatedPressureLaw::exact(fluid, surface));
  auto direct = std::make_shared<pb::DirectPressureLaw>(fluid, surface);
  auto theory_d = [&](double sigma) {
    return pb::half_gap_for_pressure(*table, sigma, table->min_half_gap_m(),
                                     table->max_half_gap_m());
  };
  const std::vector<double> stages = {1e4, 1e5, 1e6, 1e7};
  const int rows = stack_rows(stages, theory_d);
  World w = parallel_stack(rows, theory_d(stages.front()), table);
  const StageControl control = stack_control();
  double worst = 0.0;
  for (size_t k = 0; k < stages.size(); ++k) {
    const StageRecord r = run_stage(w, static_cast<int>(k), stages[k], control);
    ASSERT_TRUE(r.converged);
    DoubleLayer ddl = *w.double_layer();
    const double with_table = w.stress().yy;
    const double e_table = w.void_ratio();
    ddl.law = direct;
    w.set_double_layer(ddl);  // same configuration, forces from direct solves
    const double with_direct = w.stress().yy;
    EXPECT_NEAR(with_direct / with_table, 1.0, 1e-8) << stages[k];
    worst = std::max(worst, std::abs(with_direct / with_table - 1.0));
    // |d ln e / d ln sigma| of the theory at this stage, by a finite difference.
    const double slope =
        std::abs(std::log(theory_d(1.01 * stages[k]) / theory_d(stages[k])) / std::log(1.01));
    EXPECT_LT(slope * std::abs(with_direct / with_table - 1.0), 1e-6);
    EXPECT_EQ(w.void_ratio(), e_table);
    ddl.law = table;
    w.set_double_layer(ddl);
  }
  RecordProperty("worst_relative_stress_difference", std::to_string(worst));
  std::printf("tabulated vs pb-direct: worst relative stress difference %.3g\n", worst);
}

namespace {
// A random isotropic assembly with the double layer on and no contact engaged: the force
// oracle is the energy itself.
std::unique_ptr<World> random_ddl_world(unsigned seed, double clearance_fraction,
                                        std::shared_ptr<const pb::PressureLaw> law,
                                        Damping damping = Damping::none,
                                        bool candidate_filter = true, double friction = 0.0,
                                        int max_interval = 1, int threads = 1,
                                        double skin_fraction = 0.3,
                                        Solver solver = Solver::dynamics) {
  const int n = 120;
  LengthDistribution lengths;
  lengths.kind = LengthDistribution::Kind::uniform;
  lengths.a = 20 * kT;
  lengths.b = 50 * kT;
  const double side = std::sqrt(n * 35 * kT * kT * 12.0);
  PeriodicCell cell{side, side};
  std::mt19937_64 rng(seed);
  Platelets p = random_sequential(n, cell, kT, lengths, Orientation{}, rng, clearance_fraction);
  ContactLaw contact;  // elastic and frictionless: the energy check includes its springs
  contact.friction = friction;
  contact.damping_ratio = 0.0;
  Numerics num;
  num.damping = damping;
  num.damping_coefficient = damping == Damping::none ? 0.0 : 0.7;
  num.candidate_filter = candidate_filter;
  num.double_layer_skin_fraction = skin_fraction;  // 0.3: the filters' tests want rebuilds
  num.double_layer_max_interval = max_interval;
  num.threads = threads;
  num.solver = solver;
  auto w = std::make_unique<World>(p, cell, kT, kRho, contact, num);
  DoubleLayer ddl;
  ddl.law = std::move(law);
  ddl.cutoff_half_gap_m = 15e-9;
  ddl.floor_half_gap_m = 0.05e-9;
  ddl.panels = 4;
  w->set_double_layer(ddl);
  return w;
}

std::shared_ptr<pb::TabulatedPressureLaw> nacl_table(double conc) {
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl", conc);
  return std::make_shared<pb::TabulatedPressureLaw>(
      pb::TabulatedPressureLaw::exact(fluid, pb::Surface::from_cec(1.0, 800.0)));
}
}  // namespace

// The cutoff's cost (StageRecord::cutoff_stress_error) against its closed form: two aligned
// platelets L = 200 nm long at a half-gap h beyond the cutoff, so at the stage's cutoff the
// double layer carries nothing, and a wider cutoff adds Pi(h) over the facing length (L less
// the end tapers' t/2, which the pieces integrate exactly) times the branch 2h + t, over the
// cell's area.
TEST(DoubleLayerCutoff, ItsCostIsTheStressOfTheDroppedGaps) {
  auto law = nacl_table(1e-3);
  const double h = pb::half_gap_for_pressure(*law, 300.0, 1e-10, 1e-6);
  const double h_cut = pb::half_gap_for_pressure(*law, 1e3, 1e-10, 1e-6);
  Pair pair = two_platelets(h, 0.0);
  World& w = *pair.world;
  DoubleLayer ddl = *w.double_layer();
  ddl.law = law;
  ddl.quadrature = DoubleLayer::Quadrature::pieces;
  ddl.cutoff_half_gap_m = h_cut;
  w.set_double_layer(ddl);
  ASSERT_EQ(w.double_layer_sigma_yy_pa(), 0.0);
  const double sigma = 1e6;
  const double expected =
      law->pressure_pa(h) * (200e-9 - 0.5 * kT) * (2 * h + kT) / w.cell().area_m2() / sigma;
  const CutoffCost cost = cutoff_stress_error(w, 100.0, sigma);
  EXPECT_NEAR(cost.stress_error / expected, 1.0, 1e-6);
  EXPECT_NEAR(cost.reference_pressure_pa / 100.0, 1.0, 1e-5);
  EXPECT_EQ(w.double_layer_sigma_yy_pa(), 0.0);  // w itself unchanged
  // Asked for a cutoff beyond what the 800 nm cell allows (the list's reach, L + t + 2 h +
  // skin, below 400 nm): as far as it allows, which here adds the same gap.
  const CutoffCost widest = cutoff_stress_error(w, 1e-9, sigma);
  EXPECT_NEAR(widest.stress_error / expected, 1.0, 1e-6);
  const double h_max = 0.5 * (0.999 * (400e-9 - 200e-9) - 2 * kT - kT);
  EXPECT_NEAR(widest.reference_pressure_pa / law->pressure_pa(h_max), 1.0, 1e-5);
  // No wider cutoff than w's own: not measured.
  EXPECT_TRUE(std::isnan(cutoff_stress_error(w, 2e3, sigma).stress_error));
}

namespace {
// The worst difference between w's forces and torques and central differences of its
// double-layer energy, over every coordinate of every platelet, relative to the largest force
// (times the length for torques); and how many coordinates were checked.
struct GradientCheck {
  double worst = 0.0;
  int checked = 0;
};
GradientCheck gradient_error(World& w, size_t platelets = SIZE_MAX) {
  const Platelets ref = w.platelets();
  double scale = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) scale = std::max(scale, ref.force_n_per_m[i].norm());
  EXPECT_GT(scale, 0.0);
  GradientCheck g;
  for (size_t i = 0; i < std::min(platelets, ref.size()); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double base =
          std::getenv("CLAYDEM_STEP") ? std::atof(std::getenv("CLAYDEM_STEP")) : 1e-13;
      const double step = c < 2 ? base : base / ref.length_m[i];
      double e[2];
      for (int sgn = 0; sgn < 2; ++sgn) {
        w.platelets() = ref;
        const double delta = sgn == 0 ? step : -step;
        if (c < 2)
          w.platelets().position_m[i][c] += delta;
        else
          w.platelets().angle_rad[i] += delta;
        w.refresh_forces();
        e[sgn] = w.double_layer_energy_j_per_m();
      }
      const double numeric = -(e[0] - e[1]) / (2 * step);
      const double analytic = c < 2 ? ref.force_n_per_m[i][c] : ref.torque_n[i];
      const double unit = c < 2 ? scale : scale * ref.length_m[i];
      if (std::getenv("CLAYDEM_DEBUG") && std::abs(numeric - analytic) / unit > 1e-5)
        std::printf("platelet %zu coord %d numeric %g analytic %g\n", i, c, numeric, analytic);
      g.worst = std::max(g.worst, std::abs(numeric - analytic) / unit);
      ++g.checked;
    }
  }
  return g;
}
}  // namespace

// Forces and torques are the exact gradient of the double-layer energy: central differences of
// the energy in every coordinate of every platelet, in a random assembly where samples sit on
// the end tapers, the inclination window and shielded second hits.
TEST(DoubleLayerEnergy, ForcesAreTheGradientOfTheEnergy) {
  for (auto rule : {DoubleLayer::Quadrature::panels, DoubleLayer::Quadrature::pieces}) {
    auto w = random_ddl_world(3, 3.0, nacl_table(1e-3));
    DoubleLayer d = *w->double_layer();
    d.quadrature = rule;
    w->set_double_layer(d);
    ASSERT_EQ(w->contact_count(), 0);
    const GradientCheck g = gradient_error(*w);
    const bool pieces = rule == DoubleLayer::Quadrature::pieces;
    EXPECT_EQ(g.checked, 360);
    EXPECT_LT(g.worst, 1e-5) << (pieces ? "pieces" : "panels");
    std::printf("%s: worst gradient error %.3g of the largest force\n",
                pieces ? "pieces" : "panels", g.worst);
  }
}

// Without damping the total energy (kinetic plus double layer) is conserved: the interaction
// does no net work round a cycle, however platelets slide past ends and shield each other.
// A non-conservative scheme (force along one face's normal, samples switching on and off at
// the ends) heats the sample without bound instead.
TEST(DoubleLayerEnergy, UndampedAssemblyConservesEnergy) {
  auto w = random_ddl_world(5, 1.5, nacl_table(1e-3));
  auto total = [&] {
    return w->double_layer_energy_j_per_m() + w->potential_energy_j_per_m() +
           w->platelets().kinetic_energy_j_per_m();
  };
  const double e0 = total();
  double worst = 0.0, peak_kinetic = 0.0;
  for (long k = 0; k < claydem::test::scaled(40); ++k) {
    w->run(500);
    const double ke = w->platelets().kinetic_energy_j_per_m();
    peak_kinetic = std::max(peak_kinetic, ke);
    worst = std::max(worst, std::abs(total() - e0));
    if (std::getenv("CLAYDEM_DEBUG"))
      std::printf("%ld total/e0 %.6f ke/e0 %.4f contacts %ld dt %.3g\n", k, total() / e0, ke / e0,
                  w->contact_count(), w->time_step_s());
  }
  EXPECT_GT(peak_kinetic, 0.3 * e0);  // the energy did move into motion
  EXPECT_LT(worst,
            5e-3 * e0);  // measured 2.4e-3 (a force-along-the-normal scheme heats without bound)
  RecordProperty("relative_energy_drift", std::to_string(worst / e0));
}

// With local damping the same assembly comes to rest at fixed volume: its mean kinetic energy
// over steps 30000-40000 is below 1e-3 of the double-layer energy (measured 3e-4; the old,
// non-conservative scheme kept it at several per cent, however long it ran).
TEST(DoubleLayerEnergy, DampedAssemblyComesToRest) {
  auto w = random_ddl_world(5, 1.5, nacl_table(1e-3), Damping::local);
  w->run(30000);
  // Rearrangement bursts come and go (single samples up to ~1e-3): judge the mean over a window.
  double sum = 0.0;
  const int samples = 20;
  for (int k = 0; k < samples; ++k) {
    w->run(500);
    sum += w->platelets().kinetic_energy_j_per_m();
  }
  EXPECT_LT(sum / samples, 1e-3 * w->double_layer_energy_j_per_m());
}

namespace {
// Runs both worlds the same number of steps; their cells, positions and angles must then be
// the same bits.
void run_side_by_side(World& a, World& b, long steps) {
  a.run(steps);
  b.run(steps);
  ASSERT_EQ(a.cell().height_m, b.cell().height_m) << "after step " << a.step_count();
  const auto& pa = a.platelets();
  const auto& pb = b.platelets();
  for (size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa.position_m[i], pb.position_m[i])
        << "platelet " << i << " after step " << a.step_count();
    ASSERT_EQ(pa.angle_rad[i], pb.angle_rad[i])
        << "platelet " << i << " after step " << a.step_count();
  }
}
}  // namespace

// A stage is judged on fresh forces: after held steps, refresh_double_layer gives the double
// layer's stress that an evaluation from scratch gives (World::double_layer_quadrature_error
// evaluates it along its own path), where the held one differs.
TEST(DoubleLayerMultipleTimeSteps, RefreshGivesTheFreshDoubleLayer) {
  auto w = random_ddl_world(5, 1.5, nacl_table(1e-3), Damping::local, true, 0.0, 64);
  w->run(2000);
  ASSERT_GE(w->double_layer_interval(), 2);
  double fresh = 0.0, held = 0.0;
  for (int k = 0; k < 100; ++k) {  // up to a step whose held stress is measurably stale
    w->run(1);
    fresh = w->double_layer_quadrature_error(8).sigma_yy_pa;
    held = w->double_layer_sigma_yy_pa();
    if (std::abs(held - fresh) > 1e-9 * std::abs(fresh)) break;
  }
  ASSERT_GT(std::abs(held - fresh), 1e-9 * std::abs(fresh));
  w->refresh_double_layer();
  EXPECT_NEAR(w->double_layer_sigma_yy_pa(), fresh, 1e-12 * std::abs(fresh));
}

// Each platelet's double layer is computed on its own and the shares are summed in platelet
// order, so its forces are the same bits on any thread count (no contact acts here; with
// contacts: World.ThreadCountChangesNoBit).
TEST(DoubleLayerMultipleTimeSteps, ForcesDoNotDependOnTheThreadCount) {
  auto one = random_ddl_world(5, 1.5, nacl_table(1e-3), Damping::local, true, 0.0, 32, 1);
  auto two = random_ddl_world(5, 1.5, nacl_table(1e-3), Damping::local, true, 0.0, 32, 2);
  ASSERT_EQ(one->contact_count(), 0);
  ASSERT_NO_FATAL_FAILURE(run_side_by_side(*one, *two, 300));
  const auto& a = one->platelets();
  const auto& b = two->platelets();
  EXPECT_EQ(std::memcmp(a.force_n_per_m.data(), b.force_n_per_m.data(), a.size() * sizeof(Vec2)),
            0);
  EXPECT_EQ(std::memcmp(a.torque_n.data(), b.torque_n.data(), a.size() * sizeof(double)), 0);
  // ... and so are those of the fresh evaluation the quadrature-error report makes (it summed
  // per-thread buffers before).
  const auto q1 = one->double_layer_quadrature_error(16), q2 = two->double_layer_quadrature_error(16);
  EXPECT_EQ(q1.sigma_yy_pa, q2.sigma_yy_pa);
  EXPECT_EQ(q1.reference_sigma_yy_pa, q2.reference_sigma_yy_pa);
  EXPECT_EQ(q1.force_rms_error_n_per_m, q2.force_rms_error_n_per_m);
  EXPECT_EQ(q1.torque_rms_error_n, q2.torque_rms_error_n);
}

// A restart in the middle of a hold continues bit for bit: the held forces, the hold's age and
// length are in the checkpoint.
// Under FIRE the motion rule's records (where each source's targets were) are in it too.
TEST(DoubleLayerMultipleTimeSteps, RestartMidHoldIsBitIdentical) {
  for (int run = 0; run < 3; ++run) {
    const int threads = 1 + run % 2;
    const Solver solver = run < 2 ? Solver::dynamics : Solver::fire;
    auto make = [&] {
      auto w = random_ddl_world(5, solver == Solver::fire ? 3.0 : 1.5, nacl_table(1e-3),
                                solver == Solver::fire ? Damping::none : Damping::local, true,
                                0.0, 64, threads, 0.3, solver);
      if (solver == Solver::fire) w->set_stage_force_tolerance(0.01 * 2e5 * 35 * kT);
      w->set_height_control(HeightControl::stress_servo);
      w->servo().target_sigma_yy_pa = 2e5;
      w->servo().proportional_per_s = 1e7;
      w->servo().max_strain_rate_per_s = 1e7;
      return w;
    };
    auto straight = make();
    straight->run(3001);
    auto first = make();
    first->run(1501);
    ASSERT_GE(first->double_layer_interval(), 2);
    const auto path = std::filesystem::temp_directory_path() /
                      ("claydem_mts_ckpt_" + std::to_string(threads));
    first->save_checkpoint(path.string());
    auto resumed = make();
    resumed->load_checkpoint(path.string());
    resumed->run(1500);
    std::filesystem::remove(path);
    EXPECT_EQ(resumed->double_layer_evaluations(), straight->double_layer_evaluations());
    // Fewer than half the platelet-steps evaluated the double layer.
    // (Under FIRE this servo squeezes the sample at full rate: most sources move too far.)
    EXPECT_LT(straight->double_layer_evaluations(),
              straight->step_count() * 120 / (solver == Solver::fire ? 1.2 : 2.0))
        << (solver == Solver::fire ? "fire" : "dynamics");
    ASSERT_NO_FATAL_FAILURE(run_side_by_side(*straight, *resumed, 0));
    EXPECT_EQ(straight->stress().yy, resumed->stress().yy);
  }
}

// Under FIRE the motion rule holds a source while its stiffness times the largest motion,
// relative to it, of a platelet it acts on stays within a fraction of the stage's force
// tolerance (docs/numerics.md, "Holds under FIRE"): the held forces differ from fresh ones by
// about that much. The time
// rule, which does not see how far FIRE moves the platelets in a hold, lets them differ by
// far more. A free assembly relaxing under FIRE with a servo, compared every few steps with
// a fresh evaluation of a copy of itself.
TEST(DoubleLayerMultipleTimeSteps, MotionRuleBoundsTheHeldForceError) {
  struct Seen {
    double worst = 0.0;  // the largest mean |F_held - F_fresh| over the platelets, / tolerance
    double evaluations = 0.0;  // per platelet-step
  };
  const double tolerance = 0.01 * 2e5 * 35 * kT;  // a stage's, at 200 kPa
  auto follow = [&](double fraction) {
    auto w = random_ddl_world(5, 3.0, nacl_table(1e-3), Damping::none, true, 0.0, 64, 1, 0.3,
                              Solver::fire);
    // (the rule's fraction is the world's, 0.3: the tolerance scaled for another)
    const double own = Numerics{}.double_layer_hold_force_fraction;
    w->set_stage_force_tolerance(fraction > 0.0 ? tolerance * fraction / own : 0.0);
    w->set_height_control(HeightControl::stress_servo);
    w->servo().target_sigma_yy_pa = 2e5;
    w->servo().proportional_per_s = 1e7;
    w->servo().max_strain_rate_per_s = 1e7;
    w->refresh_forces();
    w->run(1000);  // under way: the servo near its target, the platelets still moving
    Seen seen;
    const long evaluations0 = w->double_layer_evaluations(), steps0 = w->step_count();
    for (int k = 0; k < 150; ++k) {
      w->run(7);
      World fresh = *w;
      fresh.refresh_double_layer();
      double sum = 0.0;
      for (size_t i = 0; i < w->platelets().size(); ++i) {
        sum += (w->platelets().force_n_per_m[i] - fresh.platelets().force_n_per_m[i]).norm();
      }
      const double mean = sum / static_cast<double>(w->platelets().size());
      seen.worst = std::max(seen.worst, mean / tolerance);
    }
    seen.evaluations = static_cast<double>(w->double_layer_evaluations() - evaluations0) /
                       static_cast<double>((w->step_count() - steps0) * w->platelets().size());
    return seen;
  };
  const Seen tight = follow(0.1), loose = follow(0.3), time = follow(0.0);
  std::printf("held-force error / tolerance (evaluations per platelet-step): motion rule at "
              "0.1 %.3g (%.3g), at 0.3 %.3g (%.3g); time rule %.3g (%.3g)\n",
              tight.worst, tight.evaluations, loose.worst, loose.evaluations, time.worst,
              time.evaluations);
  // Each platelet takes shares from several sources, and the rule's estimate is linear: the
  // error within 2.5 times the fraction (measured 0.22 and 0.51). The time rule's errors
  // exceed the tolerance itself (4.2), so a stage judged on fresh forces sees them as
  // unbalanced force.
  EXPECT_LT(tight.worst, 0.25);
  EXPECT_LT(loose.worst, 0.75);
  EXPECT_LT(loose.evaluations, tight.evaluations);  // a looser rule holds longer
  EXPECT_LT(tight.evaluations, 0.9);                // and the holds are used (0.70, 0.42)
  EXPECT_GT(time.worst, 1.0);
}

// The double layer's candidate filter (World::build_adjacency) leaves out listed neighbours
// that cannot act before the next list rebuild. Brute force: the same undamped assembly with
// every listed neighbour tested each step must follow the same trajectory bit for bit, through
// many rebuilds, rotations and platelets sliding past each other's ends.
TEST(DoubleLayerEnergy, CandidateFilterChangesNoBit) {
  auto filtered = random_ddl_world(5, 1.5, nacl_table(1e-3));
  auto w = random_ddl_world(5, 1.5, nacl_table(1e-3), Damping::none, false);
  for (long k = 0; k < claydem::test::scaled(40); ++k) {
    ASSERT_NO_FATAL_FAILURE(run_side_by_side(*filtered, *w, 500));
  }
  EXPECT_GT(filtered->neighbors().builds, claydem::test::scaled(20));  // redone many times
  // ... and it did leave most listed neighbours out.
  EXPECT_LT(filtered->double_layer_candidate_entries(), 0.6 * w->double_layer_candidate_entries());
}

// The Verlet skin only decides which pairs are listed, never what acts: the same undamped
// assembly with the double layer's default skin (2 t) and with 0.3 t follows the same
// trajectory bit for bit, though the lists are rebuilt at different steps.
TEST(DoubleLayerEnergy, SkinChangesNoBit) {
  auto thin = random_ddl_world(5, 1.5, nacl_table(1e-3));
  auto wide =
      random_ddl_world(5, 1.5, nacl_table(1e-3), Damping::none, true, 0.0, 1, 1, 2.0);
  for (long k = 0; k < claydem::test::scaled(20); ++k) {
    ASSERT_NO_FATAL_FAILURE(run_side_by_side(*thin, *wide, 500));
  }
  EXPECT_GT(thin->neighbors().builds, 2 * wide->neighbors().builds);
}

// The pair loop's filter (World::build_candidates) leaves out listed pairs whose centres cannot
// come within contact reach before the next rebuild, and clears their contact history as the
// per-step reach test would. Brute force: a frictional assembly compressed by the servo until
// platelets touch, sticking and sliding with contact history, must follow the same trajectory
// with every listed pair tested each step, bit for bit.
TEST(DoubleLayerEnergy, ContactFilterChangesNoBitUnderCompression) {
  auto make = [](bool filter) {
    auto w = random_ddl_world(7, 1.5, nacl_table(1e-3), Damping::local, filter, 0.5);
    w->set_height_control(HeightControl::stress_servo);
    w->servo().target_sigma_yy_pa = 5e6;
    w->servo().proportional_per_s = 2e8;
    w->servo().integral_per_s2 = 0.0;
    w->servo().max_strain_rate_per_s = 3e7;
    return w;
  };
  auto filtered = make(true), w = make(false);
  double most_coordination = 0.0;
  for (long k = 0; k < claydem::test::scaled(40); ++k) {
    ASSERT_NO_FATAL_FAILURE(run_side_by_side(*filtered, *w, 500));
    most_coordination = std::max(most_coordination, filtered->coordination());
  }
  std::printf("coordination up to %.2f, %d rebuilds, pair-loop candidates %zu of %zu listed\n",
              most_coordination, static_cast<int>(filtered->neighbors().builds),
              filtered->contact_candidate_pairs(), filtered->neighbors().pairs.size());
  // The contacts were engaged (the sanitizers' quarter of the steps reaches 0.45).
  EXPECT_GT(most_coordination, claydem::test::kSceneDivisor > 1 ? 0.3 : 0.5);
  EXPECT_GT(filtered->neighbors().builds, claydem::test::scaled(20));
  EXPECT_LT(filtered->contact_candidate_pairs(), 0.5 * w->contact_candidate_pairs());
}

namespace {
// The double layer's energy as the integral it approximates, for two platelets and nothing
// else: each face of each platelet, 0.5 x integral over the face of W V(h) along rays toward
// the other one (the definition in docs/numerics.md), by adaptive Gauss-Kronrod quadrature.
// Independent of the panels and of World's ray code.
double exact_pair_energy(const World& w, const Platelets& p) {
  const DoubleLayer& ddl = *w.double_layer();
  const double t = w.thickness_m();
  const double taper = ddl.end_taper_m > 0.0 ? ddl.end_taper_m : 0.5 * t;
  const double span = ddl.inclination_cos_on - ddl.inclination_cos_off;
  struct Face {
    Vec2 ca, ua, m, cb, ub;
    double half_b, taper, t, cutoff, cos_off, span;
    const GapEnergy* v;
  };
  auto integrand = [](double s, void* data) {
    const Face& f = *static_cast<const Face*>(data);
    const Vec2 x = f.ca + s * f.ua;
    const double det = cross(f.m, f.ub);
    const Vec2 r = f.cb - x;
    const double lambda = cross(r, f.ub) / det, mu = cross(r, f.m) / det;
    if (!(lambda > 0.0) || std::abs(mu) >= f.half_b) return 0.0;
    const double h = 0.5 * (lambda - f.t);
    if (h >= f.cutoff) return 0.0;
    const double window = smoothstep((f.half_b - std::abs(mu)) / std::min(f.taper, f.half_b)) *
                          smoothstep((std::abs(det) - f.cos_off) / f.span);
    return 0.5 * window * (*f.v)(h);
  };
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(4000);
  double energy = 0.0;
  for (int a = 0; a < 2; ++a) {
    const int b = 1 - a;
    const Vec2 ua = axis_of(p.angle_rad[a]), na(-ua.y(), ua.x());
    for (double side : {-1.0, 1.0}) {
      Face f{p.position_m[a],
             ua,
             side * na,
             p.position_m[b],
             axis_of(p.angle_rad[b]),
             0.5 * p.length_m[b],
             taper,
             t,
             ddl.cutoff_half_gap_m,
             ddl.inclination_cos_off,
             span,
             ddl.energy.get()};
      gsl_function fn{integrand, &f};
      double result = 0.0, error = 0.0;
      const double half_a = 0.5 * p.length_m[a];
      gsl_integration_qag(&fn, -half_a, half_a, 0.0, 1e-11, 4000, GSL_INTEG_GAUSS61, ws, &result,
                          &error);
      energy += result;
    }
  }
  gsl_integration_workspace_free(ws);
  return energy;
}
}  // namespace

// The quadrature converges to the integral it approximates, and World's estimate of its error
// (the forces with the configured panels against many more) is the true error. Oracle: the
// exact integral of the definition above and its central differences, for a pair tilted by 3
// degrees at a 0.6 nm closest half-gap (the pressure varies 30-fold along the face, as in a
// dense assembly).
TEST(DoubleLayerQuadrature, ConvergesToTheIntegralAndItsErrorEstimateIsTheTrueError) {
  auto pair = two_platelets(0.6e-9, 3.0 * M_PI / 180.0);
  World& w = *pair.world;
  const Platelets ref = w.platelets();
  // The exact force on the upper platelet, -dE/dc_b.
  Vec2 exact;
  for (int c = 0; c < 2; ++c) {
    const double step = 1e-13;
    Platelets moved = ref;
    moved.position_m[1][c] += step;
    const double up = exact_pair_energy(w, moved);
    moved.position_m[1][c] -= 2.0 * step;
    exact[c] = -(up - exact_pair_energy(w, moved)) / (2.0 * step);
  }
  const double exact_energy = exact_pair_energy(w, ref);
  auto with_panels = [&](int panels,
                         DoubleLayer::Quadrature rule = DoubleLayer::Quadrature::panels) {
    DoubleLayer d = *w.double_layer();
    d.panels = panels;
    d.quadrature = rule;
    w.set_double_layer(d);
    w.platelets() = ref;
    w.refresh_forces();
    return w.platelets().force_n_per_m[1];
  };
  // Converges to the integral: energy and force with 1024 panels per face.
  const Vec2 fine = with_panels(1024);
  EXPECT_NEAR(w.double_layer_energy_j_per_m() / exact_energy, 1.0, 1e-6);
  EXPECT_LT((fine - exact).norm(), 1e-4 * exact.norm());
  // The estimate at 4 panels against 1024 is the true error of 4 panels.
  const Vec2 coarse = with_panels(4);
  const double true_error = (coarse - exact).norm() / exact.norm();
  const auto q = w.double_layer_quadrature_error(1024);
  EXPECT_EQ(q.panels, 4);
  EXPECT_GT(true_error, 1e-3);  // a case where the error matters
  // Both platelets carry the same error (equal and opposite), so the rms is that error.
  const double estimate = q.force_rms_error_n_per_m / exact.norm();
  EXPECT_NEAR(estimate / true_error, 1.0, 0.05);
  // The estimate changes nothing: the forces are those of 4 panels still.
  EXPECT_EQ(w.platelets().force_n_per_m[1], coarse);
  // More panels, smaller error (8-point convergence once the taper is resolved).
  double last = HUGE_VAL;
  for (int panels : {16, 64, 256}) {
    const double err = (with_panels(panels) - exact).norm() / exact.norm();
    EXPECT_LT(err, last) << panels << " panels";
    last = err;
  }
  // The pieces: exact along each smooth piece, Gauss only where a window varies.
  const Vec2 pieces = with_panels(4, DoubleLayer::Quadrature::pieces);
  const double pieces_error = (pieces - exact).norm() / exact.norm();
  EXPECT_LT(pieces_error, 1e-7);
  EXPECT_NEAR(w.double_layer_energy_j_per_m() / exact_energy, 1.0, 1e-9);
  std::printf(
      "tilted pair: force error %.3g at 4 panels (estimate %.3g), %.3g at 256, %.3g "
      "with the pieces\n",
      true_error, estimate, last, pieces_error);
}

// The gap-energy table the double layer integrates (V, U, Pi, dPi/dh, and the local expansion
// that the pieces use) against the pressure law it is built from, by adaptive Gauss-Kronrod
// quadrature (GSL) of Pi and V, and the law's own slope. 1 mM NaCl, floor 0.05 nm, cutoff
// 60 nm.
TEST(DoubleLayerEnergy, TableMatchesTheLawAndItsIntegrals) {
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl:1e-3", 0.0);
  const auto law = pb::TabulatedPressureLaw::exact(fluid, pb::Surface::from_cec(1.0, 800.0));
  const double floor = 0.05e-9, cutoff = 60e-9;
  const GapEnergy table(law, floor, cutoff);
  struct Integrand {
    const pb::PressureLaw* law;
    const GapEnergy* table;
  } data{&law, &table};
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(2000);
  auto integrate = [&](double (*f)(double, void*), double a, double b) {
    gsl_function fn{f, &data};
    double result = 0.0, error = 0.0;
    gsl_integration_qag(&fn, a, b, 0.0, 1e-12, 2000, GSL_INTEG_GAUSS41, ws, &result, &error);
    return result;
  };
  auto two_pi = [](double h, void* d) {
    return 2.0 * static_cast<Integrand*>(d)->law->pressure_pa(h);
  };
  auto table_v = [](double h, void* d) { return static_cast<Integrand*>(d)->table->at(h).v; };
  double worst_v = 0, worst_u = 0, worst_p = 0, worst_slope = 0, worst_local = 0;
  for (double h = 1.013 * floor; h < cutoff; h *= 1.37) {
    const GapEnergy::Point e = table.at(h);
    const pb::PressureSample ps = law.evaluate(h);
    worst_v = std::max(worst_v, std::abs(e.v / integrate(two_pi, h, cutoff) - 1.0));
    worst_u = std::max(worst_u, std::abs(e.u / integrate(table_v, h, cutoff) - 1.0));
    worst_p = std::max(worst_p, std::abs(e.pressure_pa / ps.pressure_pa - 1.0));
    worst_slope =
        std::max(worst_slope, std::abs(e.dpressure_dh_pa_per_m / ps.dpressure_dh_pa_per_m - 1.0));
    // The local expansion about h reproduces the table across its interval.
    const GapEnergy::Local c = table.local(h);
    ASSERT_TRUE(c.holds(h) && c.lo_m < c.hi_m && c.hi_m < 1.02 * c.lo_m) << h;
    // local_over is local where it holds at both ends (the same coefficients, bit for bit),
    // and says so exactly where local's holds does, in either order of the ends.
    for (double span : {0.1, 0.5, 1.0, 3.0}) {
      const double a = h - span * (h - c.lo_m), b = h + span * (c.hi_m - h);
      for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, a}, std::pair{h, 1.5 * h}}) {
        GapEnergy::Local over;
        const bool holds = table.local_over(h, x, y, over);
        ASSERT_EQ(holds, c.holds(x) && c.holds(y)) << h << " " << x << " " << y;
        if (holds) {
          ASSERT_TRUE(over.lo_m == c.lo_m && over.hi_m == c.hi_m && over.h_m == c.h_m) << h;
          for (int i = 0; i < 6; ++i) ASSERT_EQ(over.c[i], c.c[i]) << h << " " << i;
        }
      }
    }
    for (double x : {c.lo_m + 1e-3 * (c.hi_m - c.lo_m), 0.5 * (c.lo_m + h), c.hi_m}) {
      const GapEnergy::Point q = c.at(x), r = table.at(x);
      worst_local = std::max({worst_local, std::abs(q.v / r.v - 1.0),
                              std::abs(q.pressure_pa / r.pressure_pa - 1.0),
                              std::abs(q.dpressure_dh_pa_per_m / r.dpressure_dh_pa_per_m - 1.0)});
    }
  }
  gsl_integration_workspace_free(ws);
  std::printf("table against the law: V %.2g, U %.2g, Pi %.2g, dPi/dh %.2g; local expansion %.2g\n",
              worst_v, worst_u, worst_p, worst_slope, worst_local);
  EXPECT_LT(worst_v, 1e-8);
  EXPECT_LT(worst_u, 1e-10);
  EXPECT_LT(worst_p, 1e-7);
  EXPECT_LT(worst_slope, 2e-5);
  EXPECT_LT(worst_local, 1e-12);
  // Below the floor Pi is held (V linear, U quadratic); beyond the cutoff nothing acts.
  const GapEnergy::Point at_floor = table.at(floor), below = table.at(0.5 * floor);
  EXPECT_NEAR(below.pressure_pa / law.pressure_pa(floor), 1.0, 1e-6);
  EXPECT_EQ(below.dpressure_dh_pa_per_m, 0.0);
  EXPECT_NEAR(below.v, at_floor.v + 2.0 * at_floor.pressure_pa * 0.5 * floor, 1e-9 * below.v);
  const GapEnergy::Local under = table.local(0.5 * floor);
  EXPECT_TRUE(under.holds(0.0) && !under.holds(1.01 * floor));
  EXPECT_NEAR(under.at(0.25 * floor).v / table.at(0.25 * floor).v, 1.0, 1e-14);
  const GapEnergy::Point beyond = table.at(1.5 * cutoff);
  EXPECT_EQ(beyond.v, 0.0);
  EXPECT_EQ(beyond.pressure_pa, 0.0);
  EXPECT_EQ(table.local(1.5 * cutoff).at(2.0 * cutoff).v, 0.0);
  GapEnergy::Local out;  // beyond the ends, local_over is local's one piece there too
  EXPECT_TRUE(table.local_over(1.5 * cutoff, 1.2 * cutoff, 3.0 * cutoff, out));
  EXPECT_FALSE(table.local_over(1.5 * cutoff, 0.9 * cutoff, 3.0 * cutoff, out));
  EXPECT_TRUE(table.local_over(0.5 * floor, 0.0, floor, out));
  EXPECT_FALSE(table.local_over(0.5 * floor, 0.0, 1.01 * floor, out));
}

namespace {
// A law that counts its calls and says whether it solves at each one (as pb-direct does).
class CountingLaw final : public pb::PressureLaw {
 public:
  CountingLaw(std::shared_ptr<const pb::PressureLaw> law, bool solves)
      : law_(std::move(law)), solves_(solves) {}
  pb::PressureSample evaluate(double h) const override {
    ++calls;
    return law_->evaluate(h);
  }
  std::string describe() const override { return "counting"; }
  bool solves_per_call() const override { return solves_; }
  mutable long calls = 0;

 private:
  std::shared_ptr<const pb::PressureLaw> law_;
  bool solves_;
};
}  // namespace

// pb-direct solves at every sample, a tabulated law only when the table is built; both give
// the same forces to the table's accuracy (measured 3e-11 of the largest).
TEST(DoubleLayerDirect, ADirectLawIsCalledAtEverySample) {
  for (auto rule : {DoubleLayer::Quadrature::panels, DoubleLayer::Quadrature::pieces}) {
    std::vector<double> fy[2];
    for (bool solves : {false, true}) {
      auto law = std::make_shared<CountingLaw>(nacl_table(1e-3), solves);
      auto w = random_ddl_world(3, 3.0, law);
      DoubleLayer ddl = *w->double_layer();
      ddl.quadrature = rule;
      w->set_double_layer(ddl);
      const long built = law->calls;
      w->refresh_forces();
      if (solves) {
        EXPECT_GT(law->calls - built, 120) << static_cast<int>(rule);
      } else {
        EXPECT_EQ(law->calls, built) << static_cast<int>(rule);
      }
      for (const Vec2& f : w->platelets().force_n_per_m) fy[solves].push_back(f.y());
    }
    double largest = 0.0, worst = 0.0;
    for (size_t i = 0; i < fy[0].size(); ++i) {
      largest = std::max(largest, std::abs(fy[0][i]));
      worst = std::max(worst, std::abs(fy[1][i] - fy[0][i]));
    }
    EXPECT_GT(largest, 0.0);
    std::printf("worst %.3g of the largest\n", worst / largest);
    EXPECT_LT(worst, 1e-9 * largest) << static_cast<int>(rule);
  }
}

// The DEM's model for one pair in the geometry of `claydem pb pair` (dem/double_layer_pair.hpp):
// a long stacked pair carries the parallel-plate pressure of the PB module over the facing
// length less the end tapers (half a thickness at each end, at half weight: L - t/2), with no
// lateral force or torque; B turned anticlockwise feels the restoring torque of the model.
TEST(DoubleLayerPairProbe, LongStackedPairCarriesThePlatePressure) {
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl", 1e-3);
  const auto surface = pb::Surface::from_cec(1.0, 800.0);
  const double length = 200e-9, t = 1e-9, h = 2e-9;
  const auto f = dem::double_layer_pair(fluid, surface, {length, t, 0.0, t + 2 * h, 0.0});
  pb::PlatePairSolver exact(fluid, surface);
  const double p = exact.solve(h).pressure_pa;
  EXPECT_NEAR(f.fy_n_per_m / (p * (length - 0.5 * t)), 1.0, 1e-3);
  EXPECT_NEAR(f.fx_n_per_m, 0.0, 1e-9 * f.fy_n_per_m);
  EXPECT_NEAR(f.torque_n, 0.0, 1e-9 * f.fy_n_per_m * length);
  const auto tilted = dem::double_layer_pair(fluid, surface, {length, t, 0.0, t + 2 * h + 2e-9, 0.01});
  EXPECT_GT(tilted.fy_n_per_m, 0.0);
  EXPECT_LT(tilted.torque_n, 0.0);
}

// ---- Van der Waals in the DEM (docs/numerics.md, "Attraction") -----------------------------
namespace {
constexpr double kHamaker = 2.2e-20;  // montmorillonite across water (docs/pb.md, 5a)

std::shared_ptr<const pb::PressureLaw> with_vdw(std::shared_ptr<const pb::PressureLaw> law) {
  return std::make_shared<pb::WithVanDerWaals>(std::move(law), pb::VanDerWaals{kHamaker, kT});
}

// The outer zero of the exact total pressure (CVODE and the slab formula, not the DEM's
// table): where a released pair comes to rest in the secondary minimum.
double secondary_minimum_half_gap(const char* salt, double lo, double hi) {
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte(salt, 0.0);
  pb::PlatePairSolver exact(fluid, pb::Surface::from_cec(1.0, 800.0));
  const pb::VanDerWaals vdw{kHamaker, kT};
  auto total = [&](double h) { return exact.solve(h).pressure_pa + vdw.pressure_pa(2 * h); };
  EXPECT_GT(total(lo), 0.0);
  EXPECT_LT(total(hi), 0.0);
  while (hi - lo > 1e-13 * hi) {
    const double m = 0.5 * (lo + hi);
    (total(m) > 0.0 ? lo : hi) = m;
  }
  return lo;
}

// The pair of two_platelets with attraction: 0.3 M NaCl, the law plus van der Waals, held
// below a minimum separation of 0.3 nm (one water layer), and the contact stiffness of the
// attraction rule.
Pair attracting_pair(double half_gap_m) {
  Pair pair = two_platelets(half_gap_m, 0.0, "NaCl:3e-1");
  World& w = *pair.world;
  DoubleLayer ddl = *w.double_layer();
  ddl.law = with_vdw(pair.law);
  ddl.floor_half_gap_m = 0.15e-9;
  ddl.cutoff_half_gap_m = 20e-9;
  ddl.quadrature = DoubleLayer::Quadrature::pieces;
  w.set_double_layer(ddl);
  ContactLaw contact = w.contact_law();
  contact.normal_stiffness_pa = attraction_contact_stiffness_pa(ddl, 200e-9, kT);
  contact.tangential_stiffness_pa = 0.5 * contact.normal_stiffness_pa;
  w.set_contact_law(contact);
  w.platelets().mass_kg_per_m[0] *= 1e12;  // the lower one stays put
  w.platelets().inertia_kg_m[0] *= 1e12;
  w.refresh_forces();
  return pair;
}

double half_gap_of(const World& w) {
  return 0.5 * (w.platelets().position_m[1].y() - w.platelets().position_m[0].y() - kT);
}
}  // namespace

// Released 4 nm apart (half-gap) in 0.3 M NaCl, where attraction wins, the pair falls into the
// secondary minimum, the outer zero of the total pressure, and stays bound there.
TEST(VanDerWaalsPair, FallsIntoTheSecondaryMinimumAndStaysBound) {
  const double expected = secondary_minimum_half_gap("NaCl:3e-1", 1e-9, 4e-9);
  Pair pair = attracting_pair(4e-9);
  World& w = *pair.world;
  EXPECT_LT(w.platelets().force_n_per_m[1].y(), 0.0);  // pulled down at the start
  for (int k = 0; k < 400 && !(w.platelets().kinetic_energy_j_per_m() < 1e-40 && k > 20); ++k) {
    w.run(500);
  }
  EXPECT_NEAR(half_gap_of(w) / expected, 1.0, 1e-3) << half_gap_of(w) << " vs " << expected;
  EXPECT_EQ(w.contact_count(), 0);
  w.run(5000);  // and it stays
  EXPECT_NEAR(half_gap_of(w) / expected, 1.0, 1e-3);
}

// Pushed over the barrier (2 MPa at 0.3 M) and let go, the pair stays in the primary minimum:
// pressed into contact by the held pull below the minimum separation, with an overlap below a
// tenth of the thickness (the stiffness rule), and it does not come apart.
TEST(VanDerWaalsPair, PushedOverTheBarrierItStaysInThePrimaryMinimum) {
  Pair pair = attracting_pair(1.0e-9);
  World& w = *pair.world;
  const double length = 200e-9;
  w.platelets().external_force_n_per_m[1] = Vec2(0.0, -4e6 * length);
  for (int k = 0; k < 200 && half_gap_of(w) > 0.0; ++k) w.run(500);
  ASSERT_LT(half_gap_of(w), 0.0) << "never reached contact";
  w.platelets().external_force_n_per_m[1] = Vec2::Zero();
  for (int k = 0; k < 400 && !(w.platelets().kinetic_energy_j_per_m() < 1e-40 && k > 20); ++k) {
    w.run(500);
  }
  EXPECT_GT(w.contact_count(), 0);
  EXPECT_LT(half_gap_of(w), 0.0);                  // touching
  EXPECT_GT(2 * half_gap_of(w), -0.1 * kT);        // overlap within a tenth of t
  w.run(5000);
  EXPECT_LT(half_gap_of(w), 0.0);
}

// With attraction the forces are still the exact gradient of the energy (now negative where
// the pull wins): the same central differences in a random assembly at 0.1 M NaCl.
TEST(DoubleLayerEnergy, ForcesAreTheGradientOfTheEnergyWithVanDerWaals) {
  auto w = random_ddl_world(3, 3.0, with_vdw(nacl_table(1e-1)));
  DoubleLayer d = *w->double_layer();
  d.quadrature = DoubleLayer::Quadrature::pieces;
  d.floor_half_gap_m = 0.15e-9;
  w->set_double_layer(d);
  const GradientCheck g = gradient_error(*w);
  EXPECT_EQ(g.checked, 360);
  EXPECT_LT(g.worst, 1e-5);
}

// The pair-kernel model (DoubleLayer::Pair::kernel, dem/double_layer_kernel.cpp).
namespace {
// Platelets of the given lengths, centres and angles in a large cell, frictionless, with the
// kernel model of 1 mM NaCl (cutoff 30 nm: the kernel reaches 60 nm), its fringe twice that.
std::unique_ptr<World> kernel_world(const std::vector<Vec2>& centre,
                                    const std::vector<double>& angle,
                                    const std::vector<double>& length, int panels = 64) {
  Platelets p;
  p.resize(centre.size());
  for (size_t i = 0; i < centre.size(); ++i) {
    p.position_m[i] = centre[i] + Vec2(500e-9, 500e-9);
    p.angle_rad[i] = angle[i];
    p.length_m[i] = length[i];
  }
  ContactLaw contact;
  contact.friction = 0.0;
  auto w = std::make_unique<World>(p, PeriodicCell{1000e-9, 1000e-9}, kT, kRho, contact,
                                   Numerics{});
  DoubleLayer ddl;
  ddl.law = nacl_table(1e-3);
  ddl.cutoff_half_gap_m = 30e-9;
  ddl.floor_half_gap_m = 0.05e-9;
  ddl.panels = panels;
  ddl.pair = DoubleLayer::Pair::kernel;
  ddl.kernel_fringe_m = 120e-9;
  w->set_double_layer(ddl);
  return w;
}

struct GaussRule {
  std::vector<double> node, weight;  // on [-1, 1]
};
const GaussRule& gauss_800() {  // GSL's 800-point Gauss-Legendre rule
  static const GaussRule rule = [] {
    const int n = 800;
    GaussRule r{std::vector<double>(n), std::vector<double>(n)};
    gsl_integration_glfixed_table* t = gsl_integration_glfixed_table_alloc(n);
    for (int q = 0; q < n; ++q) {
      gsl_integration_glfixed_point(-1, 1, q, &r.node[q], &r.weight[q], t);
    }
    gsl_integration_glfixed_table_free(t);
    return r;
  }();
  return rule;
}

// The 800 Gauss points of platelet a's face toward platelet b (the face on b's side of a's
// axis).
std::vector<Vec2> face_points_toward(const Platelets& p, size_t a, size_t b) {
  const std::vector<double>& node = gauss_800().node;
  const Vec2 u = axis_of(p.angle_rad[a]), nrm(-u.y(), u.x());
  const double side = (p.position_m[b] - p.position_m[a]).dot(nrm) > 0 ? 1.0 : -1.0;
  std::vector<Vec2> x(node.size());
  for (size_t q = 0; q < node.size(); ++q)
    x[q] = p.position_m[a] + 0.5 * p.length_m[a] * node[q] * u + side * 0.5 * kT * nrm;
  return x;
}

// int_X int_Y k(|x - y|) (D_j(x)^m + D_i(y)^m) / 2 over the faces of platelets i and j that
// face each other, D_j(x) the distance of x from j's face line and m the kernel's obliquity
// exponent, by 800-point Gauss-Legendre on each (the brute-force oracle).
double facing_double_integral(const World& w, size_t i, size_t j) {
  const PairKernel& k = *w.double_layer()->kernel;
  const Platelets& p = w.platelets();
  const std::vector<double>& weight = gauss_800().weight;
  const std::vector<Vec2> xi = face_points_toward(p, i, j), xj = face_points_toward(p, j, i);
  // Each point's distance to the other face's line, to the kernel's obliquity exponent.
  auto weights_to = [&](const std::vector<Vec2>& x, size_t b, const std::vector<Vec2>& face_b) {
    const Vec2 u = axis_of(p.angle_rad[b]);
    std::vector<double> out(x.size());
    for (size_t q = 0; q < x.size(); ++q)
      out[q] = std::pow(std::abs(cross(x[q] - face_b[0], u)), k.obliquity_exponent());
    return out;
  };
  const std::vector<double> wi = weights_to(xi, j, xj), wj = weights_to(xj, i, xi);
  double sum = 0.0;
  for (size_t q = 0; q < xi.size(); ++q)
    for (size_t r = 0; r < xj.size(); ++r)
      sum += weight[q] * weight[r] * 0.5 * (wi[q] + wj[r]) * k.at((xi[q] - xj[r]).norm()).k;
  return sum * 0.25 * p.length_m[i] * p.length_m[j];
}
// Two exponential end laws (amplitude Pa, decay m) and their kernels, as end terms of two
// calibration lengths.
std::shared_ptr<const PairKernel> exponential_end_kernel(double amplitude_pa, double decay_m) {
  auto law = [=](double sep) {
    const double pr = amplitude_pa * std::exp(-sep / decay_m);
    return pb::PressureSample{pr, -pr / decay_m};
  };
  return std::make_shared<PairKernel>(law, 0.1e-9, 30e-9);
}

}  // namespace

// An isolated pair whose fringe covers the kernel's reach: the model's energy is the double
// integral of k over the two facing faces, stacked, offset and tilted, with the panels rule
// (64 panels) and the pieces rule. (Each point takes the
// face of the other platelet on its own side of that platelet's axis; in these pairs no point
// of one face lies beyond the other's axis, so that is the facing face throughout.)
TEST(DoubleLayerKernel, IsolatedPairIsTheDoubleIntegralOfTheKernel) {
  struct Case {
    double offset, centre_distance, angle;
  };
  for (const Case& c : {Case{0.0, 5e-9, 0.0}, Case{15e-9, 5e-9, 0.0}, Case{0.0, 8e-9, 0.15},
                        Case{-10e-9, 16e-9, -0.3}}) {
    auto w = kernel_world({Vec2(0, 0), Vec2(c.offset, c.centre_distance)}, {0.0, c.angle},
                          {60e-9, 60e-9});
    const double oracle = facing_double_integral(*w, 0, 1);
    EXPECT_NEAR(w->double_layer_energy_j_per_m() / oracle, 1.0, 1e-5)
        << "offset " << c.offset << ", distance " << c.centre_distance << ", angle " << c.angle;
    // The pieces rule, at 8 points a piece (1e-5 to 3.4e-4 here) and at 16 (up to 1.4e-6).
    DoubleLayer d = *w->double_layer();
    d.quadrature = DoubleLayer::Quadrature::pieces;
    for (const auto& [points, tolerance] : {std::pair{8, 1e-3}, std::pair{16, 1e-5}}) {
      d.kernel_piece_points = points;
      w->set_double_layer(d);
      EXPECT_NEAR(w->double_layer_energy_j_per_m() / oracle, 1.0, tolerance)
          << points << " points a piece: offset " << c.offset << ", angle " << c.angle;
    }
  }
}

// The end terms of an isolated pair are 1/2 sum over the four ends e of int q(|e - b|) ds_b
// over the other platelet's facing face, e the middle of the end face (on the platelet's axis):
// by 800-point Gauss-Legendre, stacked, offset and tilted. (Sampled at the face's corner, as
// until 2026-12-25, they are 18-20 % larger here.)
TEST(DoubleLayerKernel, EndTermsAreSampledAtTheMiddleOfTheEndFace) {
  const auto q = exponential_end_kernel(3e4, 3e-9);
  struct Case {
    double offset, centre_distance, angle;
  };
  for (const Case& c : {Case{0.0, 5e-9, 0.0}, Case{8e-9, 6e-9, 0.0}, Case{0.0, 8e-9, 0.3}}) {
    auto w = kernel_world({Vec2(0, 0), Vec2(c.offset, c.centre_distance)}, {0.0, c.angle},
                          {20e-9, 20e-9});
    DoubleLayer d = *w->double_layer();
    d.end_kernel = std::make_shared<EndKernels>(q);
    d.quadrature = DoubleLayer::Quadrature::pieces;
    d.kernel_piece_points = 16;
    w->set_double_layer(d);
    const double ends = w->double_layer_energy_j_per_m();
    d.end_kernel = nullptr;
    w->set_double_layer(d);
    const double with_ends = ends - w->double_layer_energy_j_per_m();
    const Platelets& p = w->platelets();
    const std::vector<double>& weight = gauss_800().weight;
    auto end_sum = [&](double lift) {  // the ends of a at lift (m) toward b, over b's face
      double sum = 0.0;
      for (const auto& [a, b] : {std::pair{0, 1}, std::pair{1, 0}}) {
        const Vec2 ua = axis_of(p.angle_rad[a]), na(-ua.y(), ua.x());
        const double sa = (p.position_m[b] - p.position_m[a]).dot(na) > 0 ? 1.0 : -1.0;
        const std::vector<Vec2> y = face_points_toward(p, b, a);
        for (double end : {-0.5, 0.5}) {
          const Vec2 e = p.position_m[a] + end * p.length_m[a] * ua + lift * sa * na;
          double line = 0.0;
          for (size_t k = 0; k < y.size(); ++k) line += weight[k] * q->at((e - y[k]).norm()).k;
          sum += 0.5 * line * 0.5 * p.length_m[b];
        }
      }
      return sum;
    };
    ASSERT_GT(with_ends, 0.0);
    EXPECT_NEAR(with_ends / end_sum(0.0), 1.0, 1e-5)
        << "offset " << c.offset << ", angle " << c.angle;
    EXPECT_GT(std::abs(end_sum(0.5 * kT) / end_sum(0.0) - 1.0), 0.01);  // the test can tell
  }
}

// Shielding: a platelet C between A and B, longer than both, hides B from A wholly. The
// energy is that of the two neighbouring pairs alone.
TEST(DoubleLayerKernel, AMiddlePlateletShieldsThePairAcrossIt) {
  auto w = kernel_world({Vec2(0, 0), Vec2(2e-9, 6e-9), Vec2(-1e-9, 12e-9)}, {0.0, 0.02, 0.0},
                        {60e-9, 70e-9, 60e-9});
  const double neighbours = facing_double_integral(*w, 0, 1) + facing_double_integral(*w, 1, 2);
  EXPECT_NEAR(w->double_layer_energy_j_per_m() / neighbours, 1.0, 1e-5);
  DoubleLayer d = *w->double_layer();  // the pieces rule leaves the hidden stretches out
  d.quadrature = DoubleLayer::Quadrature::pieces;
  d.kernel_piece_points = 16;
  w->set_double_layer(d);
  EXPECT_NEAR(w->double_layer_energy_j_per_m() / neighbours, 1.0, 1e-5) << "pieces";
  // Without C, A and B interact: the shield removed a real share.
  EXPECT_GT(facing_double_integral(*w, 0, 2), 1e-3 * neighbours);
}

// A third platelet C stacked on the pair (A, B, C the same length, in line): B hides it from A,
// at A's face ends too, where B's own end is in line with A's (an end sample's ray is hidden
// over the taper outside the hit's end). A's force is the pair's within 1 %: the 2D PB solve
// gives +0.2 % (`claydem pb pair --length-nm 20 --center-distance-nm 5 --third 0,10,0`); with
// the end samples shielded by the physical extent alone, C's end terms made it +10 %.
TEST(DoubleLayerKernel, AStackedThirdPlateletIsHiddenAtTheFaceEndsToo) {
  auto with_ends = [](std::unique_ptr<World> w) {
    DoubleLayer d = *w->double_layer();
    d.end_kernel = std::make_shared<EndKernels>(exponential_end_kernel(3e4, 3e-9));
    w->set_double_layer(d);
    return w;
  };
  for (const auto rule : {DoubleLayer::Quadrature::panels, DoubleLayer::Quadrature::pieces}) {
    auto with_rule = [&](std::unique_ptr<World> w) {
      DoubleLayer d = *w->double_layer();
      d.quadrature = rule;
      w->set_double_layer(d);
      return with_ends(std::move(w));
    };
    auto pair = with_rule(kernel_world({Vec2(0, 0), Vec2(0, 5e-9)}, {0.0, 0.0}, {20e-9, 20e-9}));
    auto stack = with_rule(kernel_world({Vec2(0, 0), Vec2(0, 5e-9), Vec2(0, 10e-9)},
                                        {0.0, 0.0, 0.0}, {20e-9, 20e-9, 20e-9}));
    const auto& fp = pair->double_layer_field()->held().force;
    const auto& fs = stack->double_layer_field()->held().force;
    ASSERT_LT(fp[0].y(), 0.0);
    EXPECT_NEAR(fs[0].y() / fp[0].y(), 1.0, 0.01);
    EXPECT_NEAR(fs[1].norm(), 0.0, 1e-9 * std::abs(fp[0].y()));  // the middle one: balanced
    EXPECT_NEAR((fs[0] + fs[1] + fs[2]).norm(), 0.0, 1e-9 * std::abs(fp[0].y()));
  }
}

// End terms calibrated at two lengths, L1 < L2: a pair of mean length L takes the two weighted
// linearly in 1 / L, the first at and below L1 and the second at and above L2. The end terms'
// energy (the total less the face kernel's alone) is linear in the end kernel, so it is
// (1 - w) E1 + w E2 with w = (1/L1 - 1/L) / (1/L1 - 1/L2), E_i that of kernel i alone.
TEST(DoubleLayerKernel, EndTermsOfTwoLengthsMixLinearlyInOneOverTheLength) {
  const double l1 = 20e-9, l2 = 50e-9;
  const auto q1 = exponential_end_kernel(3e4, 3e-9), q2 = exponential_end_kernel(1e4, 6e-9);
  // A tilted pair of lengths la and lb (mean L): the end terms' energy with `ends`.
  auto end_energy = [](double la, double lb, std::shared_ptr<const EndKernels> ends) {
    auto w = kernel_world({Vec2(0, 0), Vec2(3e-9, 9e-9)}, {0.0, 0.1}, {la, lb});
    const double face = w->double_layer_energy_j_per_m();
    DoubleLayer d = *w->double_layer();
    d.end_kernel = std::move(ends);
    w->set_double_layer(d);
    return w->double_layer_energy_j_per_m() - face;
  };
  const auto mixed = std::make_shared<EndKernels>(std::vector<double>{l1, l2},
                                                  std::vector{q1, q2});
  for (const auto& [la, lb] : {std::pair{12e-9, 20e-9}, std::pair{24e-9, 36e-9},
                               std::pair{30e-9, 50e-9}, std::pair{50e-9, 70e-9}}) {
    const double l = 0.5 * (la + lb);
    const double w = std::clamp((1.0 / l1 - 1.0 / l) / (1.0 / l1 - 1.0 / l2), 0.0, 1.0);
    const double e1 = end_energy(la, lb, std::make_shared<EndKernels>(q1));
    const double e2 = end_energy(la, lb, std::make_shared<EndKernels>(q2));
    ASSERT_GT(e1, 0.0);
    ASSERT_GT(std::abs(e2 - e1), 0.1 * e1);  // the two kernels differ: the test can tell
    EXPECT_NEAR(end_energy(la, lb, mixed) / ((1.0 - w) * e1 + w * e2), 1.0, 1e-12)
        << "lengths " << la << " and " << lb;
  }
}

// Forces and torques are the exact gradient of the kernel model's energy, end terms included,
// in a random assembly (fringes, shields, inclination windows): every coordinate of the first
// 24 platelets (6 under the sanitizers), each of which both acts and is acted on. The end terms
// have two calibration lengths inside the assembly's (20-50 nm), so pairs take either or both.
namespace {
GradientCheck kernel_gradient_error(DoubleLayer::Quadrature rule, int piece_points = 8) {
  auto w = random_ddl_world(3, 3.0, nacl_table(1e-3));
  DoubleLayer d = *w->double_layer();
  d.pair = DoubleLayer::Pair::kernel;
  d.quadrature = rule;
  d.kernel_piece_points = piece_points;
  d.kernel_fringe_m = 10e-9;
  d.end_kernel = std::make_shared<EndKernels>(
      std::vector<double>{28e-9, 40e-9},
      std::vector{exponential_end_kernel(3e4, 3e-9), exponential_end_kernel(1e4, 6e-9)});
  w->set_double_layer(d);
  EXPECT_EQ(w->contact_count(), 0);
  EXPECT_GT(w->double_layer_energy_j_per_m(), 0.0);
  const long checked = test::scaled(24);
  const GradientCheck g = gradient_error(*w, checked);
  EXPECT_EQ(g.checked, 3 * checked);
  return g;
}
}  // namespace

TEST(DoubleLayerKernel, ForcesAreTheGradientOfTheEnergy) {
  const GradientCheck g = kernel_gradient_error(DoubleLayer::Quadrature::panels);
  EXPECT_LT(g.worst, 1e-5);
  std::printf("kernel: worst gradient error %.3g of the largest force\n", g.worst);
}

// The same for the pieces rule, whose nodes move with the cuts at the other platelet's ends:
// the cuts' motion is in the forces. In the random assembly, and in tilted pairs whose
// fringe crosses the other platelet's axis (there the term stops at lambda = 0, a cut across
// which the integrand jumps); two points a piece, so that the rule's own error is large.
TEST(DoubleLayerKernel, PiecesForcesAreTheGradientOfTheEnergy) {
  const GradientCheck g = kernel_gradient_error(DoubleLayer::Quadrature::pieces, 2);
  EXPECT_LT(g.worst, 1e-5);
  std::printf("kernel, pieces: worst gradient error %.3g of the largest force\n", g.worst);
  for (const double angle : {0.3, 0.7, 1.0}) {
    const double lift = 0.5 * 30e-9 * std::sin(angle) + 2e-9;
    auto w = kernel_world({Vec2(0, 0), Vec2(4e-9, lift)}, {0.0, angle}, {30e-9, 30e-9});
    DoubleLayer d = *w->double_layer();
    d.quadrature = DoubleLayer::Quadrature::pieces;
    d.kernel_piece_points = 2;
    w->set_double_layer(d);
    const GradientCheck gp = gradient_error(*w);
    EXPECT_LT(gp.worst, 1e-5) << "angle " << angle;
    std::printf("tilted by %.1f rad: worst gradient error %.3g\n", angle, gp.worst);
  }
}

// The n-point Gauss-Legendre rule of the kernel's pieces: GSL's nodes and weights, and exact
// for x^k up to k = 2n - 1.
TEST(GaussLegendre, MatchesGslAndIsExactToDegreeTwoNMinusOne) {
  for (int n : {1, 2, 5, 8, 16, 32}) {
    const gauss::Rule r = gauss::legendre(n);
    gsl_integration_glfixed_table* t = gsl_integration_glfixed_table_alloc(n);
    std::vector<std::pair<double, double>> gsl(n);
    for (int i = 0; i < n; ++i) {
      gsl_integration_glfixed_point(-1, 1, i, &gsl[i].first, &gsl[i].second, t);
    }
    gsl_integration_glfixed_table_free(t);
    std::sort(gsl.begin(), gsl.end());
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(r.node[i], gsl[i].first, 1e-14) << n << " points, node " << i;
      EXPECT_NEAR(r.weight[i], gsl[i].second, 1e-14) << n << " points, weight " << i;
    }
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += r.weight[i] * std::pow(r.node[i], k);
      EXPECT_NEAR(sum, k % 2 ? 0.0 : 2.0 / (k + 1), 1e-13) << n << " points, x^" << k;
    }
  }
}
