#include "dem/pair_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "core/error.hpp"
#include "dem/double_layer.hpp"
#include "dem/gauss.hpp"

namespace claydem::dem {

namespace {

// Panels of the fixed rules in u: for the table (k at a node) and for a line integral.
constexpr int kTablePanels = 64;
constexpr int kLinePanels = 12;

}  // namespace

PairKernel::PairKernel(const std::function<pb::PressureSample(double)>& pressure,
                       double min_separation_m, double range_m, int nodes)
    : min_r_m_(min_separation_m), range_m_(range_m) {
  if (!(min_separation_m > 0.0 && range_m > min_separation_m) || nodes < 4) {
    throw InputError("pair kernel: need 0 < smallest separation < range and 4 nodes or more");
  }
  log_min_ = std::log(min_r_m_);
  const double step = (std::log(range_m_) - log_min_) / (nodes - 1);
  inv_step_ = 1.0 / step;
  r_.resize(nodes);
  k_.assign(nodes, 0.0);
  dk_.assign(nodes, 0.0);
  for (int i = 0; i < nodes; ++i) r_[i] = i == nodes - 1 ? range_m_ : std::exp(log_min_ + i * step);
  // k(r) = (1/pi) int_0^U Pi(r cosh u) du and k'(r) = (1/pi) int_0^U Pi'(r cosh u) cosh u du,
  // with U = acosh(range / r) (Pi is zero beyond). The term Pi(range) dU/dr of a law that
  // stops with a jump is left out of k': it is what makes k a square root at the range, which
  // no cubic follows; the last node has k = 0 and the secant slope.
  for (int i = 0; i + 1 < nodes; ++i) {
    const double r = r_[i], upper = std::acosh(range_m_ / r), du = upper / kTablePanels;
    double k = 0.0, dk = 0.0;
    for (int p = 0; p < kTablePanels; ++p) {
      for (int g = 0; g < 6; ++g) {
        const double u = du * (p + 0.5 + 0.5 * gauss::kNode6[g]), c = std::cosh(u);
        const pb::PressureSample ps = pressure(r * c);
        k += gauss::kWeight6[g] * ps.pressure_pa;
        dk += gauss::kWeight6[g] * ps.dpressure_dh_pa_per_m * c;
      }
    }
    k_[i] = 0.5 * du * k / std::numbers::pi;
    dk_[i] = 0.5 * du * dk / std::numbers::pi;
  }
  dk_[nodes - 1] = (k_[nodes - 1] - k_[nodes - 2]) / (r_[nodes - 1] - r_[nodes - 2]);
  // The table of G(D, z): along each row, u = z U with U = acosh(range / D), G the running
  // integral of f(u) = k(D cosh u) D cosh u (6-point Gauss per interval), d/dD at fixed z the
  // running integral of f_D plus f(u) z dU/dD, and the z-slopes f U, exact for the kernel table.
  // Rows at even steps of x = ln D + D / l_x: logarithmic where D is small (where Pi varies on
  // the scale of D itself), linear beyond l_x (where it decays on a length of its own).
  g_scale_m_ = range_m_ / 40.0;
  g_x0_ = x_of(min_r_m_);
  g_step_x_ = (x_of(range_m_) - g_x0_) / (kDNodes - 1);
  g_.assign(static_cast<size_t>(kDNodes) * kZNodes, Node{0, 0, 0, 0});
  double d = min_r_m_;
  for (int i = 0; i + 1 < kDNodes; ++i) {
    const double target = g_x0_ + i * g_step_x_;
    for (int it = 0; it < 60; ++it) {  // Newton on x(D) = target, from the previous row
      const double step = (x_of(d) - target) / (1.0 / d + 1.0 / g_scale_m_);
      d = std::max(0.5 * d, d - step);
      if (std::abs(step) < 1e-15 * d) break;
    }
    const double dx_dd = 1.0 / d + 1.0 / g_scale_m_;
    const double big_u = std::acosh(range_m_ / d);
    const double du_dd = -range_m_ / (d * std::sqrt(range_m_ * range_m_ - d * d));
    auto f_of = [&](double u, double& f, double& f_d, double& f_u) {
      const double ch = std::cosh(u), sh = std::sinh(u);
      const Value kv = at(d * ch);
      const double inner = kv.dk_dr * d * ch + kv.k;
      f = kv.k * d * ch;
      f_d = inner * ch;
      f_u = inner * d * sh;
    };
    double g = 0.0, g_d = 0.0;
    for (int j = 0; j < kZNodes; ++j) {
      const double z = static_cast<double>(j) / (kZNodes - 1);
      if (j > 0) {
        const double z0 = static_cast<double>(j - 1) / (kZNodes - 1);
        const double du = (z - z0) * big_u;
        for (int q = 0; q < 6; ++q) {
          const double zz = z0 + (z - z0) * (0.5 + 0.5 * gauss::kNode6[q]);
          double f, f_d, f_u;
          f_of(zz * big_u, f, f_d, f_u);
          // d/dD at fixed z of int_0^{zU} f du = int_0^{zU} f_D du + f(zU) z U': the second
          // term is added below at the node, the integrand here is f_D plus the moving nodes'
          // share, f_u z' U' (u = z' U inside the integral).
          g += 0.5 * du * gauss::kWeight6[q] * f;
          g_d += 0.5 * du * gauss::kWeight6[q] * (f_d + f_u * zz * du_dd) +
                 0.5 * (z - z0) * du_dd * gauss::kWeight6[q] * f;
        }
      }
      double f, f_d, f_u;
      f_of(z * big_u, f, f_d, f_u);
      Node& n = g_[static_cast<size_t>(i) * kZNodes + j];
      n.g = g;
      n.gx = g_d / dx_dd;
      n.gz = big_u * f;
      n.gxz = (du_dd * f + big_u * (f_d + f_u * z * du_dd)) / dx_dd;
    }
  }
}

PairKernel PairKernel::of_gap_energy(const GapEnergy& gap, double obliquity_exponent, int nodes) {
  const double m = obliquity_exponent;
  if (!(m >= 0.0 && m <= 4.0))
    throw InputError("pair kernel: the obliquity exponent must be in [0, 4]");
  // rho(D) = -d/dD (W / D^m) = Pi / D^m + m W / D^(m+1), W(D) = V(D / 2), W' = -Pi(D / 2), and
  // its slope Pi' / D^m - 2 m Pi / D^(m+1) - m (m+1) W / D^(m+2) (Pi' = d/dD = d/dh / 2).
  auto rho = [&gap, m](double separation_m) {
    const GapEnergy::Point e = gap.at(0.5 * separation_m);
    const double pi = e.pressure_pa, dpi = 0.5 * e.dpressure_dh_pa_per_m;
    if (m == 0.0) return pb::PressureSample{pi, dpi};
    const double d = separation_m, dm = std::pow(d, -m);
    return pb::PressureSample{dm * (pi + m * e.v / d),
                              dm * (dpi - 2.0 * m * pi / d - m * (m + 1.0) * e.v / (d * d))};
  };
  PairKernel k(rho, 2.0 * gap.floor_half_gap_m(), 2.0 * gap.cutoff_half_gap_m(), nodes);
  k.obliquity_exponent_ = m;
  return k;
}

PairKernel::Line PairKernel::face_line(double distance_m, double tau1_m, double tau2_m) const {
  Line l = line(distance_m, tau1_m, tau2_m);
  const double m = obliquity_exponent_;
  if (m == 0.0) return l;
  const bool held = distance_m < min_r_m_;
  const double d = held ? min_r_m_ : distance_m, f = std::pow(d, m);
  // d/dD of D^m G: m D^(m-1) G + D^m dG/dD (zero where held: l.d_distance is zero there too)
  l.d_distance = held ? 0.0 : m * f / d * l.value + f * l.d_distance;
  l.value *= f;
  l.d_tau1 *= f;
  l.d_tau2 *= f;
  return l;
}

PairKernel::Value PairKernel::at(double r_m) const {
  if (r_m >= range_m_) return {};
  const double r = std::max(r_m, min_r_m_);
  // Cubic Hermite in x = ln r: nodal slopes dk/dx = r dk/dr.
  const double x = (std::log(r) - log_min_) * inv_step_;
  const int n = static_cast<int>(r_.size());
  const int i = std::clamp(static_cast<int>(x), 0, n - 2);
  const double t = x - i, h = 1.0 / inv_step_;
  const double m0 = r_[i] * dk_[i] * h, m1 = r_[i + 1] * dk_[i + 1] * h;
  const double t2 = t * t, t3 = t2 * t;
  const double k = (2 * t3 - 3 * t2 + 1) * k_[i] + (t3 - 2 * t2 + t) * m0 +
                   (-2 * t3 + 3 * t2) * k_[i + 1] + (t3 - t2) * m1;
  const double dk_dt = (6 * t2 - 6 * t) * k_[i] + (3 * t2 - 4 * t + 1) * m0 +
                       (-6 * t2 + 6 * t) * k_[i + 1] + (3 * t2 - 2 * t) * m1;
  // dk/dr = dk/dt dt/dx dx/dr; held (zero slope) below the smallest separation.
  return {k, r_m < min_r_m_ ? 0.0 : dk_dt * inv_step_ / r};
}

PairKernel::Line PairKernel::line_by_rule(double distance_m, double tau1_m, double tau2_m) const {
  Line out;
  if (distance_m >= range_m_ || !(tau2_m > tau1_m)) return out;
  const bool held = distance_m < min_r_m_;  // at contact the kernel is held: so is the line
  const double d = held ? min_r_m_ : distance_m;
  // t = D sinh u: the segment is u in [u_a, u_b], within |u| < U = acosh(range / D).
  const double big_u = std::acosh(range_m_ / d);
  const double du_big_dd = -range_m_ / (d * std::sqrt(range_m_ * range_m_ - d * d));
  auto limit = [&](double tau, double sign, double& u, double& du_dtau, double& du_dd) {
    const double root = std::hypot(d, tau);
    u = std::asinh(tau / d);
    du_dtau = 1.0 / root;
    du_dd = -tau / (d * root);
    if (sign * u > big_u) {
      u = sign * big_u;
      du_dtau = 0.0;
      du_dd = sign * du_big_dd;
    }
  };
  double ua, dua_dtau, dua_dd, ub, dub_dtau, dub_dd;
  limit(tau1_m, -1.0, ua, dua_dtau, dua_dd);
  limit(tau2_m, 1.0, ub, dub_dtau, dub_dd);
  if (!(ub > ua)) return out;
  // S = (ub - ua) / (2 P) sum w f(u_j), u_j = ua (1 - c_j) + ub c_j, f(u) = k(D cosh u) D cosh u.
  double sum = 0.0, s_a = 0.0, s_b = 0.0, s_d = 0.0;
  const double span = ub - ua, scale = 0.5 * span / kLinePanels;
  for (int p = 0; p < kLinePanels; ++p) {
    for (int g = 0; g < 6; ++g) {
      const double c = (p + 0.5 + 0.5 * gauss::kNode6[g]) / kLinePanels;
      const double u = ua + span * c, ch = std::cosh(u), sh = std::sinh(u);
      const Value kv = at(d * ch);
      const double w = gauss::kWeight6[g];
      const double f = kv.k * d * ch;
      const double f_u = (kv.dk_dr * d * ch + kv.k) * d * sh;
      const double f_d = (kv.dk_dr * d * ch + kv.k) * ch;
      sum += w * f;
      s_a += w * f_u * (1.0 - c);
      s_b += w * f_u * c;
      s_d += w * f_d;
    }
  }
  const double inv = 0.5 / kLinePanels;
  out.value = scale * sum;
  const double d_ua = -inv * sum + scale * s_a, d_ub = inv * sum + scale * s_b;
  out.d_tau1 = d_ua * dua_dtau;
  out.d_tau2 = d_ub * dub_dtau;
  out.d_distance = held ? 0.0 : scale * s_d + d_ua * dua_dd + d_ub * dub_dd;
  return out;
}

PairKernel::Half PairKernel::half_line(const Row& row, double tau) const {
  const double d = row.d, big_u = row.big_u, du_big_dd = row.du_big_dd;
  const double root = std::hypot(d, tau), u = std::asinh(tau / d);
  double z = u / big_u, dz_dtau = 1.0 / (big_u * root);
  double dz_dd = (-tau / (d * root) * big_u - u * du_big_dd) / (big_u * big_u);
  if (z >= 1.0) {
    z = 1.0;
    dz_dtau = dz_dd = 0.0;
  }
  const double x = row.x;
  const int i = std::clamp(static_cast<int>(x), 0, kDNodes - 2);
  const double zs = z * (kZNodes - 1);
  const int j = std::clamp(static_cast<int>(zs), 0, kZNodes - 2);
  const double tx = x - i, tz = zs - j, hx = g_step_x_, hz = 1.0 / (kZNodes - 1);
  auto basis = [](double t, double* h, double* dh) {  // h0, h1, hbar0, hbar1 and slopes
    const double t2 = t * t, t3 = t2 * t;
    h[0] = 2 * t3 - 3 * t2 + 1, h[1] = -2 * t3 + 3 * t2, h[2] = t3 - 2 * t2 + t, h[3] = t3 - t2;
    dh[0] = 6 * t2 - 6 * t, dh[1] = -6 * t2 + 6 * t, dh[2] = 3 * t2 - 4 * t + 1,
    dh[3] = 3 * t2 - 2 * t;
  };
  double bx[4], dbx[4], bz[4], dbz[4];
  basis(tx, bx, dbx);
  basis(tz, bz, dbz);
  double g = 0.0, g_tx = 0.0, g_tz = 0.0;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      const Node& n = g_[static_cast<size_t>(i + a) * kZNodes + (j + b)];
      const double c[4] = {n.g, hx * n.gx, hz * n.gz, hx * hz * n.gxz};
      const double wx[2] = {bx[a], bx[2 + a]}, wz[2] = {bz[b], bz[2 + b]};
      const double dwx[2] = {dbx[a], dbx[2 + a]}, dwz[2] = {dbz[b], dbz[2 + b]};
      g +=
          wx[0] * wz[0] * c[0] + wx[1] * wz[0] * c[1] + wx[0] * wz[1] * c[2] + wx[1] * wz[1] * c[3];
      g_tx += dwx[0] * wz[0] * c[0] + dwx[1] * wz[0] * c[1] + dwx[0] * wz[1] * c[2] +
              dwx[1] * wz[1] * c[3];
      g_tz += wx[0] * dwz[0] * c[0] + wx[1] * dwz[0] * c[1] + wx[0] * dwz[1] * c[2] +
              wx[1] * dwz[1] * c[3];
    }
  }
  const double g_x = g_tx / hx, g_z = g_tz / hz;  // per x, per z
  return {g, g_x * (1.0 / d + 1.0 / g_scale_m_) + g_z * dz_dd, g_z * dz_dtau};
}

