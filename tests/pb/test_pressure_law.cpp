// The pressure laws the DEM consumes: the table against the exact solve it was built from,
// its extrapolation, and a semi-empirical law through the same interface.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "pb/pressure_law.hpp"
#include "pb/zz_exact.hpp"

using namespace claydem;
using namespace claydem::pb;

namespace {
Fluid nacl(double c) {
  Fluid f;
  f.ions = parse_electrolyte("NaCl", c);
  return f;
}
}  // namespace

// Acceptance (issue 2): maximum relative error 1e-8 over the tabulated range, checked at every
// cell's midpoint and quarter points against fresh CVODE solves.
TEST(TabulatedPressureLaw, MatchesExactSolveOverItsRange) {
  for (const auto& [spec, surface] : {std::pair{"NaCl:1e-3", Surface::from_cec(1.0, 800.0)},
                                      std::pair{"CaCl2:1e-2", Surface::charge(-0.1)},
                                      std::pair{"NaCl:1e-1", Surface::potential(-0.08)}}) {
    Fluid fluid;
    fluid.ions = parse_electrolyte(spec, 0);
    const auto table = TabulatedPressureLaw::exact(fluid, surface);
    const auto err =
        table.verify([&] { return std::make_unique<ExactPressureLaw>(fluid, surface); }, 3);
    EXPECT_LT(err.max_rel_pressure, 1e-8) << spec << " worst at " << err.worst_half_gap_m;
    EXPECT_LT(err.max_rel_slope, 1e-5) << spec;
    EXPECT_GT(err.samples, 1000);
  }
}

// The table reproduces the exact nodes and stays continuous at its ends.
TEST(TabulatedPressureLaw, ContinuousExtrapolation) {
  const Fluid fluid = nacl(1e-3);
  const Surface surface = Surface::charge(-0.12);
  const auto table = TabulatedPressureLaw::exact(fluid, surface);
  const double lo = table.min_half_gap_m(), hi = table.max_half_gap_m();
  EXPECT_NEAR(table.pressure_pa(lo * (1 - 1e-12)) / table.pressure_pa(lo * (1 + 1e-12)), 1.0, 1e-9);
  EXPECT_NEAR(table.pressure_pa(hi * (1 + 1e-12)) / table.pressure_pa(hi * (1 - 1e-12)), 1.0, 1e-9);
  // Below the range the constant-charge law rises like 1/h (counter-ion gas), so p ~ -1.
  const auto s = table.evaluate(0.5 * lo);
  EXPECT_NEAR(s.dpressure_dh_pa_per_m * 0.5 * lo / s.pressure_pa, -1.0, 0.1);
  EXPECT_TRUE(std::isfinite(table.pressure_pa(0.0)));
  EXPECT_TRUE(std::isfinite(table.pressure_pa(-1e-9)));
  // Above: exponential decay at twice the Debye parameter.
  const auto far = table.evaluate(2 * hi);
  EXPECT_NEAR(-far.dpressure_dh_pa_per_m / far.pressure_pa * fluid.debye_length_m(), 2.0, 1e-3);
}

TEST(TabulatedPressureLaw, RejectsUnchargedPlates) {
  EXPECT_THROW(TabulatedPressureLaw::exact(nacl(1e-3), Surface::charge(0.0)), SolverError);
}

// A u-Kd law through the PressureLaw interface: the weak-overlap law must approach the exact
// pressure at large Kd, and tabulating it must not change it.
TEST(SemiEmpiricalPressureLaw, WeakOverlapApproachesExactFarAway) {
  const Fluid fluid = nacl(1e-3);
  const Surface surface = Surface::potential(-0.1);
  const auto law =
      std::make_shared<SemiEmpiricalPressureLaw>(make_weak_overlap_law(), fluid, surface);
  ExactPressureLaw exact(fluid, surface);
  for (double kd : {6.0, 10.0}) {
    const double h = kd * fluid.debye_length_m();
    EXPECT_NEAR(law->pressure_pa(h) / exact.pressure_pa(h), 1.0, 4 * std::exp(-kd));
  }
  const auto slope = law->evaluate(5e-9);
  const double dh = 1e-6 * 5e-9;
  EXPECT_NEAR(slope.dpressure_dh_pa_per_m /
                  ((law->pressure_pa(5e-9 + dh) - law->pressure_pa(5e-9 - dh)) / (2 * dh)),
              1.0, 1e-6);
  const auto table = TabulatedPressureLaw::build(
      [&] {
        return std::make_unique<SemiEmpiricalPressureLaw>(make_weak_overlap_law(), fluid, surface);
      },
      0.1e-9, 100e-9);
  for (double h : {0.3e-9, 3e-9, 30e-9})
    EXPECT_NEAR(table.pressure_pa(h) / law->pressure_pa(h), 1.0, 1e-8);
}

