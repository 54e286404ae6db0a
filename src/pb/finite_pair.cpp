#include "pb/finite_pair.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>

#include "pb/constants.hpp"
#include "core/error.hpp"

namespace claydem::pb {
namespace {

double dot(const Point2& a, const Point2& b) { return a.x * b.x + a.y * b.y; }
Point2 sub(const Point2& a, const Point2& b) { return {a.x - b.x, a.y - b.y}; }
double norm(const Point2& a) { return std::hypot(a.x, a.y); }

// g(phi) = sum_i w_i (exp(-z_i phi) - 1 + z_i phi) and its first two derivatives (eq. F1).
struct Bulk {
  const ReducedProblem& r;
  double g(double phi) const {
    double s = 0.0;
    for (size_t i = 0; i < r.valence.size(); ++i) s += r.weight[i] * expm1_minus_x(-r.valence[i] * phi);
    return s;
  }
  double dg(double phi) const {
    double s = 0.0;
    for (size_t i = 0; i < r.valence.size(); ++i)
      s -= r.weight[i] * r.valence[i] * std::expm1(-r.valence[i] * phi);
    return s;
  }
  double d2g(double phi) const {
    double s = 0.0;
    for (size_t i = 0; i < r.valence.size(); ++i)
      s += r.weight[i] * r.valence[i] * r.valence[i] * std::exp(-r.valence[i] * phi);
    return s;
  }
};

// Separating-axis test of two rectangles (true when their interiors are disjoint).
bool separated(const Rect& a, const Rect& b) {
  const Rect* r[2] = {&a, &b};
  for (const Rect* owner : r) {
    const Point2 axes[2] = {{owner->ux, owner->uy}, {-owner->uy, owner->ux}};
    for (const auto& ax : axes) {
      double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
      for (int k = 0; k < 2; ++k) {
        for (int c = 0; c < 4; ++c) {
          const double v = dot(r[k]->corner(c), ax);
          lo[k] = std::min(lo[k], v);
          hi[k] = std::max(hi[k], v);
        }
      }
      if (hi[0] <= lo[1] || hi[1] <= lo[0]) return true;
    }
  }
  return false;
}

double segment_point_distance(const Point2& a, const Point2& b, const Point2& p) {
  const Point2 ab = sub(b, a), ap = sub(p, a);
  const double t = std::clamp(dot(ap, ab) / dot(ab, ab), 0.0, 1.0);
  return norm({ap.x - t * ab.x, ap.y - t * ab.y});
}

// Surface-to-surface distance of two disjoint rectangles: a vertex of one to an edge of the
// other.
double rect_gap(const Rect& a, const Rect& b) {
  double d = HUGE_VAL;
  for (int s = 0; s < 2; ++s) {
    const Rect& p = s ? b : a;
    const Rect& q = s ? a : b;
    for (int c = 0; c < 4; ++c) {
      for (int e = 0; e < 4; ++e)
        d = std::min(d, segment_point_distance(q.corner(e), q.corner((e + 1) % 4), p.corner(c)));
    }
  }
  return d;
}

double quintic_step(double z) {
  if (z <= 0.0) return 0.0;
  if (z >= 1.0) return 1.0;
  return z * z * z * (10.0 - 15.0 * z + 6.0 * z * z);
}

// Accepted mesh points, hashed by size level so that a query looks at three levels only
// (the sizing function is Lipschitz with the grading, so neighbours have nearly equal sizes).
class SpacingFilter {
 public:
  explicit SpacingFilter(double smallest) : s0_(smallest) {}
  int level(double s) const {
    return std::clamp(static_cast<int>(std::floor(std::log2(s / s0_))), 0, 40);
  }
  bool clear(const std::vector<Point2>& pts, const Point2& p, double radius, int lev) const {
    for (int l = std::max(0, lev - 1); l <= lev + 1 && l < static_cast<int>(grids_.size()); ++l) {
      const double cell = cell_size(l);
      const long r = static_cast<long>(std::ceil(radius / cell));
      const long ix = static_cast<long>(std::floor(p.x / cell)),
                 iy = static_cast<long>(std::floor(p.y / cell));
      for (long dx = -r; dx <= r; ++dx) {
        for (long dy = -r; dy <= r; ++dy) {
          const auto it = grids_[l].find(key(ix + dx, iy + dy));
          if (it == grids_[l].end()) continue;
          for (int q : it->second) {
            if (norm(sub(pts[q], p)) < radius) return false;
          }
        }
      }
    }
    return true;
  }
  void add(const std::vector<Point2>& pts, int index, int lev) {
    if (static_cast<int>(grids_.size()) <= lev + 1) grids_.resize(lev + 2);
    const double cell = cell_size(lev);
    grids_[lev][key(static_cast<long>(std::floor(pts[index].x / cell)),
                    static_cast<long>(std::floor(pts[index].y / cell)))]
        .push_back(index);
  }

