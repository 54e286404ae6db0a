#pragma once
// Gauss-Legendre rules on [-1, 1] (nodes and weights to 16 digits), the one copy that the
// double layer's table and its quadratures use.
namespace claydem::dem::gauss {

inline constexpr double kNode4[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                     0.8611363115940526};
inline constexpr double kWeight4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                       0.3478548451374538};
// Exact to degree 11 (the double layer's tapers: a quintic window times a smooth V).
inline constexpr double kNode6[6] = {-0.9324695142031521, -0.6612093864662645,
                                     -0.2386191860831969, 0.2386191860831969,
                                     0.6612093864662645,  0.9324695142031521};
inline constexpr double kWeight6[6] = {0.1713244923791704, 0.3607615730481386,
                                       0.4679139345726910, 0.4679139345726910,
                                       0.3607615730481386, 0.1713244923791704};

}  // namespace claydem::dem::gauss
