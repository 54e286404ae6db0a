#include "dem/cell.hpp"

#include <algorithm>
#include <cmath>

namespace claydem::dem {

double StressServo::update(double sigma_yy, double dt) {
  // Relative error, so the gains do not depend on the stress level: too little stress (e > 0)
  // asks for compression (a negative strain rate).
  const double e = (target_sigma_yy_pa - sigma_yy) / std::abs(target_sigma_yy_pa);
  integral_error_s += e * dt;
  const double rate = -(proportional_per_s * e + integral_per_s2 * integral_error_s);
  return std::clamp(rate, -max_strain_rate_per_s, max_strain_rate_per_s);
}

}  // namespace claydem::dem