PairKernel::Line PairKernel::line(double distance_m, double tau1_m, double tau2_m) const {
  Line out;
  if (distance_m >= range_m_ || !(tau2_m > tau1_m)) return out;
  const bool held = distance_m < min_r_m_;
  const double d = held ? min_r_m_ : distance_m;
  // G is odd in tau: G(D, -tau) = -G(D, tau), with the same tau-slope.
  const Row row{d, std::acosh(range_m_ / d),
                -range_m_ / (d * std::sqrt(range_m_ * range_m_ - d * d)),
                (x_of(d) - g_x0_) / g_step_x_};
  auto signed_half = [&](double tau) {
    Half h = half_line(row, std::abs(tau));
    if (tau < 0.0) h.value = -h.value, h.d_distance = -h.d_distance;
    return h;
  };
  const Half a = signed_half(tau1_m), b = signed_half(tau2_m);
  out.value = b.value - a.value;
  out.d_tau1 = -a.d_tau;
  out.d_tau2 = b.d_tau;
  out.d_distance = held ? 0.0 : b.d_distance - a.d_distance;
  return out;
}

namespace {
// The hat of node j in ln D (held beyond the end nodes) and its slope in D.
struct Hat {
  double value, slope;
};
Hat hat(const std::vector<double>& node, size_t j, double d) {
  const size_t n = node.size();
  if (n == 1) return {1.0, 0.0};
  if (d <= node.front()) return {j == 0 ? 1.0 : 0.0, 0.0};
  if (d >= node.back()) return {j == n - 1 ? 1.0 : 0.0, 0.0};
  size_t i = 0;
  while (i + 2 < n && d > node[i + 1]) ++i;
  const double x = std::log(d), x0 = std::log(node[i]), x1 = std::log(node[i + 1]);
  const double t = (x - x0) / (x1 - x0), dt_dd = 1.0 / ((x1 - x0) * d);
  if (j == i) return {1.0 - t, -dt_dd};
  if (j == i + 1) return {t, dt_dd};
  return {0.0, 0.0};
}

}  // namespace

