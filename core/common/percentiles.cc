#include "core/common/percentiles.h"

#include <algorithm>
#include <cmath>

namespace vantage {

std::vector<double> NearestRankPercentiles(std::vector<double> values,
                                           const std::vector<double>& q) {
  std::vector<double> out(q.size(), 0.0);
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  for (size_t i = 0; i < q.size(); ++i) {
    const double fraction = std::clamp(q[i], 0.0, 1.0);
    const double rank = std::clamp(std::ceil(fraction * n), 1.0, n);
    out[i] = values[static_cast<size_t>(rank) - 1];
  }
  return out;
}

double NearestRankPercentile(std::vector<double> values, double q) {
  return NearestRankPercentiles(std::move(values), {q})[0];
}

}  // namespace vantage
