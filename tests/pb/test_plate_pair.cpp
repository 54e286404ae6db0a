// The CVODE plate-pair solve against the exact z:z oracle, an independent quadrature of the
// first integral for asymmetric salts and mixtures, the Grahame limit and the asymptotes, and a
// sweep of the corners of the supported domain.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>

#include "pb/constants.hpp"
#include "core/error.hpp"
#include "pb/plate_pair.hpp"
#include "pb/zz_exact.hpp"

using namespace claydem;
using namespace claydem::pb;

namespace {

Fluid make_fluid(const std::string& spec, double conc, double eps_r = 78.54, double t = 298.15) {
  Fluid f;
  f.eps_r = eps_r;
  f.temperature_k = t;
  f.ions = parse_electrolyte(spec, conc);
  validate(f);
  return f;
}

// ---- Independent oracle for any electrolyte: quadrature of the first integral -------------
// In reduced units (y'' = -sum w z exp(-z y)), (y')^2 = 2 G(y) with
// G(y) = sum w_i [exp(-z_i y) - exp(-z_i y_m)], written cancellation-free with delta = y_m - y
// (sign-adjusted) and the neutral linear term removed.
double em1mx(double x) {  // e^x - 1 - x
  if (std::abs(x) > 0.1) return std::expm1(x) - x;
  double term = x * x / 2, sum = 0;
  for (int k = 3; k < 30; ++k) {
    sum += term;
    term *= x / k;
  }
  return sum;
}

struct FirstIntegral {
  const ReducedProblem& p;
  double y_m;
  double g(double delta) const {  // delta = |y - y_m| >= 0, y further from zero than y_m
    double sum = 0;
    for (size_t i = 0; i < p.valence.size(); ++i) {
      const double zd = p.valence[i] * p.sign * delta;  // z (y_m - y) with y = y_m + sign delta
      sum += p.weight[i] * (em1mx(-zd) + std::expm1(-p.valence[i] * y_m) * std::expm1(-zd));
    }
    return sum;
  }
  // Kd from y_m to |y - y_m| = delta_s: int 2 t dt / sqrt(2 G), delta = t^2.
  double kd(double delta_s) const {
    gsl_function f;
    f.function = [](double t, void* v) {
      const auto* self = static_cast<const FirstIntegral*>(v);
      if (t == 0.0) {
        double fm = 0;  // |f(y_m)|: 2G ~ 2 |f| t^2 near the midplane
        for (size_t i = 0; i < self->p.valence.size(); ++i)
          fm += self->p.weight[i] * self->p.valence[i] * std::exp(-self->p.valence[i] * self->y_m);
        return 2.0 / std::sqrt(2.0 * std::abs(fm));
      }
      return 2.0 * t / std::sqrt(2.0 * self->g(t * t));
    };
    f.params = const_cast<FirstIntegral*>(this);
    gsl_integration_workspace* w = gsl_integration_workspace_alloc(2000);
    double result, err;
    gsl_integration_qag(&f, 0.0, std::sqrt(delta_s), 0.0, 1e-13, 2000, GSL_INTEG_GAUSS61, w,
                        &result, &err);
    gsl_integration_workspace_free(w);
    return result;
  }
  // Constant charge: the delta where 2 G = s^2.
  double charge_delta(double s) const {
    double hi = 1.0;
    while (2 * g(hi) < s * s) hi *= 2;
    struct C {
      const FirstIntegral* fi;
      double s2;
    } c{this, s * s};
    gsl_function f;
    f.function = [](double d, void* v) {
      auto* cc = static_cast<C*>(v);
      return 2 * cc->fi->g(d) - cc->s2;
    };
    f.params = &c;
    gsl_root_fsolver* r = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_root_fsolver_set(r, &f, 0.0, hi);
    for (int i = 0; i < 200; ++i) {
      gsl_root_fsolver_iterate(r);
      if (gsl_root_test_interval(gsl_root_fsolver_x_lower(r), gsl_root_fsolver_x_upper(r), 0,
                                 1e-15) == GSL_SUCCESS)
        break;
    }
    const double d = gsl_root_fsolver_root(r);
    gsl_root_fsolver_free(r);
    return d;
  }
};

}  // namespace

