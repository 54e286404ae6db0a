#include "dem/platelets.hpp"

#include <algorithm>
#include <cmath>

namespace claydem::dem {

void Platelets::resize(size_t n) {
  position_m.resize(n, Vec2::Zero());
  angle_rad.resize(n, 0.0);
  length_m.resize(n, 0.0);
  velocity_m_per_s.resize(n, Vec2::Zero());
  angular_velocity_rad_per_s.resize(n, 0.0);
  force_n_per_m.resize(n, Vec2::Zero());
  torque_n.resize(n, 0.0);
  external_force_n_per_m.resize(n, Vec2::Zero());
  mass_kg_per_m.resize(n, 0.0);
  inertia_kg_m.resize(n, 0.0);
}

void Platelets::set_masses(double density, double thickness, double mass_scale) {
  for (size_t i = 0; i < size(); ++i) {
    mass_kg_per_m[i] = mass_scale * density * length_m[i] * thickness;
    inertia_kg_m[i] = mass_kg_per_m[i] * length_m[i] * length_m[i] / 12.0;
  }
}

double Platelets::kinetic_energy_j_per_m() const {
  double e = 0.0;
  for (size_t i = 0; i < size(); ++i) {
    e += 0.5 * mass_kg_per_m[i] * velocity_m_per_s[i].squaredNorm() +
         0.5 * inertia_kg_m[i] * angular_velocity_rad_per_s[i] * angular_velocity_rad_per_s[i];
  }
  return e;
}

Vec2 Platelets::max_projected_length_m() const {
  Vec2 extent = Vec2::Zero();
  for (size_t i = 0; i < size(); ++i) {
    extent.x() = std::max(extent.x(), length_m[i] * std::abs(std::cos(angle_rad[i])));
    extent.y() = std::max(extent.y(), length_m[i] * std::abs(std::sin(angle_rad[i])));
  }
  return extent;
}

}  // namespace claydem::dem
