#pragma once
// The plate surface boundary condition (docs/theory.md, section 2.2).
#include <string>

namespace claydem::pb {

enum class BoundaryKind { constant_charge, constant_potential };

struct Surface {
  BoundaryKind kind = BoundaryKind::constant_charge;
  double charge_c_per_m2 = 0.0;  // signed; montmorillonite is negative
  double potential_v = 0.0;      // signed

  static Surface charge(double charge_c_per_m2) {
    return {BoundaryKind::constant_charge, charge_c_per_m2, 0.0};
  }
  static Surface potential(double potential_v) {
    return {BoundaryKind::constant_potential, 0.0, potential_v};
  }
  // sigma = -CEC F / SSA, the layer charge spread over the whole specific surface.
  static Surface from_cec(double cec_meq_per_g, double specific_surface_m2_per_g);

  double value() const {
    return kind == BoundaryKind::constant_charge ? charge_c_per_m2 : potential_v;
  }
  std::string describe() const;
};

// Throws InputError outside |sigma| <= 0.5 C/m^2 or |psi| <= 1 V.
void validate(const Surface& surface);

}  // namespace claydem::pb
