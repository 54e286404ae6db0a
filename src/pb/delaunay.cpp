#include "pb/delaunay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "core/error.hpp"

namespace claydem::pb {
namespace {

// Filtered predicates: double arithmetic with Shewchuk's error bounds, and where the sign is
// in doubt, 113-bit __float128 (exact for orient; for incircle far below any spacing we make).
__extension__ typedef __float128 Quad;

double orient_filtered(const Point2& a, const Point2& b, const Point2& c) {
  const double l = (b.x - a.x) * (c.y - a.y), r = (b.y - a.y) * (c.x - a.x);
  const double det = l - r;
  if (std::abs(det) > 3.3306690738754716e-16 * (std::abs(l) + std::abs(r))) return det;
  const Quad q = (Quad(b.x) - a.x) * (Quad(c.y) - a.y) - (Quad(b.y) - a.y) * (Quad(c.x) - a.x);
  return q > 0 ? 1.0 : q < 0 ? -1.0 : 0.0;
}

// Positive when d lies inside the circle through the anticlockwise a, b, c.
double incircle(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double adx = a.x - d.x, ady = a.y - d.y;
  const double bdx = b.x - d.x, bdy = b.y - d.y;
  const double cdx = c.x - d.x, cdy = c.y - d.y;
  const double alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy,
               clift = cdx * cdx + cdy * cdy;
  const double bc = bdx * cdy - cdx * bdy, ca = cdx * ady - adx * cdy, ab = adx * bdy - bdx * ady;
  const double det = alift * bc + blift * ca + clift * ab;
  const double permanent = alift * (std::abs(bdx * cdy) + std::abs(cdx * bdy)) +
                           blift * (std::abs(cdx * ady) + std::abs(adx * cdy)) +
                           clift * (std::abs(adx * bdy) + std::abs(bdx * ady));
  if (std::abs(det) > 1.1102230246251577e-15 * permanent) return det;
  const Quad qadx = Quad(a.x) - d.x, qady = Quad(a.y) - d.y;
  const Quad qbdx = Quad(b.x) - d.x, qbdy = Quad(b.y) - d.y;
  const Quad qcdx = Quad(c.x) - d.x, qcdy = Quad(c.y) - d.y;
  const Quad q = (qadx * qadx + qady * qady) * (qbdx * qcdy - qcdx * qbdy) +
                 (qbdx * qbdx + qbdy * qbdy) * (qcdx * qady - qadx * qcdy) +
                 (qcdx * qcdx + qcdy * qcdy) * (qadx * qbdy - qbdx * qady);
  return q > 0 ? 1.0 : q < 0 ? -1.0 : 0.0;
}

// Index of (x, y) in [0, 2^16)^2 along a Hilbert curve.
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y) {
  std::uint64_t d = 0;
  for (std::uint32_t s = 1u << 15; s > 0; s >>= 1) {
    const std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += static_cast<std::uint64_t>(s) * s * ((3 * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) {
        x = s - 1 - (x & (s - 1)) + (x & ~(s - 1));
        y = s - 1 - (y & (s - 1)) + (y & ~(s - 1));
        x &= 0xffff;
        y &= 0xffff;
      }
      std::swap(x, y);
    }
  }
  return d;
}

struct Triangle {
  int v[3];
  int nb[3];  // nb[i]: the neighbour across the edge opposite v[i]; -1 for none
};

class Builder {
 public:
  explicit Builder(const std::vector<Point2>& points) : p_(points) {
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (const auto& q : points) {
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
    }
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    const double m = std::max({x1 - x0, y1 - y0, 1e-300});
    super_ = static_cast<int>(p_.size());
    p_.push_back({cx - 4e4 * m, cy - 3e4 * m});
    p_.push_back({cx + 4e4 * m, cy - 3e4 * m});
    p_.push_back({cx, cy + 4e4 * m});
    tris_.push_back({{super_, super_ + 1, super_ + 2}, {-1, -1, -1}});
    mark_.push_back(0);
    box_ = {x0, y0, m};
  }

  void insert_all() {
    const int n = super_;
    std::vector<std::uint64_t> key(n);
    const double scale = 65535.0 / box_.m;
    for (int i = 0; i < n; ++i) {
      key[i] = hilbert_index(static_cast<std::uint32_t>((p_[i].x - box_.x0) * scale),
                             static_cast<std::uint32_t>((p_[i].y - box_.y0) * scale));
    }
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    for (int i : order) insert(i);
  }

  std::vector<std::array<int, 3>> result() const {
    std::vector<std::array<int, 3>> out;
    out.reserve(tris_.size());
    for (size_t t = 0; t < tris_.size(); ++t) {
      const auto& tr = tris_[t];
      if (dead(t) || tr.v[0] >= super_ || tr.v[1] >= super_ || tr.v[2] >= super_) continue;
      out.push_back({tr.v[0], tr.v[1], tr.v[2]});
    }
    return out;
  }

 private:
  bool dead(size_t t) const { return tris_[t].v[0] < 0; }