std::shared_ptr<const PairKernel> PairKernel::end_terms(const std::vector<double>& node,
                                                        const std::vector<double>& ratio,
                                                        const GapEnergy& gap) {
  auto rho = [&](double d) {
    const GapEnergy::Point e = gap.at(0.5 * d);
    double r = 0.0, dr = 0.0;
    for (size_t j = 0; j < node.size(); ++j) {
      const Hat h = hat(node, j, d);
      r += ratio[j] * h.value;
      dr += ratio[j] * h.slope;
    }
    return pb::PressureSample{r * e.pressure_pa,
                              dr * e.pressure_pa + 0.5 * r * e.dpressure_dh_pa_per_m};
  };
  return std::make_shared<PairKernel>(rho, 2.0 * gap.floor_half_gap_m(),
                                      2.0 * gap.cutoff_half_gap_m());
}

EndKernels::EndKernels(std::vector<double> length_m,
                       std::vector<std::shared_ptr<const PairKernel>> kernels)
    : length_m_(std::move(length_m)), kernels_(std::move(kernels)) {
  if (kernels_.empty() || kernels_.size() != length_m_.size() ||
      !std::is_sorted(length_m_.begin(), length_m_.end()) ||
      std::adjacent_find(length_m_.begin(), length_m_.end()) != length_m_.end()) {
    throw InputError("end terms: one kernel per calibration length, the lengths ascending");
  }
}

