#pragma once
// The DEM's double-layer model for one isolated pair, in the geometry of `claydem pb pair`
// (pb/finite_pair.hpp): what the assembly would put on platelet B, to set beside the 2D
// Poisson-Boltzmann solve. The model is the one a case builds: the tabulated exact PB law, the
// exact (pieces) quadrature, the floor of 0.05 nm, the cutoff where the pressure has fallen
// below 1e-9 of its value at the pair's closest approach.
#include "pb/electrolyte.hpp"
#include "pb/finite_pair.hpp"
#include "pb/surface.hpp"

namespace claydem::dem {

struct DoubleLayerPairForces {
  double fx_n_per_m = 0.0, fy_n_per_m = 0.0, torque_n = 0.0;  // on B, torque about its centre
};

DoubleLayerPairForces double_layer_pair(const pb::Fluid& fluid, const pb::Surface& surface,
                                        const pb::PairGeometry& geometry);

}  // namespace claydem::dem
