#include "dem/double_layer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "dem/gauss.hpp"
#include "core/error.hpp"

namespace claydem::dem {

GapEnergy::GapEnergy(const pb::PressureLaw& law, double floor, double cutoff, int nodes)
    : floor_m_(floor), cutoff_m_(cutoff) {
  if (!(floor > 0.0 && cutoff > floor) || nodes < 2) {
    throw InputError("double layer: need 0 < floor half-gap < cutoff half-gap");
  }
  const double log_floor = std::log(floor);
  const double step = (std::log(cutoff) - log_floor) / (nodes - 1);
  h_.resize(nodes);
  std::vector<double> v(nodes, 0.0), dv(nodes), d2v(nodes);
  for (int k = 0; k < nodes; ++k) {
    h_[k] = k == nodes - 1 ? cutoff : std::exp(log_floor + k * step);
    const pb::PressureSample ps = law.evaluate(h_[k]);
    dv[k] = -2.0 * ps.pressure_pa;
    d2v[k] = -2.0 * ps.dpressure_dh_pa_per_m;
  }
  // From the cutoff inward, 4-point Gauss-Legendre per interval (relative error ~1e-10 here).
  for (int k = nodes - 2; k >= 0; --k) {
    const double a = h_[k], b = h_[k + 1], half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double sum = 0.0;
    for (int g = 0; g < 4; ++g) {
      sum += gauss::kWeight4[g] * law.pressure_pa(mid + half * gauss::kNode4[g]);
    }
    v[k] = v[k + 1] + 2.0 * half * sum;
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
  // The quintic Hermite interpolant of V per interval (V, V' and V'' at both ends), and U at
  // the nodes, its exact integral.
  segments_.resize(nodes - 1);
  std::vector<double> u(nodes, 0.0);
  for (int k = nodes - 2; k >= 0; --k) {
    const double dh = h_[k + 1] - h_[k];
    Segment& g = segments_[k];
    double* a = g.a;
    a[0] = v[k];
    a[1] = dh * dv[k];
    a[2] = 0.5 * dh * dh * d2v[k];
    const double d = v[k + 1] - (a[0] + a[1] + a[2]), e = dh * dv[k + 1] - (a[1] + 2.0 * a[2]),
                 f = dh * dh * d2v[k + 1] - 2.0 * a[2];
    a[3] = 10.0 * d - 4.0 * e + 0.5 * f;
    a[4] = -15.0 * d + 7.0 * e - f;
    a[5] = 6.0 * d - 3.0 * e + 0.5 * f;
    double integral = 0.0;
    for (int i = 0; i < 6; ++i) integral += a[i] / (i + 1);
    u[k] = u[k + 1] + dh * integral;
    g.h0 = h_[k];
    g.inv_dh = 1.0 / dh;
    g.dh = dh;
    g.u0 = u[k];
  }
  floor_v_ = v.front();
  floor_dv_ = dv.front();
  floor_u_ = u.front();
}

int GapEnergy::interval(double h) const {
  // floor < h < cutoff here
  const int last = static_cast<int>(h_.size()) - 2;
  int k = bucket_start_[(std::bit_cast<std::uint64_t>(h) >> (52 - kBucketBits)) - first_bucket_];
  while (k < last && h > h_[k + 1]) ++k;
  return k;
}

namespace {
// The first three Taylor coefficients of a segment's quintic at t: V, V' and V''/2 (r = 1/dh).
// Both GapEnergy::expand and GapEnergy::at take them from here, so a point and an expansion
// about it agree bit for bit.
inline void low_coefficients(const double* a, double t, double r, double* c) {
  c[0] = a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * (a[4] + t * a[5]))));
  c[1] = r * (a[1] + t * (2 * a[2] + t * (3 * a[3] + t * (4 * a[4] + t * 5 * a[5]))));
  c[2] = r * r * (a[2] + t * (3 * a[3] + t * (6 * a[4] + t * 10 * a[5])));
}
}  // namespace

GapEnergy::Local GapEnergy::expand(int k, double h) const {
  const Segment& g = segments_[k];
  const double* a = g.a;
  const double t = (h - g.h0) * g.inv_dh, r = g.inv_dh;
  Local l;
  l.lo_m = h_[k];
  l.hi_m = h_[k + 1];
  l.h_m = h;
  low_coefficients(a, t, r, l.c);
  l.c[3] = r * r * r * (a[3] + t * (4 * a[4] + t * 10 * a[5]));
  l.c[4] = r * r * r * r * (a[4] + t * 5 * a[5]);
  l.c[5] = r * r * r * r * r * a[5];
  return l;
}

GapEnergy::Point GapEnergy::at(double h) const {
  if (h >= cutoff_m_) return {};
  if (h <= floor_m_) {
    const double d = floor_m_ - h;
    return {floor_v_ - floor_dv_ * d, floor_u_ + floor_v_ * d - 0.5 * floor_dv_ * d * d,
            -0.5 * floor_dv_, 0.0};
  }
  const int k = interval(h);
  const Segment& g = segments_[k];
  const double* a = g.a;
  const double t = (h - g.h0) * g.inv_dh;
  // V, V' and V''/2 as expand has them, without the three higher coefficients that a point
  // does not need (expand was 10 % of a step).
  double c[3];
  low_coefficients(a, t, g.inv_dh, c);
  constexpr double k2 = 1.0 / 2, k3 = 1.0 / 3, k4 = 1.0 / 4, k5 = 1.0 / 5, k6 = 1.0 / 6;
  const double u =
      g.u0 - g.dh * t *
                 (a[0] + t * (k2 * a[1] +
                              t * (k3 * a[2] + t * (k4 * a[3] + t * (k5 * a[4] + t * k6 * a[5])))));
  return {c[0], u, -0.5 * c[1], -c[2]};
}

GapEnergy::Local GapEnergy::local(double h) const {
  if (h >= cutoff_m_) {
    Local l;
    l.lo_m = cutoff_m_;
    l.hi_m = HUGE_VAL;
    l.h_m = h;
    return l;
  }
  if (h <= floor_m_) {
    Local l;
    l.lo_m = -HUGE_VAL;
    l.hi_m = floor_m_;
    l.h_m = h;
    l.c[0] = floor_v_ - floor_dv_ * (floor_m_ - h);
    l.c[1] = floor_dv_;
    return l;
  }
  return expand(interval(h), h);
}

bool GapEnergy::local_over(double h_m, double h_a, double h_b, Local& out) const {
  if (h_m >= cutoff_m_ || h_m <= floor_m_) {
    out = local(h_m);
    return out.holds(h_a) && out.holds(h_b);
  }
  const int k = interval(h_m);
  const double lo = h_[k], hi = h_[k + 1];  // what expand sets as lo_m and hi_m
  if (!(h_a >= lo && h_a <= hi && h_b >= lo && h_b <= hi)) return false;
  out = expand(k, h_m);
  return true;
}

double GapEnergy::operator()(double h) const {
  return at(h).v;
}

}  // namespace claydem::dem