 private:
  double cell_size(int lev) const { return s0_ * std::ldexp(1.0, lev); }
  static std::uint64_t key(long x, long y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
           static_cast<std::uint32_t>(y);
  }
  double s0_;
  std::vector<std::unordered_map<std::uint64_t, std::vector<int>>> grids_;
};

// The point on the boundary of `r` offset outward by d, at arclength sigma from the start of
// the lower face (clockwise about the rectangle would be the other way; this runs anticlockwise).
Point2 offset_point(const Rect& r, double d, double sigma) {
  const double l = r.half_length, t = r.half_thickness;
  const double arc = 0.5 * constants::pi * d;
  double a = 0.0, b = 0.0;  // local coordinates
  auto corner_arc = [&](double cx, double cy, double start_angle, double s) {
    const double ang = start_angle + (d > 0.0 ? s / d : 0.0);
    a = cx + d * std::cos(ang);
    b = cy + d * std::sin(ang);
  };
  const double len[8] = {2 * l, arc, 2 * t, arc, 2 * l, arc, 2 * t, arc};
  int k = 0;
  while (k < 7 && sigma > len[k]) sigma -= len[k++];
  switch (k) {
    case 0: a = -l + sigma, b = -t - d; break;
    case 1: corner_arc(l, -t, -0.5 * constants::pi, sigma); break;
    case 2: a = l + d, b = -t + sigma; break;
    case 3: corner_arc(l, t, 0.0, sigma); break;
    case 4: a = l - sigma, b = t + d; break;
    case 5: corner_arc(-l, t, 0.5 * constants::pi, sigma); break;
    case 6: a = -l - d, b = t - sigma; break;
    default: corner_arc(-l, -t, constants::pi, sigma); break;
  }
  return {r.c.x + a * r.ux - b * r.uy, r.c.y + a * r.uy + b * r.ux};
}

}  // namespace

double Rect::distance(const Point2& p) const {
  const double dx = p.x - c.x, dy = p.y - c.y;
  const double a = std::abs(dx * ux + dy * uy) - half_length;
  const double b = std::abs(-dx * uy + dy * ux) - half_thickness;
  return std::hypot(std::max(a, 0.0), std::max(b, 0.0));
}

bool Rect::contains(const Point2& p) const {
  const double dx = p.x - c.x, dy = p.y - c.y;
  return std::abs(dx * ux + dy * uy) < half_length && std::abs(-dx * uy + dy * ux) < half_thickness;
}

Point2 Rect::corner(int k) const {
  const double a = (k == 1 || k == 2) ? half_length : -half_length;
  const double b = (k >= 2) ? half_thickness : -half_thickness;
  return {c.x + a * ux - b * uy, c.y + a * uy + b * ux};
}

std::vector<Placement> placements(const PairGeometry& g, const std::vector<Placement>& more) {
  std::vector<Placement> placed{{0.0, 0.0, 0.0}, {g.offset_m, g.center_distance_m, g.angle_rad}};
  placed.insert(placed.end(), more.begin(), more.end());
  return placed;
}

double FinitePairProblem::nearest_distance(const Point2& p, int skip) const {
  double d = HUGE_VAL;
  for (size_t i = 0; i < rects_.size(); ++i) {
    if (static_cast<int>(i) != skip) d = std::min(d, rects_[i].distance(p));
  }
  return d;
}

FinitePairProblem::FinitePairProblem(const Fluid& fluid, const Surface& surface,
                                     const PairGeometry& g, const std::vector<Placement>& more) {
  validate(fluid);
  validate(surface);
  if (surface.stern.active()) {
    throw InputError(
        "the 2D pair solve models no Stern layer or adsorption: leave them out (Gouy-Chapman "
        "surfaces)");
  }
  if (!(g.length_m > 0.0) || !(g.thickness_m > 0.0) || !std::isfinite(g.length_m) ||
      !std::isfinite(g.thickness_m)) {
    throw InputError(fmt::format("platelet length {} m and thickness {} m must be positive",
                                 g.length_m, g.thickness_m));
  }
  if (!std::isfinite(g.offset_m) || !std::isfinite(g.center_distance_m) ||
      !std::isfinite(g.angle_rad)) {
    throw InputError("offset, center distance and angle must be finite");
  }
  for (const Placement& m : more) {
    if (!std::isfinite(m.x_m) || !std::isfinite(m.y_m) || !std::isfinite(m.angle_rad)) {
      throw InputError("the further platelets' positions and angles must be finite");
    }
  }
  reduced_ = reduce(fluid, surface);
  kappa_per_m_ = fluid.debye_kappa_per_m();
  thermal_voltage_v_ = fluid.thermal_energy_j() / constants::elementary_charge_c;
  energy_scale_ = fluid.permittivity_f_per_m() * thermal_voltage_v_ * thermal_voltage_v_;
  surface_value_ = reduced_.kind == BoundaryKind::constant_charge
                       ? reduced_.sign * reduced_.surface_value
                       : reduced_.surface_value;
  const double k = kappa_per_m_;
  const std::vector<Placement> placed = placements(g, more);
  rects_.resize(placed.size());
  for (size_t i = 0; i < placed.size(); ++i) {
    Rect& r = rects_[i];
    r.half_length = 0.5 * g.length_m * k;
    r.half_thickness = 0.5 * g.thickness_m * k;
    if (i > 0) {
      r.c = {placed[i].x_m * k, placed[i].y_m * k};
      r.ux = std::cos(placed[i].angle_rad);
      r.uy = std::sin(placed[i].angle_rad);
    }
  }
  const double length_debye = g.length_m * k;
  if (length_debye > 200.0 || g.thickness_m * k > 50.0) {
    throw InputError(fmt::format(
        "platelets of {:.4g} x {:.4g} Debye lengths: the 2D solve covers lengths up to 200 and "
        "thicknesses up to 50 Debye lengths",
        length_debye, g.thickness_m * k));
  }
  if (!separated(rects_[0], rects_[1])) {
    throw InputError(fmt::format(
        "the platelets overlap (offset {:.6g} nm, center distance {:.6g} nm, angle {:.6g} deg, "
        "thickness {:.6g} nm)",
        g.offset_m * 1e9, g.center_distance_m * 1e9, g.angle_rad * 180.0 / constants::pi,
        g.thickness_m * 1e9));
  }
  min_gap_ = rect_gap(rects_[0], rects_[1]);
  for (size_t i = 2; i < rects_.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (!separated(rects_[i], rects_[j])) {
        throw InputError(fmt::format("platelet {} (centre {:.6g}, {:.6g} nm) overlaps platelet {}",
                                     char('A' + i), placed[i].x_m * 1e9, placed[i].y_m * 1e9,
                                     char('A' + j)));
      }
      min_gap_ = std::min(min_gap_, rect_gap(rects_[i], rects_[j]));
    }
  }
  if (min_gap_ * 0.5 / k < min_supported_half_gap_m()) {
    throw InputError(fmt::format(
        "the platelets come within {:.4g} nm of each other; the 2D solve needs a gap of at "
        "least {:.4g} nm (twice the 1D module's smallest half-gap)",
        min_gap_ / k * 1e9, 2e9 * min_supported_half_gap_m()));
  }
}

