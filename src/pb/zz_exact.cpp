#include "pb/zz_exact.hpp"

#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_ellint.h>

#include <cmath>
#include <functional>
#include <memory>

#include "core/error.hpp"

namespace claydem::pb::exact_zz {
namespace {

// Kd as a function of u and delta = zs - u, so that delta is never formed by subtraction.
double kd_from(double u, double delta) {
  // GSL aborts on errors by default; we check the status instead.
  static const bool quiet = (gsl_set_error_handler_off(), true);
  (void)quiet;
  if (delta <= 0.0) return 0.0;
  const double a2 = std::exp(-delta);        // sin^2 phi
  const double c2 = -std::expm1(-delta);     // cos^2 phi
  const double kp2 = -std::expm1(-2.0 * u);  // k'^2 = 1 - k^2
  const double d = c2 + kp2 * a2;
  // F(psi, k) = sin psi R_F(cos^2 psi, 1 - k^2 sin^2 psi, 1) with tan psi = 1 / (k' tan phi);
  // 1 - k^2 sin^2 psi simplifies to k'^2 / d (docs/theory.md, eq. 3.4).
  gsl_sf_result r;
  const int status = gsl_sf_ellint_RF_e(kp2 * a2 / d, kp2 / d, 1.0, GSL_PREC_DOUBLE, &r);
  if (status != GSL_SUCCESS) {
    throw SolverError(fmt::format("GSL R_F failed for u = {:.6g}, zs - u = {:.6g}", u, delta));
  }
  return 2.0 * std::exp(-0.5 * u) * std::sqrt(c2 / d) * r.val;
}

// zs - u for constant charge, cancellation-free:
// asinh(x) - asinh(y) = asinh((x^2 - y^2) / (x sqrt(1 + y^2) + y sqrt(1 + x^2))).
double charge_delta(double u, double b) {
  const double s = std::sinh(0.5 * u);
  const double q = 0.25 * b * b;
  const double x = std::sqrt(s * s + q);
  return 2.0 * std::asinh(q / (x * std::cosh(0.5 * u) + s * std::sqrt(1.0 + x * x)));
}

double invert(const std::function<double(double)>& kd_of_u, double kd, double u_max,
              double tolerance) {
  // Kd falls monotonically with u; bracket ln u, then Brent.
  double hi = std::log(u_max);
  double lo = std::min(hi - 1.0, std::log(8.0) - kd - 1.0);
  int expansions = 0;
  while (kd_of_u(std::exp(lo)) < kd) {
    lo -= 2.0;
    if (++expansions > 400) throw SolverError(fmt::format("cannot bracket u for Kd = {}", kd));
  }
  if (kd_of_u(std::exp(hi)) > kd) {
    throw SolverError(fmt::format("Kd = {} is beyond the largest u = {}", kd, u_max));
  }
  struct Ctx {
    const std::function<double(double)>* f;
    double kd;
  } ctx{&kd_of_u, kd};
  gsl_function fn;
  fn.function = [](double l, void* p) {
    auto* c = static_cast<Ctx*>(p);
    return (*c->f)(std::exp(l)) - c->kd;
  };
  fn.params = &ctx;
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> solver(
      gsl_root_fsolver_alloc(gsl_root_fsolver_brent), &gsl_root_fsolver_free);
  gsl_root_fsolver_set(solver.get(), &fn, lo, hi);
  for (int it = 0; it < 300; ++it) {
    gsl_root_fsolver_iterate(solver.get());
    const double a = gsl_root_fsolver_x_lower(solver.get());
    const double b = gsl_root_fsolver_x_upper(solver.get());
    if (gsl_root_test_interval(a, b, tolerance, 0.0) == GSL_SUCCESS) break;
  }
  return std::exp(gsl_root_fsolver_root(solver.get()));
}

}  // namespace

double kd_constant_potential(double u, double zs) {
  return kd_from(u, zs - u);
}

double surface_potential_constant_charge(double u, double b) {
  return u + charge_delta(u, b);
}

double kd_constant_charge(double u, double b) {
  return kd_from(u, charge_delta(u, b));
}

double u_constant_potential(double kd, double zs, double tolerance) {
  return invert([zs](double u) { return kd_from(u, zs - u); }, kd, zs, tolerance);
}

double u_constant_charge(double kd, double b, double tolerance) {
  // At fixed charge, u can be no larger than where Kd vanishes; find an upper end by doubling.
  double u_max = std::max(1.0, std::acosh(std::max(1.0, b / kd)) + 2.0);
  while (kd_constant_charge(u_max, b) > kd) u_max *= 2.0;
  return invert([b](double u) { return kd_constant_charge(u, b); }, kd, u_max, tolerance);
}

double reduced_pressure(double u) {
  const double s = std::sinh(0.5 * u);
  return 2.0 * s * s;
}

}  // namespace claydem::pb::exact_zz