std::shared_ptr<const EndKernels> EndKernels::of_nodes(
    const std::vector<double>& separation_m, const std::vector<double>& length_m,
    const std::vector<std::vector<double>>& ratio_m, const GapEnergy& gap) {
  std::vector<std::shared_ptr<const PairKernel>> kernels;
  for (const auto& ratio : ratio_m) kernels.push_back(PairKernel::end_terms(separation_m, ratio, gap));
  return std::make_shared<EndKernels>(length_m, std::move(kernels));
}

PairKernel::Line EndKernels::face_line(double distance_m, double tau1_m, double tau2_m,
                                       double pair_length_m) const {
  if (pair_length_m <= length_m_.front()) {
    return kernels_.front()->face_line(distance_m, tau1_m, tau2_m);
  }
  if (pair_length_m >= length_m_.back()) return kernels_.back()->face_line(distance_m, tau1_m, tau2_m);
  const size_t hi = static_cast<size_t>(
      std::upper_bound(length_m_.begin(), length_m_.end(), pair_length_m) - length_m_.begin());
  const double w = (1.0 / length_m_[hi - 1] - 1.0 / pair_length_m) /
                   (1.0 / length_m_[hi - 1] - 1.0 / length_m_[hi]);
  const PairKernel::Line a = kernels_[hi - 1]->face_line(distance_m, tau1_m, tau2_m);
  const PairKernel::Line b = kernels_[hi]->face_line(distance_m, tau1_m, tau2_m);
  auto mix = [w](double x, double y) { return (1.0 - w) * x + w * y; };
  return {mix(a.value, b.value), mix(a.d_distance, b.d_distance), mix(a.d_tau1, b.d_tau1),
          mix(a.d_tau2, b.d_tau2)};
}

}  // namespace claydem::dem
