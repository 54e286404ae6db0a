#pragma once
// Scenes for the sanitizer pass. Under AddressSanitizer and UndefinedBehaviorSanitizer
// (CLAYDEM_SANITIZE, 4-5 times slower) the longest tests run their checks on smaller scenes:
// fewer steps, or fewer stages, with the same assertions. The Release pass runs them whole.
#include <algorithm>

namespace claydem::test {

#ifdef CLAYDEM_SANITIZED
inline constexpr long kSceneDivisor = 4;
#else
inline constexpr long kSceneDivisor = 1;
#endif

// n in the Release build, n / 4 (at least 1) under the sanitizers.
inline long scaled(long n) { return std::max(1L, n / kSceneDivisor); }

}  // namespace claydem::test