FinitePairField FinitePairProblem::solve(const PairMeshOptions& o) const {
  const Bulk bulk{reduced_};
  // Element sizes (docs/pb.md, "The mesh"): s0 at the faces resolves the Gouy-Chapman length
  // (1 / surface field) and the narrowest gap; s(x) = min(s_far, s0 + grading d(x)).
  const double surface_field = reduced_.kind == BoundaryKind::constant_charge
                                   ? std::abs(surface_value_)
                                   : std::sqrt(2.0 * bulk.g(surface_value_));
  const double r = o.refinement;
  const double s0 =
      r * std::min({o.surface_size_debye, 0.5 / std::max(1.0, surface_field), min_gap_ / 6.0});
  const double s_far = std::max(r * o.far_size_debye, 2.0 * s0);
  const double grading = r * o.grading;  // the whole size function scales with r
  auto size_at = [&](const Point2& p, double* dmin = nullptr) {
    const double d = nearest_distance(p);
    if (dmin) *dmin = d;
    return std::min(s_far, s0 + grading * d);
  };

  FinitePairField f;
  f.problem_ = this;
  std::vector<Point2>& pts = f.nodes_;
  std::vector<double> spacing;
  SpacingFilter filter(s0);
  auto accept = [&](const Point2& p, double s) {
    pts.push_back(p);
    spacing.push_back(s);
    filter.add(pts, static_cast<int>(pts.size()) - 1, filter.level(s));
    return static_cast<int>(pts.size()) - 1;
  };

  // The outer box, anticlockwise.
  double half = 0.0;
  Point2 mid{0.0, 0.0};  // the centres' mean
  for (const auto& rc : rects_) mid = {mid.x + rc.c.x, mid.y + rc.c.y};
  mid = {mid.x * (1.0 / rects_.size()), mid.y * (1.0 / rects_.size())};
  for (const auto& rc : rects_)
    half = std::max(half, norm(sub(rc.c, mid)) + rc.half_length + rc.half_thickness);
  half += o.margin_debye;
  const Point2 box[4] = {{mid.x - half, mid.y - half},
                         {mid.x + half, mid.y - half},
                         {mid.x + half, mid.y + half},
                         {mid.x - half, mid.y + half}};
  auto add_polyline = [&](const Point2* corners, const int* count, int platelet,
                          const bool* basal) {
    const int first = static_cast<int>(pts.size());
    for (int e = 0; e < 4; ++e) {
      const Point2 a = corners[e], b = corners[(e + 1) % 4];
      for (int j = 0; j < count[e]; ++j) {
        const double t = static_cast<double>(j) / count[e];
        const int idx = accept({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)},
                               platelet < 0 ? s_far : s0);
        const int next = (e == 3 && j == count[e] - 1) ? first : idx + 1;
        f.segments_.push_back({idx, next, platelet, basal[e]});
      }
    }
  };
  {
    const int n = static_cast<int>(std::ceil(2.0 * half / s_far));
    const int count[4] = {n, n, n, n};
    const bool basal[4] = {false, false, false, false};
    add_polyline(box, count, -1, basal);
  }
  // Each platelet clockwise (the fluid on the left): left end, upper face, right end, lower face.
  for (int i = 0; i < static_cast<int>(rects_.size()); ++i) {
    const Rect& rc = rects_[i];
    const Point2 c[4] = {rc.corner(0), rc.corner(3), rc.corner(2), rc.corner(1)};
    const int n_face = static_cast<int>(std::ceil(2.0 * rc.half_length / s0));
    const int n_end = std::max(2, static_cast<int>(std::ceil(2.0 * rc.half_thickness / s0)));
    const int count[4] = {n_end, n_face, n_end, n_face};
    const bool basal[4] = {false, true, false, true};
    add_polyline(c, count, i, basal);
  }
  const size_t boundary_nodes = pts.size();

  auto try_add = [&](const Point2& p) {
    double d = 0.0;
    const double s = size_at(p, &d);
    if (d < 0.7 * s) return;  // also inside a platelet
    if (std::abs(p.x - mid.x) > half - 0.5 * s_far || std::abs(p.y - mid.y) > half - 0.5 * s_far)
      return;
    const int lev = filter.level(s);
    if (!filter.clear(pts, p, 0.7 * s, lev)) return;
    accept(p, s);
  };
  // Layers offset from each face, in its own Voronoi region, staggered; then a hexagonal
  // lattice at s_far beyond them.
  double last_layer = 0.0;
  {
    std::vector<double> layer_d;
    for (double d = s0; s0 + grading * d < s_far && d < o.margin_debye - s_far;) {
      layer_d.push_back(d);
      d += 0.866 * (s0 + grading * d);
    }
    for (size_t k = 0; k < layer_d.size(); ++k) {
      const double d = layer_d[k], s = s0 + grading * d;
      for (int i = 0; i < static_cast<int>(rects_.size()); ++i) {
        const Rect& rc = rects_[i];
        const double perimeter =
            4.0 * (rc.half_length + rc.half_thickness) + 2.0 * constants::pi * d;
        const int n = static_cast<int>(std::ceil(perimeter / s));
        for (int j = 0; j < n; ++j) {
          const Point2 p = offset_point(rc, d, (j + 0.5 * (k % 2)) * perimeter / n);
          if (rc.distance(p) <= nearest_distance(p, i)) try_add(p);
        }
      }
      last_layer = d;
    }
  }
  {
    const double dy = 0.866 * s_far;
    const int ny = static_cast<int>(2.0 * half / dy), nx = static_cast<int>(2.0 * half / s_far);
    for (int j = 1; j < ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        const Point2 p{mid.x - half + (i + 0.5 * (j % 2)) * s_far, mid.y - half + j * dy};
        if (nearest_distance(p) > last_layer + 0.6 * s_far)
          try_add(p);
      }
    }
  }
  // A tiny deterministic jitter of the interior points breaks exact cocircularity.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (size_t i = boundary_nodes; i < pts.size(); ++i) {
    for (double* c : {&pts[i].x, &pts[i].y}) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      *c += 1e-4 * spacing[i] * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5);
    }
  }

  auto tris = delaunay(pts);
  f.tris_.reserve(tris.size());
  for (const auto& t : tris) {
    const Point2 g{(pts[t[0]].x + pts[t[1]].x + pts[t[2]].x) / 3.0,
                   (pts[t[0]].y + pts[t[1]].y + pts[t[2]].y) / 3.0};
    if (std::any_of(rects_.begin(), rects_.end(), [&](const Rect& rc) { return rc.contains(g); }))
      continue;
    if (!(orient(pts[t[0]], pts[t[1]], pts[t[2]]) > 0.0))
      throw SolverError("finite pair mesh: a degenerate triangle");
    f.tris_.push_back(t);
  }
  // Every boundary segment must be an edge, with the fluid on its left.
  {
    std::unordered_set<std::uint64_t> edges;
    edges.reserve(3 * f.tris_.size());
    auto key = [](int a, int b) {
      return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
    };
    for (const auto& t : f.tris_)
      for (int k = 0; k < 3; ++k) edges.insert(key(t[k], t[(k + 1) % 3]));
    for (const auto& s : f.segments_) {
      if (!edges.count(key(s.a, s.b))) {
        throw SolverError(fmt::format(
            "finite pair mesh: the boundary of {} is not recovered near ({:.6g}, {:.6g}) "
            "Debye lengths",
            s.platelet < 0 ? std::string("the box") : fmt::format("platelet {}", char('A' + s.platelet)),
            pts[s.a].x, pts[s.a].y));
      }
    }
  }
  f.dirichlet_.assign(pts.size(), 0);
  if (reduced_.kind == BoundaryKind::constant_potential) {
    for (const auto& s : f.segments_) {
      if (s.basal) f.dirichlet_[s.a] = f.dirichlet_[s.b] = 1;
    }
  }
  // The start: the isolated-plate Gouy-Chapman profile (1:1) at the distance to the nearer face.
  const double ys = reduced_.kind == BoundaryKind::constant_charge
                        ? 2.0 * std::asinh(0.5 * surface_value_)
                        : surface_value_;
  f.phi_.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const double d = nearest_distance(pts[i]);
    f.phi_[i] = f.dirichlet_[i] ? ys : 4.0 * std::atanh(std::tanh(0.25 * ys) * std::exp(-d));
  }
  f.newton();
  return f;
}