// Constant charge with a zs-dependent law: the fixed point must satisfy the charge relation.
TEST(SemiEmpiricalPressureLaw, ConstantChargeFixedPoint) {
  const Fluid fluid = nacl(1e-2);
  const Surface surface = Surface::charge(-0.05);
  SemiEmpiricalPressureLaw law(make_weak_overlap_law(), fluid, surface);
  const double kd = 3.0;
  const double u = law.u_of_kd(kd);
  const double n = fluid.ions[0].number_density_per_m3();
  const double b =
      0.05 / std::sqrt(2 * n * fluid.permittivity_f_per_m() * fluid.thermal_energy_j());
  const double zs = exact_zz::surface_potential_constant_charge(u, b);
  EXPECT_NEAR(u, 8 * std::tanh(zs / 4) * std::exp(-kd), 1e-13);
}

TEST(SemiEmpiricalPressureLaw, NeedsASymmetricFluid) {
  Fluid f;
  f.ions = parse_electrolyte("CaCl2", 1e-3);
  EXPECT_THROW(SemiEmpiricalPressureLaw(make_weak_overlap_law(), f, Surface::charge(-0.1)),
               InputError);
}

// The inverse recovers the half-gap of any pressure, for the exact and the tabulated law, and
// refuses pressures the double layer cannot give.
TEST(PressureInverse, RoundTripsAndRejectsOutOfRange) {
  const Fluid fluid = nacl(1e-3);
  const Surface surface = Surface::from_cec(1.0, 800.0);
  ExactPressureLaw exact(fluid, surface);
  const auto table = TabulatedPressureLaw::exact(fluid, surface);
  for (double h : {0.1e-9, 1e-9, 10e-9, 100e-9}) {
    const double p = exact.pressure_pa(h);
    EXPECT_NEAR(half_gap_for_pressure(exact, p, exact.min_half_gap_m(), exact.max_half_gap_m()) / h,
                1.0, 1e-10);
    EXPECT_NEAR(half_gap_for_pressure(table, p, table.min_half_gap_m(), table.max_half_gap_m()) / h,
                1.0, 1e-8);
  }
  EXPECT_THROW(half_gap_for_pressure(exact, 1e12, exact.min_half_gap_m(), exact.max_half_gap_m()),
               InputError);
  EXPECT_THROW(half_gap_for_pressure(exact, 1e-60, exact.min_half_gap_m(), exact.max_half_gap_m()),
               InputError);
}

// shared/physics.md, section 5: the Gouy-Chapman e-log p curve of montmorillonite (S 800 m^2/g,
// CEC 1 meq/g, rho_s 2.75 g/cm^3, 298.15 K, eps_r 78.54, NaCl 1e-3 M): e = rho_s S d.
TEST(PressureInverse, PublishedTheoreticalVoidRatios) {
  Fluid fluid = nacl(1e-3);
  ExactPressureLaw exact(fluid, Surface::from_cec(1.0, 800.0));
  const double rho_s_s = 2750.0 * 800.0 * 1000.0;  // kg/m^3 x m^2/kg = 1/m
  const std::pair<double, double> points[] = {{1e4, 27.0}, {1e5, 9.58}, {1e6, 2.67}, {1e7, 0.531}};
  for (const auto& [sigma, e] : points) {
    const double d = half_gap_for_pressure(exact, sigma, exact.min_half_gap_m(), exact.max_half_gap_m());
    EXPECT_NEAR(rho_s_s * d / e, 1.0, 0.006) << sigma << " Pa";
  }
}
