#pragma once
// The platelets, as structure-of-arrays. Per unit out-of-plane depth: mass rho_s L t (times the
// mass-scaling factor), moment of inertia m L^2 / 12. Forces are per unit depth (N/m), so 2D
// stresses come out in Pa.
#include <vector>

#include "dem/geometry.hpp"

namespace claydem::dem {

struct Platelets {
  std::vector<Vec2> position_m;
  std::vector<double> angle_rad;
  std::vector<double> length_m;
  std::vector<Vec2> velocity_m_per_s;  // fluctuation about the cell's affine motion
  std::vector<double> angular_velocity_rad_per_s;
  std::vector<Vec2> force_n_per_m;
  std::vector<double> torque_n;              // N m / m
  std::vector<Vec2> external_force_n_per_m;  // applied every step (loads in tests, gravity)
  std::vector<double> mass_kg_per_m;
  std::vector<double> inertia_kg_m;  // kg m^2 / m

  size_t size() const { return position_m.size(); }
  void resize(size_t n);
  // Sets masses and inertias from the lengths.
  void set_masses(double density_kg_per_m3, double thickness_m, double mass_scale);
  Segment segment(size_t i) const {
    return {position_m[i], axis_of(angle_rad[i]), 0.5 * length_m[i]};
  }
  double kinetic_energy_j_per_m() const;
  // The largest length projected on x (L |cos|) and on y (L |sin|), each over all platelets.
  Vec2 max_projected_length_m() const;
};

}  // namespace claydem::dem