namespace {
struct Element {
  double area;
  double gx[3], gy[3];  // gradients of the barycentric coordinates
};
Element element(const std::vector<Point2>& p, const std::array<int, 3>& t) {
  const Point2 &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
  Element e;
  const double twice = orient(a, b, c);
  e.area = 0.5 * twice;
  e.gx[0] = (b.y - c.y) / twice, e.gy[0] = (c.x - b.x) / twice;
  e.gx[1] = (c.y - a.y) / twice, e.gy[1] = (a.x - c.x) / twice;
  e.gx[2] = (a.y - b.y) / twice, e.gy[2] = (b.x - a.x) / twice;
  return e;
}
// grad phi on a triangle (constant for P1).
Point2 gradient(const Element& e, const std::array<int, 3>& t, const std::vector<double>& phi) {
  Point2 g;
  for (int k = 0; k < 3; ++k) {
    g.x += phi[t[k]] * e.gx[k];
    g.y += phi[t[k]] * e.gy[k];
  }
  return g;
}
}  // namespace

double FinitePairField::energy() const {
  const Bulk bulk{problem_->reduced()};
  const double s = problem_->surface_value();
  const bool charge = problem_->reduced().kind == BoundaryKind::constant_charge;
  double j = 0.0;
  for (const auto& t : tris_) {
    const Element e = element(nodes_, t);
    const Point2 g = gradient(e, t, phi_);
    const double gsum = bulk.g(phi_[t[0]]) + bulk.g(phi_[t[1]]) + bulk.g(phi_[t[2]]);
    j += e.area * (0.5 * (g.x * g.x + g.y * g.y) + gsum / 3.0);
  }
  for (const auto& sg : segments_) {
    const double len = norm(sub(nodes_[sg.b], nodes_[sg.a]));
    const double a = phi_[sg.a], b = phi_[sg.b];
    if (sg.platelet < 0) j += len / 6.0 * (a * a + a * b + b * b);
    else if (sg.basal && charge) j -= s * len * 0.5 * (a + b);
  }
  return j;
}

