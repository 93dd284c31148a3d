#pragma once

#include <vector>

namespace vantage {

/// Nearest-rank percentile of `values`: the smallest value such that at least a fraction `q` of
/// the values are at or below it, q in [0, 1] (clamped); the median is q = 0.5, which for an
/// even count is the lower of the two middle values. 0 when `values` is empty. The one
/// definition behind every reported median and p99 (flight logs, reports, benches).
double NearestRankPercentile(std::vector<double> values, double q);

/// The same for several q at once, sorting once; `q` and the result in the same order.
std::vector<double> NearestRankPercentiles(std::vector<double> values,
                                           const std::vector<double>& q);

}  // namespace vantage
