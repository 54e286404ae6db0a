// The pair-kernel model of the double layer (DoubleLayer::Pair::kernel; docs/dem.md, "Pair
// kernel"). At each sample point a of a source's face (half weight: the other face samples the
// same pair; fixed panels of 4 Gauss points, or the pieces rule below) the ray along the face
// normal finds the platelets it meets, nearest first. Each hit b adds W_b K(a; b), K the
// kernel's line integral over b's facing face, and shields those behind it by S_b:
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
  double body_lo = 0.0, body_hi = 0.0;  // where the ray meets b itself (|mu| < half)
};

struct KernelHit {
  const KernelCandidate* c;
  double lambda, mu;
  double w, dw_dmu, dw_ddet;     // energy window
  double sh, dsh_dmu, dsh_ddet;  // shield
};

// A cut of the pieces rule along a's face (evaluate_kernel).
struct Cut {
  double s;
  int kind;  // 0: a's end (fixed on a), 1: tau, 2: mu, 3: lambda, 4: lambda - lambda of
             // `minus`, 5: nu
  const KernelCandidate* of;  // the candidate whose line sets it
  const KernelCandidate* minus = nullptr;
};

constexpr int kMaxHits = 8;

// The pieces rule's nodes on [0, 1]: phi(xi) = xi^2 / (xi^2 + (1 - xi)^2) at the n-point
// Gauss-Legendre nodes, and the weights times phi'(xi), so that the nodes crowd both ends.
struct GradedRule {
  std::vector<double> phi, weight;
};
const GradedRule& graded_rule(int n) {
  thread_local GradedRule rule;
  if (static_cast<int>(rule.phi.size()) != n) {
    const gauss::Rule g = gauss::legendre(n);
    rule.phi.resize(n);
    rule.weight.resize(n);
    for (int i = 0; i < n; ++i) {
      const double xi = 0.5 * (g.node[i] + 1.0), a = xi * xi, b = (1.0 - xi) * (1.0 - xi);
      rule.phi[i] = a / (a + b);
      rule.weight[i] = 0.5 * g.weight[i] * 2.0 * xi * (1.0 - xi) / ((a + b) * (a + b));
    }
  }
  return rule;
}

}  // namespace