void FinitePairField::newton() {
  const Bulk bulk{problem_->reduced()};
  const double s = problem_->surface_value();
  const bool charge = problem_->reduced().kind == BoundaryKind::constant_charge;
  const int n = static_cast<int>(nodes_.size());
  std::vector<int> row(n, -1);
  int free = 0;
  for (int i = 0; i < n; ++i)
    if (!dirichlet_[i]) row[i] = free++;
  // The quadratic part (stiffness and Robin) on every node, the lumped mass, the charge load.
  std::vector<Eigen::Triplet<double>> trip, trip_free;
  std::vector<double> mass(n, 0.0), load(n, 0.0);
  for (const auto& t : tris_) {
    const Element e = element(nodes_, t);
    for (int a = 0; a < 3; ++a) {
      mass[t[a]] += e.area / 3.0;
      for (int b = 0; b < 3; ++b) {
        const double k = e.area * (e.gx[a] * e.gx[b] + e.gy[a] * e.gy[b]);
        trip.emplace_back(t[a], t[b], k);
        if (row[t[a]] >= 0 && row[t[b]] >= 0) trip_free.emplace_back(row[t[a]], row[t[b]], k);
      }
    }
  }
  for (const auto& sg : segments_) {
    const double len = norm(sub(nodes_[sg.b], nodes_[sg.a]));
    if (sg.platelet < 0) {
      const int ab[2] = {sg.a, sg.b};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          const double k = len / 6.0 * (a == b ? 2.0 : 1.0);
          trip.emplace_back(ab[a], ab[b], k);
          if (row[ab[a]] >= 0 && row[ab[b]] >= 0) trip_free.emplace_back(row[ab[a]], row[ab[b]], k);
        }
    } else if (sg.basal && charge) {
      load[sg.a] += 0.5 * s * len;
      load[sg.b] += 0.5 * s * len;
    }
  }
  Eigen::SparseMatrix<double> quad(n, n), hess(free, free);
  quad.setFromTriplets(trip.begin(), trip.end());
  hess.setFromTriplets(trip_free.begin(), trip_free.end());
  const Eigen::SparseMatrix<double> quad_free = hess;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  ldlt.analyzePattern(hess);

  Eigen::Map<Eigen::VectorXd> phi(phi_.data(), n);
  auto objective = [&](const Eigen::VectorXd& x) {
    double j = 0.5 * x.dot(quad * x);
    for (int i = 0; i < n; ++i) j += mass[i] * bulk.g(x[i]) - load[i] * x[i];
    return j;
  };
  Eigen::VectorXd grad_free(free), step(n);
  double j_now = objective(phi);
  for (newton_iterations_ = 1; newton_iterations_ <= 100; ++newton_iterations_) {
    const Eigen::VectorXd qphi = quad * phi;
    hess = quad_free;
    for (int i = 0; i < n; ++i) {
      if (row[i] < 0) continue;
      grad_free[row[i]] = qphi[i] + mass[i] * bulk.dg(phi[i]) - load[i];
      hess.coeffRef(row[i], row[i]) += mass[i] * bulk.d2g(phi[i]);
    }
    ldlt.factorize(hess);
    if (ldlt.info() != Eigen::Success) throw SolverError("finite pair: the Newton matrix is singular");
    const Eigen::VectorXd d = ldlt.solve(-grad_free);
    step.setZero();
    for (int i = 0; i < n; ++i)
      if (row[i] >= 0) step[i] = d[row[i]];
    double amax = step.cwiseAbs().maxCoeff();
    // Cap a step at 2 kT/e, then backtrack to an Armijo decrease of the convex J.
    double alpha = amax > 2.0 ? 2.0 / amax : 1.0;
    const double slope = grad_free.dot(d);
    double j_new = objective(phi + alpha * step);
    for (int k = 0; k < 60 && !(j_new <= j_now + 1e-4 * alpha * slope); ++k) {
      alpha *= 0.5;
      j_new = objective(phi + alpha * step);
    }
    phi += alpha * step;
    j_now = j_new;
    if (alpha * amax < 1e-10 * std::max(1.0, phi.cwiseAbs().maxCoeff())) return;
  }
  throw SolverError("finite pair: Newton did not converge in 100 iterations");
}