// Acceptance (issue 2): relative error in u below 1e-10 over z 0.5-16 and Kd 0.01-20, and in
// pressure below 1e-9, constant potential and constant charge.
TEST(PlatePair, ConstantPotentialMatchesEllipticOracle) {
  double worst_u = 0, worst_p = 0;
  for (double zs : {0.5, 1.0, 2.0, 4.0, 8.0, 12.0, 16.0}) {
    ReducedPlatePair pair(ReducedProblem::symmetric(BoundaryKind::constant_potential, zs, 1));
    for (double kd : {0.01, 0.03, 0.1, 0.3, 0.7, 1.5, 3.0, 6.0, 10.0, 15.0, 20.0}) {
      const double u = exact_zz::u_constant_potential(kd, zs);
      const auto r = pair.solve(kd);
      worst_u = std::max(worst_u, std::abs(r.y_mid / u - 1));
      worst_p = std::max(worst_p, std::abs(r.reduced_pressure / exact_zz::reduced_pressure(u) - 1));
      EXPECT_LT(std::abs(r.y_mid / u - 1), 1e-10) << "zs " << zs << " kd " << kd;
      EXPECT_LT(std::abs(r.reduced_pressure / exact_zz::reduced_pressure(u) - 1), 1e-9);
    }
  }
  RecordProperty("worst_rel_err_u", std::to_string(worst_u));
  RecordProperty("worst_rel_err_pressure", std::to_string(worst_p));
}

// The solve above starts Newton from the oracle; this checks the integration alone: CVODE's
// root position for the exact u must be the exact Kd.
TEST(PlatePair, RootPositionIsTheExactHalfGap) {
  for (double zs : {0.5, 4.0, 16.0}) {
    ReducedPlatePair pair(ReducedProblem::symmetric(BoundaryKind::constant_potential, zs, -1));
    for (double kd : {0.01, 0.5, 5.0, 20.0}) {
      const double u = exact_zz::u_constant_potential(kd, zs);
      const auto t = pair.integrate(std::log(u), 100.0);
      ASSERT_TRUE(t.has_value());
      // The implied error in ln u is (Kd error) / (dKd / d ln u).
      EXPECT_LT(std::abs((t->kd - kd) / t->dkd_dl), 1e-10) << "zs " << zs << " kd " << kd;
      EXPECT_NEAR(t->y_surface, -zs, 1e-10 * zs);
    }
  }
}

TEST(PlatePair, ConstantChargeMatchesEllipticOracle) {
  for (double b : {0.5, 5.0, 50.0, 500.0}) {
    ReducedPlatePair pair(ReducedProblem::symmetric(BoundaryKind::constant_charge, b, -1));
    for (double kd : {0.01, 0.1, 1.0, 5.0, 20.0}) {
      const double u = exact_zz::u_constant_charge(kd, b);
      const double zs = exact_zz::surface_potential_constant_charge(u, b);
      const auto r = pair.solve(kd);
      EXPECT_LT(std::abs(-r.y_mid / u - 1), 1e-10) << "b " << b << " kd " << kd;
      EXPECT_LT(std::abs(-r.y_surface / zs - 1), 1e-10) << "b " << b << " kd " << kd;
      EXPECT_LT(std::abs(r.reduced_pressure / exact_zz::reduced_pressure(u) - 1), 1e-9);
    }
  }
}

// The slope dPi/dKd from the variational equations against a central difference of the oracle.
TEST(PlatePair, PressureSlopeMatchesOracleDifference) {
  for (double b : {2.0, 200.0}) {
    ReducedPlatePair pair(ReducedProblem::symmetric(BoundaryKind::constant_charge, b, -1));
    for (double kd : {0.05, 1.0, 8.0}) {
      const double h = 1e-5 * kd;
      const double slope = (exact_zz::reduced_pressure(exact_zz::u_constant_charge(kd + h, b)) -
                            exact_zz::reduced_pressure(exact_zz::u_constant_charge(kd - h, b))) /
                           (2 * h);
      EXPECT_NEAR(pair.solve(kd).dreduced_pressure_dkd / slope, 1.0, 1e-8) << b << " " << kd;
    }
  }
}

class Mixtures : public ::testing::TestWithParam<const char*> {};