double DoubleLayerField::evaluate_kernel(const DoubleLayerScene& scene, long a, int panels,
                                         DoubleLayer::Quadrature quadrature,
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
      KernelCandidate c{b, cb, ub, half, det, cross(r0, ub) / det, -cross(ua, ub) / det,
                        cross(r0, m) / det, -cross(ua, m) / det, s_lo, s_hi};
      const double b1 = (-half - c.m0) / c.m1, b2 = (half - c.m0) / c.m1;
      c.body_lo = std::min(b1, b2);
      c.body_hi = std::max(b1, b2);
      sides[side].push_back(c);
    }
  }

  const GradedRule& graded = graded_rule(panels);  // with pieces: points per piece
  double stiffness = 0.0, e_sum = 0.0;
  for (int side = 0; side < 2; ++side) {
    const auto& list = sides[side];
    if (list.empty()) continue;
    const double sg = side == 0 ? -1.0 : 1.0;
    const Vec2 m = sg * na;
    // The hits of the ray at s, nearest first, up to the first that shields fully.
    // With `only`, the candidates met are that one and those in `shields` (the only ones
    // that can stand in front of it along its stretch).
    // (Per-thread scratch, looked up once.)
    thread_local std::vector<const KernelCandidate*> shields_storage;
    thread_local std::vector<KernelHit> met_storage;
    thread_local std::vector<Cut> cuts_storage;
    std::vector<const KernelCandidate*>& shields = shields_storage;
    std::vector<KernelHit>& met = met_storage;
    std::vector<Cut>& cuts = cuts_storage;
    thread_local std::vector<std::pair<double, double>> hidden_storage;
    std::vector<std::pair<double, double>>& hidden = hidden_storage;
    // The hit of c by the ray at s: its windows and shield (false where the ray misses it).
    auto meet = [&](const KernelCandidate& c, double s, bool end_sample, KernelHit& h) {
      if (s < c.s_lo || s > c.s_hi) return false;
      const double lambda = c.l0 + c.l1 * s, mu = c.m0 + c.m1 * s;
      if (!(lambda > 0.0) || std::abs(mu) >= c.half + fringe) return false;
      h = KernelHit{&c, lambda, mu, 0, 0, 0, 0, 0, 0};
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
      return true;
    };
    auto nearer = [](const KernelHit& x, const KernelHit& y) {
      return x.lambda < y.lambda || (x.lambda == y.lambda && x.c->b < y.c->b);
    };
    // The hits of the ray at s, nearest first, up to the first that shields fully. With
    // `only`, that hit last and those in front of it from `shields` (the only candidates that
    // can stand in front of it along its stretch); none where it is hidden or missed.
    auto chain = [&](double s, KernelHit* hits, bool end_sample, const KernelCandidate* only) {
      met.clear();
      KernelHit own;
      if (only) {
        if (!meet(*only, s, end_sample, own)) return 0;
        for (const KernelCandidate* c : shields) {
          KernelHit h;
          if (meet(*c, s, end_sample, h) && nearer(h, own) && h.sh > 0.0) met.push_back(h);
        }
      } else {
        for (const KernelCandidate& c : list) {
          KernelHit h;
          if (meet(c, s, end_sample, h)) met.push_back(h);
        }
      }
      std::sort(met.begin(), met.end(), nearer);
      // Nearest first, up to the first full shield: nothing shows through it.
      int n = 0;
      for (const KernelHit& h : met) {
        if (n == kMaxHits - (only ? 1 : 0)) break;
        hits[n++] = h;
        if (h.sh >= 1.0) return only ? 0 : n;
      }
      if (only) hits[n++] = own;
      return n;
    };
    // A face sample (the face kernel) or, with end_sample, an end term (the end kernels of
    // the pair's mean length); with `only`, that hit's term alone (those in front of it
    // shield it). Returns the weighted energy and the force on a.
    struct Sampled {
      double e = 0.0;
      Vec2 fa = Vec2::Zero();
    };
    auto sample = [&](double s, double w, bool end_sample, const KernelCandidate* only) {
      Sampled out;
      KernelHit hits[kMaxHits];
      const int n = chain(s, hits, end_sample, only);
      if (n == 0) return out;
      // The point on a's face; an end term's is the middle of a's end face, on its axis (the
      // counter-ions spill around the whole end, and both faces' rays start there).
      const double lift = end_sample ? 0.0 : 0.5 * t;
      const Vec2 x = ca + s * ua + lift * m;
      PairKernel::Line line[kMaxHits];
      double nu[kMaxHits], tau[kMaxHits], side_b[kMaxHits], dist[kMaxHits];
      for (int k = 0; k < n; ++k) {
        const KernelCandidate& c = *hits[k].c;
        const Vec2 nb(-c.ub.y(), c.ub.x()), r = x - c.cb;
        nu[k] = r.dot(nb);
        tau[k] = r.dot(c.ub);
        side_b[k] = nu[k] >= 0.0 ? 1.0 : -1.0;
        dist[k] = side_b[k] * nu[k] - 0.5 * t;
        if (only && &c != only) {  // it only shields
          line[k] = {};
          continue;
        }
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
      out.e = w * tail[0];
      if (energy) e_sum += out.e;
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
        de_dta += de_dk * grad_x.dot(s * na - sg * lift * ua);  // dx/dtheta_a
        de_dtb += de_dk * (-line[k].d_distance * side_b[k] * tau[k] + dk_dtau * nu[k]);
        out.fa += f;
        force[a] += f;
        force[b] -= f;
        torque[a] -= de_dta;
        torque[b] -= de_dtb;
        const Vec2 branch = c.cb - ca;
        vxx -= f.x() * branch.x();
        vyy -= f.y() * branch.y();
        vxy -= 0.5 * (f.x() * branch.y() + f.y() * branch.x());
        const double h = std::max(0.5 * dist[k], gap.floor_half_gap_m());
        if ((!only || &c == only) && h < gap.cutoff_half_gap_m()) {
          stiffness += 0.5 * std::abs(gap.at(h).dpressure_dh_pa_per_m) * w * front[k] * hk.w *
                       inv * inv;
        }
      }
      return out;
    };
    // The pieces rule (docs/dem.md, "Pair kernel"): each hit's term alone, along the stretch
    // of a's face where the ray meets it (lambda > 0, |mu| < half + fringe), cut where its
    // integrand turns or steps: where the foot of the point on b's axis passes b's ends (tau
    // = +-half: there the line integral turns over a length of about the gap), where the
    // window starts to fade (|mu| = half + fringe / 2), where the face crosses b's line or
    // faces (nu = 0, +-t/2), and at the shields of the platelets in front of b. Each piece
    // [s1, s2] takes the graded rule s = s1 + (s2 - s1) phi(xi), phi = xi^2 / (xi^2 + (1 -
    // xi)^2), Gauss-Legendre in xi. Its nodes move with the cuts, and the cuts' motion enters
    // the forces (dE/ds1 and dE/ds2 times each cut's gradient), so they stay the exact
    // gradient of the sum.
    // The gradient of the candidate's tau (1), mu (2), lambda (3) or nu (5) at s: d/ds,
    // d/dc_a (d/dc_b is its negative), d/dtheta_a and d/dtheta_b.
    struct Gradient {
      double gs, gta, gtb;
      Vec2 gca;
    };
    auto gradient = [&](int kind, const KernelCandidate& c, double s) {
      const double lambda = c.l0 + c.l1 * s, mu = c.m0 + c.m1 * s;
      const Vec2 nb(-c.ub.y(), c.ub.x());
      if (kind == 1) {  // tau = (c_a + s u_a + t/2 m - c_b).u_b
        const Vec2 x = ca + s * ua + (0.5 * t) * m;
        return Gradient{ua.dot(c.ub), (s * na - (0.5 * t * sg) * ua).dot(c.ub),
                        (x - c.cb).dot(nb), c.ub};
      }
      if (kind == 5) {  // nu = (c_a + s u_a + t/2 m - c_b).n_b
        const Vec2 x = ca + s * ua + (0.5 * t) * m;
        return Gradient{ua.dot(nb), (s * na - (0.5 * t * sg) * ua).dot(nb), -(x - c.cb).dot(c.ub),
                        nb};
      }
      if (kind == 2) {  // mu, from c_a + s u_a + lambda m = c_b + mu u_b
        const double den = cross(c.ub, m);
        return Gradient{cross(ua, m) / den, -lambda / den, -mu * cross(nb, m) / den,
                        Vec2(m.y(), -m.x()) / den};
      }
      // lambda, from the same
      return Gradient{-cross(ua, c.ub) / c.det,
                      (lambda * sg * cross(ua, c.ub) - s * cross(na, c.ub)) / c.det, -mu / c.det,
                      -Vec2(c.ub.y(), -c.ub.x()) / c.det};
    };
    // A cut at g(s*) = const moves by ds*/dq = -dg/dq / (dg/ds): its share dE/ds* of the
    // energy's slope goes to a and the candidates that set it.
    auto route = [&](const Cut& cut, double de_ds) {
      if (cut.kind == 0 || de_ds == 0.0) return;
      const Gradient g = gradient(cut.kind == 4 ? 3 : cut.kind, *cut.of, cut.s);
      Gradient h{0.0, 0.0, 0.0, Vec2::Zero()};
      if (cut.minus) h = gradient(3, *cut.minus, cut.s);
      const double k = de_ds / (g.gs - h.gs);
      torque[a] += k * (g.gta - h.gta);
      auto pull = [&](const KernelCandidate& c, const Gradient& gc, double sign) {
        const Vec2 f = sign * k * gc.gca;  // on a: -dE/dc_a, from c's share
        force[a] += f;
        force[c.b] -= f;
        torque[c.b] += sign * k * gc.gtb;
        const Vec2 branch = c.cb - ca;
        vxx -= f.x() * branch.x();
        vyy -= f.y() * branch.y();
        vxy -= 0.5 * (f.x() * branch.y() + f.y() * branch.x());
      };
      pull(*cut.of, g, 1.0);
      if (cut.minus) pull(*cut.minus, h, -1.0);
    };
    auto integrate_pieces = [&](const KernelCandidate& c) {
      cuts.clear();
      Cut lo{-0.5 * la, 0, &c}, hi{0.5 * la, 0, &c};
      const double edge = c.half + fringe;
      const double s1 = (-edge - c.m0) / c.m1, s2 = (edge - c.m0) / c.m1;
      if (std::min(s1, s2) > lo.s) lo = {std::min(s1, s2), 2, &c};
      if (std::max(s1, s2) < hi.s) hi = {std::max(s1, s2), 2, &c};
      if (c.l1 == 0.0) {
        if (!(c.l0 > 0.0)) return;
      } else {
        const double s0 = -c.l0 / c.l1;
        if (c.l1 > 0.0 && s0 > lo.s) lo = {s0, 3, &c};
        if (c.l1 < 0.0 && s0 < hi.s) hi = {s0, 3, &c};
      }
      if (!(lo.s < hi.s)) return;
      cuts.push_back(lo);
      const double tau0 = (ca + (0.5 * t) * m - c.cb).dot(c.ub), slope = ua.dot(c.ub);
      auto add = [&](double s, int kind, const KernelCandidate& of) {
        if (s > lo.s && s < hi.s) cuts.push_back({s, kind, &of});
      };
      for (double end : {-c.half, c.half}) add((end - tau0) / slope, 1, c);
      // Where the face crosses b's line or its faces (beside b's end, in the fringe), the
      // distance to b's face turns over (and the weight D^m has an infinite slope at D = 0).
      const Vec2 nb(-c.ub.y(), c.ub.x());
      const double nu0 = (ca + (0.5 * t) * m - c.cb).dot(nb), nu_slope = ua.dot(nb);
      if (nu_slope != 0.0) {
        for (double nu : {-0.5 * t, 0.0, 0.5 * t}) add((nu - nu0) / nu_slope, 5, c);
      }
      for (double mu : {-c.half - 0.5 * fringe, c.half + 0.5 * fringe}) {
        add((mu - c.m0) / c.m1, 2, c);
      }
      // The shields of the others in front of c somewhere along its stretch: their ends and
      // the start of their end tapers (where the term steps over t / 2).
      // Where one of them shields fully (inside its tapers, fully on, in front throughout)
      // c adds nothing: `hidden`, merged; a stretch hidden whole is left out.
      shields.clear();
      hidden.clear();
      for (const KernelCandidate& j : list) {
        if (&j == &c) continue;
        const double from = std::max(lo.s, j.body_lo), to = std::min(hi.s, j.body_hi);
        if (!(from < to)) continue;
        const double te = std::min(taper, j.half);
        auto in_front = [&](double s) {
          const double lj = j.l0 + j.l1 * s;
          return lj > 0.0 && lj < c.l0 + c.l1 * s;
        };
        if (!in_front(from) && !in_front(to)) continue;
        if (std::abs(j.det) >= ddl.inclination_cos_on) {
          const double h1 = (te - j.half - j.m0) / j.m1, h2 = (j.half - te - j.m0) / j.m1;
          const double h_lo = std::max(lo.s, std::min(h1, h2));
          const double h_hi = std::min(hi.s, std::max(h1, h2));
          if (h_lo < h_hi && in_front(h_lo) && in_front(h_hi)) hidden.push_back({h_lo, h_hi});
        }
        shields.push_back(&j);
        for (double mu : {-j.half, te - j.half, j.half - te, j.half}) {
          add((mu - j.m0) / j.m1, 2, j);
        }
        // Where j's line crosses c's it passes from behind c to in front of it.
        if (j.l1 != c.l1) {
          const double sx = (c.l0 - j.l0) / (j.l1 - c.l1);
          if (sx > from && sx < to) cuts.push_back({sx, 4, &j, &c});
        }
      }
      std::sort(hidden.begin(), hidden.end());
      size_t merged = 0;
      for (const auto& h : hidden) {
        if (merged > 0 && h.first <= hidden[merged - 1].second) {
          hidden[merged - 1].second = std::max(hidden[merged - 1].second, h.second);
        } else {
          hidden[merged++] = h;
        }
      }
      hidden.resize(merged);
      if (merged == 1 && hidden[0].first <= lo.s && hidden[0].second >= hi.s) return;
      cuts.push_back(hi);
      std::sort(cuts.begin() + 1, cuts.end() - 1,
                [](const Cut& x, const Cut& y) { return x.s < y.s; });
      size_t next_hidden = 0;
      for (size_t i = 0; i + 1 < cuts.size(); ++i) {
        const double from = cuts[i].s, len = cuts[i + 1].s - from;
        if (!(len > 0.0)) continue;
        while (next_hidden < merged && hidden[next_hidden].second < cuts[i + 1].s) ++next_hidden;
        if (next_hidden < merged && hidden[next_hidden].first <= from &&
            hidden[next_hidden].second >= cuts[i + 1].s) {
          continue;  // hidden: its nodes would add nothing
        }
        double de_ds1 = 0.0, de_ds2 = 0.0;
        for (size_t g = 0; g < graded.phi.size(); ++g) {
          const double phi = graded.phi[g];
          const Sampled r = sample(from + len * phi, 0.5 * len * graded.weight[g], false, &c);
          const double de_ds = -r.fa.dot(ua);  // e depends on c_a and s through c_a + s u_a
          de_ds1 += -r.e / len + de_ds * (1.0 - phi);
          de_ds2 += r.e / len + de_ds * phi;
        }
        route(cuts[i], de_ds1);
        route(cuts[i + 1], de_ds2);
      }
    };
    if (quadrature == DoubleLayer::Quadrature::panels) {
      for (int q = 0; q < panels; ++q) {
        for (int g = 0; g < 4; ++g) {
          sample(-0.5 * la + panel * (q + 0.5 + 0.5 * gauss::kNode4[g]),
                 0.5 * 0.5 * panel * gauss::kWeight4[g], false, nullptr);
        }
      }
    } else {
      for (const KernelCandidate& c : list) {
        integrate_pieces(c);
      }
    }
    if (end_kernel) {
      sample(-0.5 * la, 0.5, true, nullptr);
      sample(0.5 * la, 0.5, true, nullptr);
    }
  }
  if (energy) *energy += e_sum;
  return 2.0 * stiffness / p.mass_kg_per_m[a];
}

}  // namespace claydem::dem
