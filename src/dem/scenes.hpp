#pragma once
// Named scenes for benchmarks (bench/README.md): built from a few numbers, reproducible.
#include <memory>

#include "dem/world.hpp"

namespace claydem::dem {

// The contact benchmark: N platelets of length 10 t on a brick lattice (rows 0.99 t apart, so
// every row touches its neighbours), tilted by a 1 degree normal spread, compressed at a
// constant strain rate with contact forces only and Cundall local damping 0.7.
// t = 1 nm, rho_s = 2750 kg/m^3, kn = 1e9 Pa, kt = 5e8 Pa, friction 0.3.
std::unique_ptr<World> contact_benchmark_scene(int platelets, int threads, unsigned seed = 1);

// The double-layer benchmark: the same brick lattice of platelets of length 10 t, rows spaced
// 2 d + t with Pi(d) = 100 kPa for montmorillonite in 1e-3 M NaCl (a mid-stage density),
// double layer from the tabulated exact PB law (cut where Pi < 1e-3 x 100 kPa), compressed at
// a constant strain rate. With double_layer = false the same scene runs with contact only;
// the double layer's quadrature is either rule (2 panels per face, or the pieces), evaluated
// every step or held for up to max_interval steps (multiple time steps). The pair model is
// the local gap or the pair kernel (its face kernel alone: no end terms, which would need 2D
// PB solves; 8 points a piece with the pieces rule).
std::unique_ptr<World> ddl_benchmark_scene(
    int platelets, int threads, bool double_layer, unsigned seed = 1,
    DoubleLayer::Quadrature quadrature = DoubleLayer::Quadrature::panels, int max_interval = 1,
    DoubleLayer::Pair pair = DoubleLayer::Pair::local_gap);

}  // namespace claydem::dem
