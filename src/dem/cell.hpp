#pragma once
// The periodic cell: periodic in x and y, fixed width (zero lateral strain, as in an oedometer),
// height driven by a strain rate or by a servo on sigma_yy (docs/dem.md, "Periodic cell").
// Positions move affinely with the cell; platelet velocities are fluctuations about that motion.

namespace claydem::dem {

struct PeriodicCell {
  double width_m = 1.0;
  double height_m = 1.0;
  double strain_rate_per_s = 0.0;  // d ln H / dt; negative compresses
  double area_m2() const { return width_m * height_m; }
};

enum class HeightControl { fixed, strain_rate, stress_servo };

struct StressServo {
  double target_sigma_yy_pa = 0.0;  // compression positive
  double proportional_per_s = 1.0;  // strain rate per unit relative stress error
  double integral_per_s2 = 0.0;
  double max_strain_rate_per_s = 1.0;
  double integral_error_s = 0.0;  // controller state (checkpointed)
  // The sample's measured stiffness, -d(sigma_yy / target)/d(strain), from the stress change
  // that followed each large enough strain step; it caps the gain so that one step's strain
  // corrects at most half the error (docs/numerics.md, "Stress servo"). Checkpointed.
  double stiffness = 0.0;
  double last_sigma_yy_pa = 0.0, last_strain = 0.0;
  // Returns the strain rate for the next step from the current sigma_yy.
  double update(double sigma_yy_pa, double dt_s);
};

}  // namespace claydem::dem
