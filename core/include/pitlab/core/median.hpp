// The sample median as pitlab's estimators and commands take it: the element of rank n / 2
// (0-based) of the sorted sample, the upper of the two middle values for an even count, never
// their mean, so that it is a value of the sample itself (a measured height, an angle, a depth).
// O(n) by std::nth_element. (validation/ states its own conventions where a standard fixes one.)
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace pitlab {

// The element of rank n / 2 of `v`; 0 for an empty sample (callers that can meet one check first).
inline double upper_median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace pitlab
