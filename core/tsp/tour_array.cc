#include "core/tsp/tour_array.h"

namespace vantage {
namespace tsp_internal {

void TourArray::Assign(const std::vector<int>& order) {
  n_ = static_cast<int>(order.size());
  order_ = order;
  pos_.assign(n_, 0);
  for (int p = 0; p < n_; ++p) pos_[order_[p]] = p;
  journal_.clear();
}

void TourArray::ReversePositions(int first, int len) {
  int i = first;
  int j = first + len - 1;
  if (j >= n_) j -= n_;
  for (int k = len / 2; k > 0; --k) {
    const int ci = order_[i];
    const int cj = order_[j];
    order_[i] = cj;
    pos_[cj] = i;
    order_[j] = ci;
    pos_[ci] = j;
    if (++i == n_) i = 0;
    if (--j < 0) j = n_ - 1;
  }
}

void TourArray::SwapBlocks(int first, int len1, int len2) {
  // [P Q] -> [Q P] over cyclic positions first .. first + len1 + len2 - 1.
  const int total = len1 + len2;
  buffer_.resize(total);
  int p = first + len1;
  if (p >= n_) p -= n_;
  for (int k = 0; k < len2; ++k) {
    buffer_[k] = order_[p];
    if (++p == n_) p = 0;
  }
  p = first;
  for (int k = 0; k < len1; ++k) {
    buffer_[len2 + k] = order_[p];
    if (++p == n_) p = 0;
  }
  p = first;
  for (int k = 0; k < total; ++k) {
    order_[p] = buffer_[k];
    pos_[buffer_[k]] = p;
    if (++p == n_) p = 0;
  }
}

void TourArray::ReversePath(int from, int to) {
  int len = Offset(from, to) + 1;
  int first = pos_[from];
  if (2 * len > n_) {
    // The complement is shorter: reverse Next(to) .. Prev(from) instead.
    first = pos_[to] + 1;
    if (first == n_) first = 0;
    len = n_ - len;
  }
  if (len < 2) return;
  ReversePositions(first, len);
  journal_.push_back({true, first, len, 0});
}

void TourArray::SwapSegments(int a, int b, int c) {
  const int len_x = Offset(a, b);  // a' .. b
  const int len_y = Offset(b, c);  // b' .. c
  const int len_z = n_ - len_x - len_y;
  int first;
  int len1;
  int len2;
  if (len_x + len_y <= len_y + len_z && len_x + len_y <= len_z + len_x) {
    first = pos_[a] + 1;
    len1 = len_x;
    len2 = len_y;
  } else if (len_y + len_z <= len_z + len_x) {
    first = pos_[b] + 1;
    len1 = len_y;
    len2 = len_z;
  } else {
    first = pos_[c] + 1;
    len1 = len_z;
    len2 = len_x;
  }
  if (first >= n_) first -= n_;
  SwapBlocks(first, len1, len2);
  journal_.push_back({false, first, len1, len2});
}

void TourArray::RollBack(size_t mark) {
  while (journal_.size() > mark) {
    const Op op = journal_.back();
    journal_.pop_back();
    if (op.reverse) {
      ReversePositions(op.first, op.len1);
    } else {
      SwapBlocks(op.first, op.len2, op.len1);
    }
  }
}

}  // namespace tsp_internal
}  // namespace vantage
