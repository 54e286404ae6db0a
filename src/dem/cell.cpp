#include "dem/cell.hpp"

#include <algorithm>
#include <cmath>

namespace claydem::dem {

double StressServo::update(double sigma_yy, double dt) {
  // Relative error, so the gains do not depend on the stress level: too little stress (e > 0)
  // asks for compression (a negative strain rate).
  const double scale = std::abs(target_sigma_yy_pa);
  const double e = (target_sigma_yy_pa - sigma_yy) / scale;
  // The stress change since the last update followed that update's strain step. Where the
  // step was a good part of the largest one, it is the sample's (mostly affine) response: the
  // estimate takes a larger value at once and relaxes toward smaller ones over ~1000 steps.
  // Without the cap, a stiff, contact-bound sample flipped between +-servo_band of the target
  // every step at full rate and never came within tolerance.
  if (std::abs(last_strain) > 0.25 * max_strain_rate_per_s * dt) {
    const double measured = -(sigma_yy - last_sigma_yy_pa) / scale / last_strain;
    if (measured > stiffness) {
      stiffness = measured;
    } else {
      stiffness += 1e-3 * (std::max(measured, 0.0) - stiffness);
    }
  }
  double gain = proportional_per_s;
  if (stiffness > 0.0) gain = std::min(gain, 0.5 / (stiffness * dt));
  integral_error_s += e * dt;
  const double rate = std::clamp(-(gain * e + integral_per_s2 * integral_error_s),
                                 -max_strain_rate_per_s, max_strain_rate_per_s);
  last_sigma_yy_pa = sigma_yy;
  last_strain = rate * dt;
  return rate;
}

}  // namespace claydem::dem
