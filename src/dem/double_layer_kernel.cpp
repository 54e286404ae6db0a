// The pair-kernel model of the double layer (DoubleLayer::Pair::kernel; docs/dem.md, "Pair
// kernel"). At each sample point a of a source's face (panels of 4 Gauss points, half weight:
// the other face samples the same pair) the ray along the face normal finds the platelets it
// meets, nearest first. Each hit b adds W_b K(a; b), K the kernel's line integral over b's
// facing face, and shields those behind it by S_b:
//
//     e(a) = sum_k P_k W_k K_k,   P_k = prod_{j<k} (1 - S_j),
//
// with W the energy window (1 along b and over the first half of its fringe, fading to 0 at
// kernel_fringe_m beyond each end, and at steep inclinations), S the shield (b's own extent,
// fading over the end taper) and K the face line of the kernel of obliquity exponent m
// (PairKernel::face_line). For an isolated pair whose fringe covers the reach of the kernel,
// the sum of both sources is the weighted double integral of the kernel over the two faces.
// The face ends add the same with the end kernel, at half weight each. Forces and torques are
// the exact gradient of the sum.
#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/double_layer_field.hpp"
#include "dem/gauss.hpp"
#include "dem/pair_kernel.hpp"

namespace claydem::dem {

namespace {

// A candidate b on one side of a: the ray from c_a + s u_a along m meets b's axis at
// lambda = l0 + l1 s, mu = m0 + m1 s (det = m x u_b), for s in [s_lo, s_hi].
struct KernelCandidate {
  long b;
  Vec2 cb, ub;
  double half, det, l0, l1, m0, m1, s_lo, s_hi;
};

struct KernelHit {
  const KernelCandidate* c;
  double lambda, mu;
  double w, dw_dmu, dw_ddet;     // energy window
  double sh, dsh_dmu, dsh_ddet;  // shield
};

constexpr int kMaxHits = 8;

}  // namespace

double DoubleLayerField::evaluate_kernel(const DoubleLayerScene& scene, long a, int panels,
                                         std::vector<Vec2>& force, std::vector<double>& torque,
                                         double& vxx, double& vyy, double& vxy,
                                         double* energy) const {
  const Platelets& p = scene.platelets;
  const PeriodicCell& cell = scene.cell;
  const double t = scene.thickness_m;
  const DoubleLayer& ddl = model_;
  const PairKernel& face_kernel = *ddl.kernel;
  const EndKernels* end_kernel = ddl.end_kernel.get();
  const GapEnergy& gap = *ddl.energy;
  const double fringe = kernel_fringe_m();
  const double taper = ddl.end_taper_m > 0.0 ? ddl.end_taper_m : 0.5 * t;
  const double cos_off = ddl.inclination_cos_off, cos_span = ddl.inclination_cos_on - cos_off;
  const double reach = t + face_kernel.range_m();
  const Vec2 ca = p.position_m[a], ua = scene.axes[a];
  const Vec2 na(-ua.y(), ua.x());
  const double la = p.length_m[a], panel = la / panels;

  thread_local std::vector<KernelCandidate> sides[2];
  sides[0].clear();
  sides[1].clear();
  for (std::uint32_t e = adjacency_offset_[a]; e < adjacency_offset_[a + 1]; ++e) {
    const long b = adjacency_[e];
    const Vec2 cb = ca + minimum_image(p.position_m[b] - ca, cell.width_m, cell.height_m);
    const Vec2 ub = scene.axes[b];
    const double half = 0.5 * p.length_m[b], cos_ab = std::abs(ub.dot(ua));
    if (cos_ab <= cos_off) continue;  // too steep: its windows are zero
    const auto [d1, d2, s_lo, s_hi] = facing_span(ca, ua, na, la, cb, ub, half + fringe);
    if (s_lo > s_hi) continue;
    // Every ray meets b's axis at a distance lambda >= d_lo from a's; beyond reach / cos the
    // faces are farther apart than the kernel's range.
    const bool crosses = (d1 > 0) != (d2 > 0);
    const double d_lo = crosses ? 0.0 : std::min(std::abs(d1), std::abs(d2));
    if (d_lo * cos_ab >= reach) continue;
    for (int side = 0; side < 2; ++side) {
      if (side == 0 ? !(d1 < 0 || d2 < 0) : !(d1 > 0 || d2 > 0)) continue;
      const Vec2 m = (side == 0 ? -1.0 : 1.0) * na, r0 = cb - ca;
      const double det = cross(m, ub);
      sides[side].push_back({b, cb, ub, half, det, cross(r0, ub) / det, -cross(ua, ub) / det,
                             cross(r0, m) / det, -cross(ua, m) / det, s_lo, s_hi});
    }
  }

  double stiffness = 0.0, e_sum = 0.0;
  for (int side = 0; side < 2; ++side) {
    const auto& list = sides[side];
    if (list.empty()) continue;
    const double sg = side == 0 ? -1.0 : 1.0;
    const Vec2 m = sg * na;
    // The hits of the ray at s, nearest first, up to the first that shields fully.
    auto chain = [&](double s, KernelHit* hits, bool end_sample) {
      thread_local std::vector<KernelHit> met;
      met.clear();
      for (const auto& c : list) {
        if (s < c.s_lo || s > c.s_hi) continue;
        const double lambda = c.l0 + c.l1 * s, mu = c.m0 + c.m1 * s;
        if (!(lambda > 0.0) || std::abs(mu) >= c.half + fringe) continue;
        KernelHit h{&c, lambda, mu, 0, 0, 0, 0, 0, 0};
        const double sign_mu = mu > 0 ? 1.0 : -1.0, sign_det = c.det > 0 ? 1.0 : -1.0;
        const double zi = (std::abs(c.det) - cos_off) / cos_span;
        const double wi = smoothstep(zi), dwi = smoothstep_slope(zi) * sign_det / cos_span;
        const double zf = (c.half + fringe - std::abs(mu)) / (0.5 * fringe);
        h.w = smoothstep(zf) * wi;
        h.dw_dmu = -smoothstep_slope(zf) * sign_mu / (0.5 * fringe) * wi;
        h.dw_ddet = smoothstep(zf) * dwi;
        // The shield fades over the end taper inside b's end; for an end sample, over the
        // taper outside it (a platelet whose end is in line with the face end still hides
        // what lies behind it).
        const double te = std::min(taper, c.half);
        const double zs = (c.half + (end_sample ? te : 0.0) - std::abs(mu)) / te;
        h.sh = smoothstep(zs) * wi;
        h.dsh_dmu = -smoothstep_slope(zs) * sign_mu / te * wi;
        h.dsh_ddet = smoothstep(zs) * dwi;
        met.push_back(h);
      }
      std::sort(met.begin(), met.end(), [](const KernelHit& x, const KernelHit& y) {
        return x.lambda < y.lambda || (x.lambda == y.lambda && x.c->b < y.c->b);
      });
      // Nearest first, up to the first full shield: nothing shows through it.
      int n = 0;
      for (const KernelHit& h : met) {
        if (n == kMaxHits) break;
        hits[n++] = h;
        if (h.sh >= 1.0) break;
      }
      return n;
    };
    // A face sample (the face kernel) or, with end_sample, an end term (the end kernels of
    // the pair's mean length).
    auto sample = [&](double s, double w, bool end_sample) {
      KernelHit hits[kMaxHits];
      const int n = chain(s, hits, end_sample);
      if (n == 0) return;
      const Vec2 x = ca + s * ua + (0.5 * t) * m;  // the point on a's face
      PairKernel::Line line[kMaxHits];
      double nu[kMaxHits], tau[kMaxHits], side_b[kMaxHits], dist[kMaxHits];
      for (int k = 0; k < n; ++k) {
        const KernelCandidate& c = *hits[k].c;
        const Vec2 nb(-c.ub.y(), c.ub.x()), r = x - c.cb;
        nu[k] = r.dot(nb);
        tau[k] = r.dot(c.ub);
        side_b[k] = nu[k] >= 0.0 ? 1.0 : -1.0;
        dist[k] = side_b[k] * nu[k] - 0.5 * t;
        line[k] = end_sample
                      ? end_kernel->face_line(dist[k], -c.half - tau[k], c.half - tau[k],
                                              0.5 * la + c.half)
                      : face_kernel.face_line(dist[k], -c.half - tau[k], c.half - tau[k]);
      }
      // e = T_0, T_k = W_k K_k + (1 - S_k) T_{k+1}; P_k = prod_{j<k} (1 - S_j).
      double front[kMaxHits], tail[kMaxHits + 1];
      front[0] = 1.0;
      for (int k = 1; k < n; ++k) front[k] = front[k - 1] * (1.0 - hits[k - 1].sh);
      tail[n] = 0.0;
      for (int k = n - 1; k >= 0; --k)
        tail[k] = hits[k].w * line[k].value + (1.0 - hits[k].sh) * tail[k + 1];
      if (energy) e_sum += w * tail[0];
      for (int k = 0; k < n; ++k) {
        const KernelHit& hk = hits[k];
        const KernelCandidate& c = *hk.c;
        const long b = c.b;
        const double de_dw = w * front[k] * line[k].value, de_dsh = -w * front[k] * tail[k + 1];
        const double de_dk = w * front[k] * hk.w;
        if (de_dw == 0.0 && de_dsh == 0.0 && de_dk == 0.0) continue;
        // The windows: through mu and det of the hit (as the local gap's shares).
        const Vec2 nb(-c.ub.y(), c.ub.x());
        const double inv = 1.0 / c.det;
        const double cab = cross(ua, c.ub), cmn = cross(m, nb), rxu = cross(c.cb - ca, ua);
        const double cm = de_dw * hk.dw_dmu + de_dsh * hk.dsh_dmu;
        const double cd = de_dw * hk.dw_ddet + de_dsh * hk.dsh_ddet;
        Vec2 f = cm * inv * Vec2(m.y(), -m.x());  // on a: -de/dc_a = +de/dc_b
        double de_dta = inv * sg * (cab * cm * hk.mu - rxu * cm) - cd * sg * cab;
        double de_dtb = -inv * cmn * cm * hk.mu + cd * cmn;
        // The kernel: K(D, tau) with D = s_b (x - c_b).n_b - t/2 and tau = (x - c_b).u_b.
        const double dk_dtau = -(line[k].d_tau1 + line[k].d_tau2);
        const Vec2 grad_x = line[k].d_distance * side_b[k] * nb + dk_dtau * c.ub;  // dK/dx
        f -= de_dk * grad_x;
        de_dta += de_dk * grad_x.dot(s * na - sg * 0.5 * t * ua);  // dx/dtheta_a
        de_dtb += de_dk * (-line[k].d_distance * side_b[k] * tau[k] + dk_dtau * nu[k]);
        force[a] += f;
        force[b] -= f;
        torque[a] -= de_dta;
        torque[b] -= de_dtb;
        const Vec2 branch = c.cb - ca;
        vxx -= f.x() * branch.x();
        vyy -= f.y() * branch.y();
        vxy -= 0.5 * (f.x() * branch.y() + f.y() * branch.x());
        const double h = std::max(0.5 * dist[k], gap.floor_half_gap_m());
        if (h < gap.cutoff_half_gap_m()) {
          stiffness += 0.5 * std::abs(gap.at(h).dpressure_dh_pa_per_m) * w * front[k] * hk.w *
                       inv * inv;
        }
      }
    };
    for (int q = 0; q < panels; ++q) {
      for (int g = 0; g < 4; ++g) {
        sample(-0.5 * la + panel * (q + 0.5 + 0.5 * gauss::kNode4[g]),
               0.5 * 0.5 * panel * gauss::kWeight4[g], false);
      }
    }
    if (end_kernel) {
      sample(-0.5 * la, 0.5, true);
      sample(0.5 * la, 0.5, true);
    }
  }
  if (energy) *energy += e_sum;
  return 2.0 * stiffness / p.mass_kg_per_m[a];
}

}  // namespace claydem::dem