double FinitePairField::shape_derivative(const std::vector<Point2>& theta) const {
  const Bulk bulk{problem_->reduced()};
  const double s = problem_->surface_value();
  const bool charge = problem_->reduced().kind == BoundaryKind::constant_charge;
  double dj = 0.0;
  // Per element (eq. F2): A [ (|g|^2/2) tr D - g.D g + tr D (1/3) sum_v g(phi_v) ], with
  // D = grad theta: minus the Maxwell stress contracted with grad theta, plus the osmotic part.
  for (const auto& t : tris_) {
    const Element e = element(nodes_, t);
    double px = 0.0, py = 0.0, gsum = 0.0, dxx = 0.0, dxy = 0.0, dyx = 0.0, dyy = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double v = phi_[t[k]];
      px += v * e.gx[k];
      py += v * e.gy[k];
      gsum += bulk.g(v);
      const Point2& th = theta[t[k]];
      dxx += th.x * e.gx[k], dxy += th.x * e.gy[k];
      dyx += th.y * e.gx[k], dyy += th.y * e.gy[k];
    }
    const double tr = dxx + dyy;
    const double gdg = px * (dxx * px + dxy * py) + py * (dyx * px + dyy * py);
    dj += e.area * (0.5 * (px * px + py * py) * tr - gdg + tr * gsum / 3.0);
  }
  for (const auto& sg : segments_) {
    const Point2 ab = sub(nodes_[sg.b], nodes_[sg.a]);
    const double len = norm(ab);
    const Point2 dth = sub(theta[sg.b], theta[sg.a]);
    const double dlen = dot(ab, dth) / len;
    const double a = phi_[sg.a], b = phi_[sg.b];
    if (sg.platelet < 0) dj += dlen / 6.0 * (a * a + a * b + b * b);
    else if (sg.basal && charge) dj -= s * dlen * 0.5 * (a + b);
  }
  return dj;
}

