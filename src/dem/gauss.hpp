#pragma once
// Gauss-Legendre rules on [-1, 1] (nodes and weights to 16 digits), the one copy that the
// double layer's table and its quadratures use.
#include <cmath>
#include <vector>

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

// The n-point rule on [-1, 1] (Newton on P_n from the Chebyshev guesses; to rounding).
struct Rule {
  std::vector<double> node, weight;
};
inline Rule legendre(int n) {
  Rule r{std::vector<double>(n), std::vector<double>(n)};
  for (int i = 0; i < n; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    r.node[n - 1 - i] = x;
    r.weight[n - 1 - i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return r;
}

}  // namespace claydem::dem::gauss
