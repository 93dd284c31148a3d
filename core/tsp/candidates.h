#pragma once

#include <vector>

namespace vantage {
namespace tsp_internal {

/// Candidate lists over nodes 0..n-1 of a dense row-major cost matrix with row stride
/// `stride` (>= n). Entries >= `forbidden` (including +inf) are never candidates; spanning trees
/// count them as `forbidden`. The diagonal is ignored. Internal to core/tsp.

/// The k cheapest successors of every node, cheapest first (used for asymmetric costs).
std::vector<std::vector<int>> NearestCandidates(const std::vector<double>& w, int stride, int n,
                                                int k, double forbidden);

/// The k alpha-nearest neighbours of every node for symmetric costs (Helsgaun 2000):
/// alpha(i, j) is how much the minimum 1-tree grows when it is forced to contain (i, j). The
/// costs are first transformed by node penalties pi from `ascent_iterations` subgradient steps
/// of the Held-Karp bound, run on a sparse graph (nearest neighbours plus a minimum spanning
/// tree); alpha itself is computed on the dense matrix in O(n^2). Sorted by alpha, then cost.
std::vector<std::vector<int>> AlphaCandidates(const std::vector<double>& w, int stride, int n,
                                              int k, double forbidden, int ascent_iterations);

}  // namespace tsp_internal
}  // namespace vantage
