// The sample median of estimators/ that take the upper middle value (no averaging of the two
// middle ones): a value of the sample itself, by std::nth_element in O(n). Internal to estimators/.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace pitlab::estimators::detail {

// The element of rank n / 2 (0-based) of `v`; 0 for an empty sample.
inline double upper_median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace pitlab::estimators::detail