// Asymmetric salts and mixtures, both boundary conditions: the CVODE path against the
// quadrature of the first integral, to 1e-9.
TEST_P(Mixtures, AgreeWithFirstIntegralQuadrature) {
  const Fluid fluid = make_fluid(GetParam(), 0.0);
  for (const Surface& surface : {Surface::charge(-0.12), Surface::charge(0.02),
                                 Surface::potential(-0.15), Surface::potential(0.08)}) {
    const ReducedProblem p = reduce(fluid, surface);
    ReducedPlatePair pair(p);
    for (double y_abs : {1e-4, 0.05, 1.0, 3.0}) {
      const double y_m = p.sign * y_abs;
      FirstIntegral fi{p, y_m};
      double delta_s;
      if (p.kind == BoundaryKind::constant_potential) {
        delta_s = std::abs(p.surface_value) - y_abs;
        if (delta_s <= 0) continue;
      } else {
        delta_s = fi.charge_delta(p.surface_value);
      }
      const double kd = fi.kd(delta_s);
      if (kd < 1e-3 || kd > 40) continue;
      const auto r = pair.solve(kd);
      EXPECT_NEAR(r.y_mid / y_m, 1.0, 1e-9)
          << GetParam() << " " << surface.describe() << " |y_m| " << y_abs;
      EXPECT_NEAR(r.reduced_pressure / p.reduced_pressure(y_m), 1.0, 1e-9);
      if (p.kind == BoundaryKind::constant_charge) {
        EXPECT_NEAR(r.y_surface / (y_m + p.sign * delta_s), 1.0, 1e-9);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Electrolytes, Mixtures,
                         ::testing::Values("CaCl2:1e-3", "Na2SO4:1e-3", "NaCl:1e-3+CaCl2:1e-4",
                                           "Na+:1e-2,Ca2+:1e-3,Cl-:9e-3,SO4^2-:1.5e-3",
                                           "La3+:1e-4,Cl-:3e-4"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           // CaCl2_1e_3, Na_1e_2_Ca2_1e_3_...: gtest allows [A-Za-z0-9_] only
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name + "_" + std::to_string(info.index);
                         });

// Isolated plates: as Kd grows, the constant-charge surface potential tends to the Grahame
// value, sigma^2 = 2 eps kT sum n_i (exp(-z_i y_s) - 1).
TEST(PlatePair, GrahameLimitForFarPlates) {
  for (const char* spec : {"NaCl:1e-3", "CaCl2:1e-3", "Na2SO4:1e-2"}) {
    const Fluid fluid = make_fluid(spec, 0.0);
    const double sigma = -0.1206;
    PlatePairSolver solver(fluid, Surface::charge(sigma));
    const auto r = solver.solve(40.0 * fluid.debye_length_m());
    const double y_s =
        r.surface_potential_v * constants::elementary_charge_c / fluid.thermal_energy_j();
    double sum = 0;
    for (const auto& ion : fluid.ions)
      sum += ion.number_density_per_m3() * std::expm1(-ion.valence * y_s);
    const double grahame =
        -std::sqrt(2 * fluid.permittivity_f_per_m() * fluid.thermal_energy_j() * sum);
    EXPECT_NEAR(grahame / sigma, 1.0, 1e-10) << spec;
  }
}

// Weak overlap: Pi ~ 64 n kT tanh^2(zs/4) exp(-2 Kd) for a z:z salt, relative error O(e^-Kd).
TEST(PlatePair, WeakOverlapAsymptote) {
  const Fluid fluid = make_fluid("NaCl", 1e-2);
  const double psi = -0.1;
  PlatePairSolver solver(fluid, Surface::potential(psi));
  const double n = fluid.ions[0].number_density_per_m3();
  const double zs = constants::elementary_charge_c * std::abs(psi) / fluid.thermal_energy_j();
  for (double kd : {8.0, 12.0}) {
    const auto r = solver.solve(kd * fluid.debye_length_m());
    const double t = std::tanh(zs / 4);
    const double asym = 64 * n * fluid.thermal_energy_j() * t * t * std::exp(-2 * kd);
    EXPECT_NEAR(r.pressure_pa / asym, 1.0, 4 * std::exp(-kd));
  }
}

// Strong overlap, constant potential, zs >> u >> 1: Pi -> pi^2 eps (kT)^2 / (2 z^2 e^2 d^2).
TEST(PlatePair, StrongOverlapAsymptote) {
  for (const char* spec : {"NaCl:1e-4", "Mg2+:1e-4,SO4^2-:1e-4"}) {
    const Fluid fluid = make_fluid(spec, 0.0);
    const int z = fluid.symmetric_valence();
    PlatePairSolver solver(fluid, Surface::potential(-0.8 / z));
    const double kt = fluid.thermal_energy_j(), e = constants::elementary_charge_c;
    const double d = 0.02 * fluid.debye_length_m();
    const double limit = constants::pi * constants::pi * fluid.permittivity_f_per_m() * kt * kt /
                         (2.0 * z * z * e * e * d * d);
    EXPECT_NEAR(solver.solve(d).pressure_pa / limit, 1.0, 2e-3) << spec;
  }
}

// Constant charge with (almost) no salt: counter-ions only, exactly solvable. With
// alpha^2 = n_m z^2 e^2 / (2 eps kT): |sigma| / (z e) = (2 eps kT / (z e)) alpha tan(alpha d) and
// Pi = kT n_m. As d -> 0 this is the ideal counter-ion gas |sigma| kT / (z e d).
TEST(PlatePair, CounterIonOnlyClosedForm) {
  for (const char* spec : {"NaCl:1e-6", "Ca2+:1e-6,Cl-:2e-6"}) {
    const Fluid fluid = make_fluid(spec, 0.0);
    const int z = fluid.ions[0].valence;
    const double sigma = -0.12, kt = fluid.thermal_energy_j(), e = constants::elementary_charge_c;
    const double eps = fluid.permittivity_f_per_m();
    PlatePairSolver solver(fluid, Surface::charge(sigma));
    for (double d : {0.05e-9, 0.5e-9, 2e-9}) {
      // Solve alpha tan(alpha d) = |sigma| / (2 eps kT / e) / z ... by bisection on alpha d in (0,
      // pi/2).
      const double target = std::abs(sigma) * z * e * d / (2 * eps * kt);  // (alpha d) tan(alpha d)
      double lo = 0, hi = constants::pi / 2;
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (mid * std::tan(mid) < target ? lo : hi) = mid;
      }
      const double alpha = 0.5 * (lo + hi) / d;
      // The salt adds, to first order, minus its bulk osmotic pressure.
      const double pressure = 2 * eps * kt * kt * alpha * alpha / (z * z * e * e) -
                              kt * fluid.total_number_density_per_m3();
      EXPECT_NEAR(solver.solve(d).pressure_pa / pressure, 1.0, 1e-6) << spec << " d " << d;
      if (d == 0.05e-9) {
        EXPECT_NEAR(pressure / (std::abs(sigma) * kt / (z * e * d)), 1.0,
                    0.15);  // the ideal-gas trend
      }
    }
  }
}

TEST(PlatePair, UnchargedPlatesFeelNoPressure) {
  PlatePairSolver solver(make_fluid("NaCl", 1e-3), Surface::charge(0.0));
  const auto r = solver.solve(2e-9);
  EXPECT_EQ(r.pressure_pa, 0.0);
  EXPECT_EQ(r.midplane_potential_v, 0.0);
}

TEST(PlatePair, OutsideTheDomainIsAClearError) {
  PlatePairSolver solver(make_fluid("NaCl", 1e-3), Surface::charge(-0.1));
  EXPECT_THROW(solver.solve(0.04e-9), InputError);
  EXPECT_THROW(solver.solve(51 * solver.fluid().debye_length_m()), InputError);
}

// No silent failure on the supported domain: every corner (and centre) of concentration,
// permittivity, temperature, charge and half-gap gives a finite, positive pressure that matches
// the oracle for this z:z salt.
TEST(PlatePair, CornersOfTheDomain) {
  int checked = 0;
  for (double c : {1e-6, 1e-2, 1.0}) {
    for (double eps : {2.0, 100.0}) {
      for (double t : {273.0, 373.0}) {
        const Fluid fluid = make_fluid("NaCl", c, eps, t);
        for (double sigma : {-0.5, -0.005}) {
          PlatePairSolver solver(fluid, Surface::charge(sigma));
          const double b =
              std::abs(sigma) / std::sqrt(2 * fluid.ions[0].number_density_per_m3() *
                                          fluid.permittivity_f_per_m() * fluid.thermal_energy_j());
          for (double h : {solver.min_half_gap_m(),
                           std::sqrt(solver.min_half_gap_m() * solver.max_half_gap_m()),
                           solver.max_half_gap_m()}) {
            const auto r = solver.solve(h);
            const double u = exact_zz::u_constant_charge(h * solver.kappa_per_m(), b);
            ASSERT_TRUE(std::isfinite(r.pressure_pa) && r.pressure_pa > 0);
            EXPECT_NEAR(r.pressure_pa / (2 * fluid.ions[0].number_density_per_m3() *
                                         fluid.thermal_energy_j() * exact_zz::reduced_pressure(u)),
                        1.0, 1e-9)
                << "c " << c << " eps " << eps << " T " << t << " sigma " << sigma << " h " << h;
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 72);
}

TEST(PlatePair, ProfileIsSymmetricAndHitsTheBoundaryValues) {
  const Fluid fluid = make_fluid("CaCl2", 1e-3);
  PlatePairSolver solver(fluid, Surface::potential(-0.1));
  const double h = 3e-9;
  const auto prof = solver.profile(h, 41);
  ASSERT_EQ(prof.size(), 41u);
  EXPECT_NEAR(prof.front().first, 0.0, 1e-18);
  EXPECT_NEAR(prof.back().first, 2 * h, 1e-18);
  EXPECT_NEAR(prof.front().second, -0.1, 1e-12);
  EXPECT_NEAR(prof[20].second, solver.solve(h).midplane_potential_v, 1e-14);
  for (size_t i = 0; i < prof.size(); ++i) EXPECT_NEAR(prof[i].second, prof[40 - i].second, 1e-13);
}
