#pragma once
// Sums over platelets that give the same bits for any thread count (docs/numerics.md,
// "Threads"): the terms are added in blocks of a fixed size, the blocks in parallel, and the
// blocks' sums in block order. A thread count then changes only the wall time of a run, not
// its path (a loose random sample amplifies the last bit of a sum into per-cent changes of e).
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace claydem::dem {

inline constexpr long kOrderedSumBlock = 256;

// sum_{i < n} term(i), term returning std::array<double, K>; term may also update platelet i
// (each i is visited once, by one thread).
template <std::size_t K, class Term>
std::array<double, K> ordered_sum(long n, int threads, const Term& term) {
  const long blocks = (n + kOrderedSumBlock - 1) / kOrderedSumBlock;
  std::vector<std::array<double, K>> part(static_cast<std::size_t>(blocks));
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(static)
  for (long b = 0; b < blocks; ++b) {
    std::array<double, K> s{};
    const long hi = std::min(n, (b + 1) * kOrderedSumBlock);
    for (long i = b * kOrderedSumBlock; i < hi; ++i) {
      const std::array<double, K> t = term(i);
      for (std::size_t k = 0; k < K; ++k) s[k] += t[k];
    }
    part[b] = s;
  }
  std::array<double, K> total{};
  for (const auto& s : part) {
    for (std::size_t k = 0; k < K; ++k) total[k] += s[k];
  }
  return total;
}

}  // namespace claydem::dem
