#pragma once
// Delaunay triangulation of a planar point set (Bowyer-Watson, docs/pb.md, "Finite platelets:
// the mesh"). Points are inserted along a Hilbert curve and located by a walk from the last
// insertion, so n points cost about O(n log n). The cavity of each insertion is shrunk until
// every new triangle is positively oriented, so nearly cocircular points (a grid, the two faces
// of a thin platelet) cannot corrupt the triangulation.
#include <array>
#include <vector>

namespace claydem::pb {

struct Point2 {
  double x = 0.0, y = 0.0;
};

// Twice the signed area of (a, b, c): positive when anticlockwise.
inline double orient(const Point2& a, const Point2& b, const Point2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Triangles of the convex hull of `points`, anticlockwise, as indices into `points`. Throws
// SolverError if fewer than three points are not collinear.
std::vector<std::array<int, 3>> delaunay(const std::vector<Point2>& points);

}  // namespace claydem::pb
