#pragma once
// The event scheduler: a tournament tree over a fixed set of event slots.
//
// A 1D column has only N+1 candidate events (N-1 neighbour pairs, the base event of the lowest free rod,
// and the release of the resting stack), so every slot holds exactly one prediction: its current one.
// There are no stale events to invalidate: a collision re-predicts the slots of the rods it changed
// (per-rod invalidation by overwriting), each in O(log N). Ties are broken by the lower slot index, so
// the order of simultaneous events (a cascade up a touching stack) is deterministic.
#include <cmath>
#include <limits>
#include <vector>

namespace microbed {

class Scheduler {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  void resize(int slots) {
    n_ = slots;
    p_ = 1;
    while (p_ < n_) p_ <<= 1;
    time_.assign(p_, kNever);
    tree_.assign(2 * p_, 0);
    for (int i = 0; i < p_; ++i) tree_[p_ + i] = i;
    for (int node = p_ - 1; node >= 1; --node) tree_[node] = win(tree_[2 * node], tree_[2 * node + 1]);
  }
  int slots() const { return n_; }
  void set(int slot, double t) {
    time_[slot] = t;
    int node = (slot + p_) >> 1;
    while (node >= 1) {
      const int w = win(tree_[2 * node], tree_[2 * node + 1]);
      if (tree_[node] == w && w != slot) break;  // the winner of this subtree did not change
      tree_[node] = w;
      node >>= 1;
    }
  }
  int top() const { return tree_[1]; }
  double top_time() const { return time_[tree_[1]]; }
  double time(int slot) const { return time_[slot]; }
  // Subtract dt from every finite key (order is unchanged, so the tree stays valid).
  void shift(double dt) {
    for (auto& t : time_)
      if (t != kNever) t -= dt;
  }

 private:
  int win(int a, int b) const { return time_[b] < time_[a] ? b : a; }
  int n_ = 0, p_ = 1;
  std::vector<double> time_;
  std::vector<int> tree_;
};

}  // namespace microbed
