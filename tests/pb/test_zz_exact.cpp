// The elliptic-integral oracle against published values, brute-force quadrature, its own
// small-u asymptote (the cancellation trap), and the constant-charge relation.
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <cmath>

#include "pb/zz_exact.hpp"

using namespace claydem::pb;

namespace {
// Kd = int_u^zs dy / sqrt(2 cosh y - 2 cosh u), with y = u + t^2 to remove the endpoint
// singularity, by adaptive Gauss-Kronrod quadrature.
double kd_by_quadrature(double u, double zs) {
  struct P {
    double u;
  } p{u};
  gsl_function f;
  f.function = [](double t, void* v) {
    const double uu = static_cast<P*>(v)->u;
    if (t == 0.0) return 2.0 / std::sqrt(2.0 * std::sinh(uu));
    const double y = uu + t * t;
    // 2 cosh y - 2 cosh u = 4 sinh((y+u)/2) sinh((y-u)/2)
    return 2.0 * t / std::sqrt(4.0 * std::sinh(0.5 * (y + uu)) * std::sinh(0.5 * t * t));
  };
  f.params = &p;
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
  double result, err;
  gsl_integration_qag(&f, 0.0, std::sqrt(zs - u), 0.0, 1e-13, 1000, GSL_INTEG_GAUSS61, w, &result,
                      &err);
  gsl_integration_workspace_free(w);
  return result;
}
}  // namespace

// shared/physics.md, section 3: values published independently of this code.
TEST(ExactZz, PublishedSpotValues) {
  EXPECT_NEAR(exact_zz::kd_constant_potential(1, 2), 1.177704853084, 2e-12);
  EXPECT_NEAR(exact_zz::kd_constant_potential(2, 4), 0.883777081331, 2e-12);
  EXPECT_NEAR(exact_zz::kd_constant_potential(3, 6), 0.600997523642, 2e-12);
  EXPECT_NEAR(exact_zz::kd_constant_potential(1, 10), 1.961888223586, 2e-12);
  EXPECT_NEAR(exact_zz::kd_constant_potential(0.1, 10), 4.366021461211, 2e-12);
}

TEST(ExactZz, AgreesWithBruteForceQuadrature) {
  for (double zs : {0.5, 2.0, 8.0, 16.0}) {
    for (double frac : {1e-6, 1e-3, 0.1, 0.5, 0.9, 0.999}) {
      const double u = frac * zs;
      const double q = kd_by_quadrature(u, zs);
      EXPECT_NEAR(exact_zz::kd_constant_potential(u, zs) / q, 1.0, 1e-11)
          << "u " << u << " zs " << zs;
    }
  }
}

// Weak overlap: u = 8 tanh(zs/4) exp(-Kd) (1 + O(u)), so at u = 1e-12 the oracle must match
// Kd = ln(8 tanh(zs/4) / u) to ~1e-12 absolute. The naive K - F form loses ~1e-6 here.
TEST(ExactZz, NoCancellationAtTinyMidplanePotential) {
  for (double zs : {1.0, 4.0, 12.0}) {
    for (double u : {1e-8, 1e-12, 1e-20}) {
      const double expected = std::log(8.0 * std::tanh(zs / 4.0) / u);
      EXPECT_NEAR(exact_zz::kd_constant_potential(u, zs), expected, 2.0 * u + 1e-12 * expected)
          << "zs " << zs << " u " << u;
    }
  }
}

TEST(ExactZz, InverseRecoversMidplanePotential) {
  for (double zs : {0.5, 3.0, 16.0}) {
    for (double kd : {0.01, 0.3, 2.0, 20.0, 50.0}) {
      const double u = exact_zz::u_constant_potential(kd, zs);
      EXPECT_NEAR(exact_zz::kd_constant_potential(u, zs), kd, 1e-13 * std::max(1.0, kd));
    }
  }
}

TEST(ExactZz, ConstantChargeRelation) {
  for (double b : {0.5, 10.0, 500.0}) {
    for (double u : {1e-6, 0.5, 5.0}) {
      const double zs = exact_zz::surface_potential_constant_charge(u, b);
      EXPECT_NEAR((2 * std::cosh(zs) - 2 * std::cosh(u)) / (b * b), 1.0, 1e-12);
    }
    for (double kd : {0.05, 1.0, 10.0}) {
      const double u = exact_zz::u_constant_charge(kd, b);
      EXPECT_NEAR(exact_zz::kd_constant_charge(u, b), kd, 1e-13 * std::max(1.0, kd));
    }
  }
}
