#include "dem/double_layer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "pb/error.hpp"

namespace claydem::dem {

GapEnergy::GapEnergy(const pb::PressureLaw& law, double floor, double cutoff, int nodes)
    : floor_m_(floor), cutoff_m_(cutoff) {
  if (!(floor > 0.0 && cutoff > floor) || nodes < 2) {
    throw InputError("double layer: need 0 < floor half-gap < cutoff half-gap");
  }
  static constexpr double kNode[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                      0.8611363115940526};
  static constexpr double kWeight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                        0.3478548451374538};
  const double log_floor = std::log(floor);
  const double step = (std::log(cutoff) - log_floor) / (nodes - 1);
  h_.resize(nodes);
  v_.assign(nodes, 0.0);
  dv_.resize(nodes);
  for (int k = 0; k < nodes; ++k) {
    h_[k] = k == nodes - 1 ? cutoff : std::exp(log_floor + k * step);
    dv_[k] = -2.0 * law.pressure_pa(h_[k]);
  }
  // From the cutoff inward, 4-point Gauss-Legendre per interval (relative error ~1e-10 here).
  for (int k = nodes - 2; k >= 0; --k) {
    const double a = h_[k], b = h_[k + 1], half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double sum = 0.0;
    for (int g = 0; g < 4; ++g) sum += kWeight[g] * law.pressure_pa(mid + half * kNode[g]);
    v_[k] = v_[k + 1] + 2.0 * half * sum;
  }
  // The interval search starts from a bucket of the bits of h: 2^kBucketBits buckets per
  // binade (0.8 % of h at most), narrower than a node step for the usual range (a 600-fold
  // one gives 1.6 % steps), so the search below moves by a node or two; it stays correct, if
  // slower, for narrower ranges.
  first_bucket_ = std::bit_cast<std::uint64_t>(floor) >> (52 - kBucketBits);
  const std::uint64_t last_bucket = std::bit_cast<std::uint64_t>(cutoff) >> (52 - kBucketBits);
  bucket_start_.resize(last_bucket - first_bucket_ + 1);
  for (std::uint64_t key = first_bucket_, k = 0; key <= last_bucket; ++key) {
    const double lower = std::max(floor, std::bit_cast<double>(key << (52 - kBucketBits)));
    while (k + 2 < h_.size() && h_[k + 1] <= lower) ++k;
    bucket_start_[key - first_bucket_] = static_cast<int>(k);
  }
  // U at the nodes: the cubic Hermite interpolant of V integrated exactly over each interval.
  u_.assign(nodes, 0.0);
  for (int k = nodes - 2; k >= 0; --k) {
    const double dh = h_[k + 1] - h_[k];
    u_[k] = u_[k + 1] + 0.5 * dh * (v_[k] + v_[k + 1]) + dh * dh * (dv_[k] - dv_[k + 1]) / 12.0;
  }
}

int GapEnergy::interval(double h) const {
  // floor < h < cutoff here
  const int last = static_cast<int>(h_.size()) - 2;
  int k = bucket_start_[(std::bit_cast<std::uint64_t>(h) >> (52 - kBucketBits)) - first_bucket_];
  while (k < last && h > h_[k + 1]) ++k;
  return k;
}

GapEnergy::Point GapEnergy::at(double h) const {
  if (h >= cutoff_m_) return {};
  if (h <= floor_m_) {
    const double d = floor_m_ - h;
    return {v_.front() - dv_.front() * d, u_.front() + v_.front() * d - 0.5 * dv_.front() * d * d,
            -0.5 * dv_.front()};
  }
  const int k = interval(h);
  const double dh = h_[k + 1] - h_[k], s = (h - h_[k]) / dh, s2 = s * s, s3 = s2 * s;
  auto tail = [s](double a4, double a3, double a2, double a1) {
    return (a4 + a3 + a2 + a1) - (((a4 * s + a3) * s + a2) * s + a1) * s;
  };
  Point p;
  p.v = (2 * s3 - 3 * s2 + 1) * v_[k] + (s3 - 2 * s2 + s) * dh * dv_[k] +
        (-2 * s3 + 3 * s2) * v_[k + 1] + (s3 - s2) * dh * dv_[k + 1];
  const double dv = ((6 * s2 - 6 * s) * v_[k] + (-6 * s2 + 6 * s) * v_[k + 1]) / dh +
                    (3 * s2 - 4 * s + 1) * dv_[k] + (3 * s2 - 2 * s) * dv_[k + 1];
  p.pressure_pa = -0.5 * dv;
  p.u = u_[k + 1] +
        dh * (tail(0.5, -1.0, 0.0, 1.0) * v_[k] + tail(0.25, -2.0 / 3.0, 0.5, 0.0) * dh * dv_[k] +
              tail(-0.5, 1.0, 0.0, 0.0) * v_[k + 1] +
              tail(0.25, -1.0 / 3.0, 0.0, 0.0) * dh * dv_[k + 1]);
  return p;
}

double GapEnergy::operator()(double h) const {
  if (h >= cutoff_m_) return 0.0;
  if (h <= floor_m_) return v_.front() - dv_.front() * (floor_m_ - h);
  const int k = interval(h);
  const double dh = h_[k + 1] - h_[k], s = (h - h_[k]) / dh;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v_[k] + (s3 - 2 * s2 + s) * dh * dv_[k] +
         (-2 * s3 + 3 * s2) * v_[k + 1] + (s3 - s2) * dh * dv_[k + 1];
}

}  // namespace claydem::dem