std::vector<Point2> FinitePairField::motion_field(int body, int component, int contour) const {
  // chi = 1 near `body`, 0 near the other platelet and at the box, and varies only in the
  // middle of the gap, where the stress is smooth, and in a shell rho..2 rho out (eq. F4).
  static constexpr double band[contours] = {0.25, 0.15, 0.35};
  static constexpr double reach[contours] = {1.0, 2.0, 3.0};
  const Rect& b = problem_->rects()[body];
  const double a = band[contour], rho = reach[contour];
  std::vector<Point2> theta(nodes_.size());
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const Point2& x = nodes_[i];
    const double db = b.distance(x), dof = problem_->nearest_distance(x, body);
    const double zeta = db / (db + dof);  // 0 on body, 1 on the other
    const double chi = (1.0 - quintic_step((zeta - a) / (1.0 - 2.0 * a))) *
                       (1.0 - quintic_step((db - rho) / rho));
    if (component == 0) theta[i] = {chi, 0.0};
    else if (component == 1) theta[i] = {0.0, chi};
    else theta[i] = {-chi * (x.y - b.c.y), chi * (x.x - b.c.x)};
  }
  return theta;
}

PairForces FinitePairField::forces(int body, int contour) const {
  // Force = +dJ_min/dX (eq. F3), in SI: eps (k_B T/e)^2 K per unit J and 1/K of motion.
  const double scale = problem_->energy_scale_j_per_m();
  PairForces f;
  f.fx_n_per_m = scale * problem_->kappa_per_m() * shape_derivative(motion_field(body, 0, contour));
  f.fy_n_per_m = scale * problem_->kappa_per_m() * shape_derivative(motion_field(body, 1, contour));
  f.torque_n = scale * shape_derivative(motion_field(body, 2, contour));
  return f;
}

void FinitePairField::move_nodes(const std::vector<Point2>& theta, double epsilon) {
  for (size_t i = 0; i < nodes_.size(); ++i) {
    nodes_[i].x += epsilon * theta[i].x;
    nodes_[i].y += epsilon * theta[i].y;
  }
  newton();
}

int FinitePairField::locate(const Point2& p) const {
  for (size_t k = 0; k < tris_.size(); ++k) {
    const auto& t = tris_[k];
    if (orient(nodes_[t[0]], nodes_[t[1]], p) >= 0.0 && orient(nodes_[t[1]], nodes_[t[2]], p) >= 0.0 &&
        orient(nodes_[t[2]], nodes_[t[0]], p) >= 0.0)
      return static_cast<int>(k);
  }
  return -1;
}

