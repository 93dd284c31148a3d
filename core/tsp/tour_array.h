#pragma once

#include <cstddef>
#include <vector>

namespace vantage {
namespace tsp_internal {

/// A cyclic tour stored as an array of cities plus its inverse (city -> position). Every change
/// is written to a journal so that a rejected trial can be rolled back exactly.
/// Internal to core/tsp; not part of the public API.
class TourArray {
 public:
  /// Sets the tour to `order` (a permutation of 0..n-1) and clears the journal.
  void Assign(const std::vector<int>& order);

  int size() const { return n_; }
  int CityAt(int pos) const { return order_[pos]; }
  int PosOf(int city) const { return pos_[city]; }
  int Next(int city) const {
    const int p = pos_[city] + 1;
    return order_[p == n_ ? 0 : p];
  }
  int Prev(int city) const {
    const int p = pos_[city];
    return order_[p == 0 ? n_ - 1 : p - 1];
  }
  /// Steps from a to b in tour direction, in [0, n).
  int Offset(int a, int b) const {
    const int d = pos_[b] - pos_[a];
    return d < 0 ? d + n_ : d;
  }

  /// Reverses the path from city `from` to city `to` (tour direction). Reverses the complement
  /// instead when that is shorter, which gives the same cycle read the other way round; only
  /// valid for symmetric costs.
  void ReversePath(int from, int to);

  /// Turns a -> [a'..b] -> [b'..c] -> c' into a -> [b'..c] -> [a'..b] -> c', where x' is the
  /// successor of x and a, b, c appear in this order along the tour. No segment is reversed, so
  /// this is valid for asymmetric costs. Moves the two shortest of the three segments.
  void SwapSegments(int a, int b, int c);

  /// Journal position to roll back to.
  size_t Mark() const { return journal_.size(); }
  /// Undoes every change made after `mark`.
  void RollBack(size_t mark);
  void ClearJournal() { journal_.clear(); }

  /// The cities in array order.
  const std::vector<int>& order() const { return order_; }

 private:
  struct Op {
    bool reverse;  // true: reverse len1 positions from first; false: rotate [P(len1) Q(len2)]
    int first;
    int len1;
    int len2;
  };

  void ReversePositions(int first, int len);
  void SwapBlocks(int first, int len1, int len2);

  int n_ = 0;
  std::vector<int> order_;
  std::vector<int> pos_;
  std::vector<int> buffer_;
  std::vector<Op> journal_;
};

}  // namespace tsp_internal
}  // namespace vantage
