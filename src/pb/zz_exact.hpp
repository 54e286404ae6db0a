#pragma once
// The exact solution for a symmetric z:z electrolyte in z-folded variables (docs/theory.md,
// section 3): u = z e psi_m / k_B T, zs = z e psi_s / k_B T (magnitudes), xi = K x. This is the
// test oracle for the CVODE path; it shares no code with it (GSL elliptic integrals only).
namespace claydem::pb::exact_zz {

// Kd = 2 exp(-u/2) F(psi, k), k = exp(-u), in the cancellation-free Carlson form (eq. 3.3).
// Requires 0 < u <= zs.
double kd_constant_potential(double u, double zs);
// Surface potential of a constant-charge pair: sinh(zs/2) = sqrt(sinh^2(u/2) + b^2/4),
// b = |sigma| / sqrt(2 n eps0 eps_r k_B T) = |dy/dxi| at the surface.
double surface_potential_constant_charge(double u, double b);
double kd_constant_charge(double u, double b);
// Inverses by Brent's method on ln u (GSL), to `tolerance` relative in u.
double u_constant_potential(double kd, double zs, double tolerance = 2e-16);
double u_constant_charge(double kd, double b, double tolerance = 2e-16);
// Pi / (2 n k_B T) = cosh u - 1 = 2 sinh^2(u/2).
double reduced_pressure(double u);

}  // namespace claydem::pb::exact_zz