double FinitePairField::potential_at(const Point2& p) const {
  const int k = locate(p);
  if (k < 0) throw InputError(fmt::format("({}, {}) is not in the fluid", p.x, p.y));
  const auto& t = tris_[k];
  const double twice = orient(nodes_[t[0]], nodes_[t[1]], nodes_[t[2]]);
  double v = 0.0;
  for (int i = 0; i < 3; ++i)
    v += phi_[t[i]] * orient(nodes_[t[(i + 1) % 3]], nodes_[t[(i + 2) % 3]], p) / twice;
  return v;
}

double FinitePairField::normal_stress_yy_at(const Point2& p) const {
  const int k = locate(p);
  if (k < 0) throw InputError(fmt::format("({}, {}) is not in the fluid", p.x, p.y));
  // The gradient averaged over the triangles that share a node with the one holding p, by
  // area: second order on a smooth mesh, where the element's own is first order.
  const auto& t = tris_[k];
  double px = 0.0, py = 0.0, area = 0.0;
  for (const auto& u : tris_) {
    if (std::find_first_of(u.begin(), u.end(), t.begin(), t.end()) == u.end()) continue;
    const Element e = element(nodes_, u);
    const Point2 g = gradient(e, u, phi_);
    px += e.area * g.x;
    py += e.area * g.y;
    area += e.area;
  }
  px /= area, py /= area;
  return Bulk{problem_->reduced()}.g(potential_at(p)) + 0.5 * (px * px - py * py);
}

PairSolution solve_pair(const FinitePairProblem& problem, const PairSolveOptions& options) {
  PairSolution out;
  const double half_length_m = problem.rects()[0].half_length / problem.kappa_per_m();
  auto magnitude = [&](const PairForces& f) {
    return std::sqrt(f.fx_n_per_m * f.fx_n_per_m + f.fy_n_per_m * f.fy_n_per_m +
                     std::pow(f.torque_n / half_length_m, 2));
  };
  auto distance = [&](const PairForces& a, const PairForces& b) {
    return magnitude({a.fx_n_per_m - b.fx_n_per_m, a.fy_n_per_m - b.fy_n_per_m,
                      a.torque_n - b.torque_n});
  };
  const int bodies = static_cast<int>(problem.rects().size());
  std::vector<PairForces> previous;
  for (int level = 0; level < options.max_levels; ++level) {
    PairMeshOptions mesh = options.mesh;
    mesh.refinement *= std::pow(0.5, 0.5 * level);
    const FinitePairField field = problem.solve(mesh);
    std::vector<PairForces> on(bodies);
    for (int k = 0; k < bodies; ++k) on[k] = field.forces(k, 0);
    // Judged: every platelet but A (for a pair, B alone), over the largest |F| among them.
    double scale = 1e-300;
    for (int k = 1; k < bodies; ++k) scale = std::max(scale, magnitude(on[k]));
    double spread = 0.0, moved = 0.0;
    for (int k = 1; k < bodies; ++k) {
      for (int c = 1; c < FinitePairField::contours; ++c)
        spread = std::max(spread, distance(field.forces(k, c), on[k]) / scale);
      if (level > 0) moved = std::max(moved, distance(on[k], previous[k]) / scale);
    }
    out.on = on;
    out.on_b = on[1];
    out.on_a = on[0];
    out.levels = level + 1;
    out.nodes = static_cast<int>(field.nodes().size());
    out.triangles = static_cast<int>(field.triangles().size());
    out.newton_iterations = field.newton_iterations();
    out.contour_error = spread;
    out.mesh_error = level > 0 ? moved : HUGE_VAL;
    out.error_estimate = std::max(out.mesh_error, out.contour_error);
    const Point2 m{0.5 * problem.rects()[1].c.x, 0.5 * problem.rects()[1].c.y};
    out.midpoint_potential_v = std::all_of(problem.rects().begin(), problem.rects().end(),
                                           [&](const Rect& rc) { return rc.distance(m) > 0.0; })
                                   ? field.potential_at(m) * problem.thermal_voltage_v()
                                   : 0.0;
    previous = on;
    if (level > 0 && out.error_estimate <= options.tolerance) {
      out.converged = true;
      break;
    }
  }
  return out;
}

}  // namespace claydem::pb
