// The pair kernel (dem/pair_kernel.hpp) against closed forms: for an exponential pressure law
// the Abel inversion is a Bessel function, k(r) = (P0 / pi) K0(r / l), whose line integral over
// an infinite plate is P0 l exp(-D / l); finite segments against GSL's adaptive quadrature;
// derivatives against central differences; and the DEM's exact PB table against its own gap
// energy V(h).
#include <gsl/gsl_integration.h>
#include <gsl/gsl_sf_bessel.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "dem/double_layer.hpp"
#include "dem/pair_kernel.hpp"
#include "pb/electrolyte.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::dem {
namespace {

constexpr double kP0 = 2.0e5, kDecay = 4e-9;  // Pa, m

PairKernel exponential_kernel() {
  auto pressure = [](double d) {
    const double p = kP0 * std::exp(-d / kDecay);
    return pb::PressureSample{p, -p / kDecay};
  };
  return PairKernel(pressure, 0.05e-9, 60.0 * kDecay);
}

double bessel_kernel(double r) { return kP0 / std::numbers::pi * gsl_sf_bessel_K0(r / kDecay); }

TEST(PairKernel, ExponentialLawGivesTheBesselKernel) {
  const PairKernel k = exponential_kernel();
  for (double r : {0.05e-9, 0.3e-9, 1e-9, 4e-9, 12e-9, 40e-9}) {
    const double exact = bessel_kernel(r);
    EXPECT_NEAR(k.at(r).k / exact, 1.0, 1e-6) << "r = " << r;
    // K0' = -K1
    const double slope = -kP0 / std::numbers::pi * gsl_sf_bessel_K1(r / kDecay) / kDecay;
    EXPECT_NEAR(k.at(r).dk_dr / slope, 1.0, 1e-4) << "r = " << r;
  }
  EXPECT_EQ(k.at(61.0 * kDecay).k, 0.0);
}

TEST(PairKernel, InfinitePlateHasTheGapEnergy) {
  // int k(sqrt(D^2 + s^2)) ds = W(D) = int_D^inf Pi = P0 l exp(-D / l), at every D. The
  // fixed rule in u loses digits where the integrand narrows (about 1/sqrt(D / l) wide): 1e-6
  // to 10 decay lengths, 1e-5 at 20 (where W is 2e-9 of its value at contact).
  const PairKernel k = exponential_kernel();
  for (double d : {0.1e-9, 1e-9, 5e-9, 20e-9, 40e-9, 80e-9}) {
    const double exact = kP0 * kDecay * std::exp(-d / kDecay);
    EXPECT_NEAR(k.line(d, -1e-6, 1e-6).value / exact, 1.0, d > 10.0 * kDecay ? 2e-5 : 1e-6)
        << "D = " << d;
  }
}

struct BesselLine {
  double distance;
};

double bessel_integrand(double t, void* params) {
  const double d = static_cast<BesselLine*>(params)->distance;
  return bessel_kernel(std::hypot(d, t));
}

TEST(PairKernel, SegmentsMatchAdaptiveQuadrature) {
  const PairKernel k = exponential_kernel();
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(2000);
  for (double d : {0.2e-9, 2e-9, 10e-9}) {
    for (auto [t1, t2] : {std::pair{-30e-9, 50e-9}, {3e-9, 9e-9}, {-1e-9, 0.5e-9}, {-200e-9, -2e-9}}) {
      BesselLine line{d};
      gsl_function f{&bessel_integrand, &line};
      double exact = 0.0, err = 0.0;
      // Split at the foot of the perpendicular, where the integrand peaks.
      double sum = 0.0;
      const double cuts[3] = {t1, std::clamp(0.0, t1, t2), t2};
      for (int i = 0; i < 2; ++i) {
        if (cuts[i + 1] <= cuts[i]) continue;
        gsl_integration_qag(&f, cuts[i], cuts[i + 1], 0.0, 1e-11, 2000, GSL_INTEG_GAUSS61, ws,
                            &exact, &err);
        sum += exact;
      }
      EXPECT_NEAR(k.line(d, t1, t2).value / sum, 1.0, 2e-6) << "D = " << d << ", [" << t1 << ", " << t2 << "]";
    }
  }
  gsl_integration_workspace_free(ws);
}

TEST(PairKernel, LineDerivativesAreThoseOfItsValue) {
  const PairKernel k = exponential_kernel();
  for (double d : {0.3e-9, 3e-9, 30e-9}) {
    for (auto [t1, t2] : {std::pair{-20e-9, 40e-9}, {1e-9, 6e-9}, {-300e-9, 300e-9}}) {
      const PairKernel::Line l = k.line(d, t1, t2);
      const double e = 1e-6 * d;
      const double dd = (k.line(d + e, t1, t2).value - k.line(d - e, t1, t2).value) / (2 * e);
      const double d1 = (k.line(d, t1 + e, t2).value - k.line(d, t1 - e, t2).value) / (2 * e);
      const double d2 = (k.line(d, t1, t2 + e).value - k.line(d, t1, t2 - e).value) / (2 * e);
      const double scale = std::abs(l.value) / d;
      EXPECT_NEAR(l.d_distance, dd, 1e-6 * scale) << "D = " << d;
      EXPECT_NEAR(l.d_tau1, d1, 1e-6 * scale) << "D = " << d;
      EXPECT_NEAR(l.d_tau2, d2, 1e-6 * scale) << "D = " << d;
    }
  }
}

TEST(PairKernel, ExactPbTableHasItsGapEnergy) {
  // The DEM's table of the exact PB law (1 mM NaCl, montmorillonite): the kernel built from
  // its Pi has, over an infinite plate, the table's own V(h), integrated from Pi in h; with an
  // obliquity exponent m too (k_m from Pi and V, the face line D^m times its line integral).
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl", 1e-3);
  const auto law = pb::TabulatedPressureLaw::exact(fluid, pb::Surface::from_cec(1.0, 800.0));
  const GapEnergy gap(law, 0.05e-9, 100e-9);
  for (double m : {0.0, 0.5, 1.0}) {
    const PairKernel k = PairKernel::of_gap_energy(gap, m);
    for (double h : {0.1e-9, 0.5e-9, 2e-9, 8e-9, 30e-9}) {
      EXPECT_NEAR(k.face_line(2.0 * h, -1e-6, 1e-6).value / gap(h), 1.0, 1e-5)
          << "h = " << h << ", m = " << m;
    }
  }
}

}  // namespace
}  // namespace claydem::dem