  int locate(const Point2& q) {
    int t = hint_;
    for (size_t steps = 0; steps < 4 * tris_.size() + 16; ++steps) {
      const auto& tr = tris_[t];
      int next = -1;
      for (int k = 0; k < 3; ++k) {
        const int i = (k + static_cast<int>(steps)) % 3;  // vary the first edge: no cycles
        if (orient_filtered(p_[tr.v[(i + 1) % 3]], p_[tr.v[(i + 2) % 3]], q) < 0.0) {
          next = tr.nb[i];
          break;
        }
      }
      if (next < 0) return t;
      t = next;
    }
    throw SolverError("delaunay: the point-location walk did not end");
  }

  bool in_circle(int t, const Point2& q) const {
    const auto& tr = tris_[t];
    return incircle(p_[tr.v[0]], p_[tr.v[1]], p_[tr.v[2]], q) > 0.0;
  }

  int new_triangle(const Triangle& tr) {
    if (!free_.empty()) {
      const int t = free_.back();
      free_.pop_back();
      tris_[t] = tr;
      mark_[t] = 0;
      return t;
    }
    tris_.push_back(tr);
    mark_.push_back(0);
    return static_cast<int>(tris_.size()) - 1;
  }

  void insert(int ip) {
    const Point2& q = p_[ip];
    const int start = locate(q);
    ++stamp_;
    cavity_.assign(1, start);
    mark_[start] = stamp_;
    for (size_t k = 0; k < cavity_.size(); ++k) {
      for (int nb : tris_[cavity_[k]].nb) {
        if (nb >= 0 && mark_[nb] != stamp_ && in_circle(nb, q)) {
          mark_[nb] = stamp_;
          cavity_.push_back(nb);
        }
      }
    }
    // Shrink the cavity until q sees every boundary edge strictly from inside.
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t k = 0; k < cavity_.size(); ++k) {
        const int c = cavity_[k];
        if (c == start) continue;
        const auto& tr = tris_[c];
        for (int i = 0; i < 3; ++i) {
          const int nb = tr.nb[i];
          if (nb >= 0 && mark_[nb] == stamp_) continue;
          if (orient_filtered(p_[tr.v[(i + 1) % 3]], p_[tr.v[(i + 2) % 3]], q) <= 0.0) {
            mark_[c] = 0;
            cavity_[k] = cavity_.back();
            cavity_.pop_back();
            --k;
            changed = true;
            break;
          }
        }
      }
    }
    // The boundary edges (a, b), anticlockwise about q, with the triangle outside each.
    edges_.clear();
    for (int c : cavity_) {
      const auto& tr = tris_[c];
      for (int i = 0; i < 3; ++i) {
        const int nb = tr.nb[i];
        if (nb >= 0 && mark_[nb] == stamp_) continue;
        edges_.push_back({tr.v[(i + 1) % 3], tr.v[(i + 2) % 3], nb});
      }
    }
    created_.clear();
    for (const auto& e : edges_) {
      if (orient_filtered(p_[e.a], p_[e.b], q) <= 0.0) {
        throw SolverError(fmt::format(
            "delaunay: point {} ({:.17g}, {:.17g}) lies on an edge of the cavity (duplicate "
            "or collinear points)",
            ip, q.x, q.y));
      }
      const int t = new_triangle({{ip, e.a, e.b}, {e.outside, -1, -1}});
      created_.push_back(t);
      if (e.outside >= 0) {  // its edge (b, a) now faces t
        auto& o = tris_[e.outside];
        for (int j = 0; j < 3; ++j) {
          if (o.v[(j + 1) % 3] == e.b && o.v[(j + 2) % 3] == e.a) o.nb[j] = t;
        }
      }
    }
    // Freed only now: a slot reused above would alias a cavity triangle still being replaced.
    for (int c : cavity_) {
      tris_[c].v[0] = -1;
      free_.push_back(c);
    }
    // Link the new triangles: (q, a, b) meets the one starting at b across (b, q), the one
    // ending at a across (q, a).
    for (size_t k = 0; k < created_.size(); ++k) {
      auto& tk = tris_[created_[k]];
      for (size_t j = 0; j < created_.size(); ++j) {
        const auto& tj = tris_[created_[j]];
        if (tj.v[1] == tk.v[2]) tk.nb[1] = created_[j];
        if (tj.v[2] == tk.v[1]) tk.nb[2] = created_[j];
      }
    }
    hint_ = created_.front();
  }

  struct Edge {
    int a, b, outside;
  };
  struct {
    double x0, y0, m;
  } box_{};
  std::vector<Point2> p_;
  int super_ = 0;
  std::vector<Triangle> tris_;
  std::vector<int> mark_, free_, cavity_, created_;
  std::vector<Edge> edges_;
  int stamp_ = 0, hint_ = 0;
};

}  // namespace

std::vector<std::array<int, 3>> delaunay(const std::vector<Point2>& points) {
  if (points.size() < 3) throw SolverError("delaunay: fewer than three points");
  Builder b(points);
  b.insert_all();
  auto t = b.result();
  if (t.empty()) throw SolverError("delaunay: the points are collinear");
  return t;
}

}  // namespace claydem::pb
