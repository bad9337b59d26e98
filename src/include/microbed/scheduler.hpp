#pragma once
// The event scheduler over a fixed set of event slots.
//
// A 1D column has only N+1 candidate events (N-1 neighbour pairs, the base event of the lowest free rod,
// and the release of the resting stack), so every slot holds exactly one prediction: its current one.
// There are no stale events to invalidate: a collision re-predicts the slots of the rods it changed
// (per-rod invalidation by overwriting). Ties are broken by the lower slot index, so the order of
// simultaneous events (a cascade up a touching stack) is deterministic.
//
// Slot 0 is special: it is the base event, whose key is a lower bound refined step by step (engine.cpp),
// so the engine asks for `rest_min()`, the earliest key among the other slots, to refine it in a loop
// without a queue round trip per step. Two structures, chosen by the number of slots:
//   - few slots (a short column): the keys of slots 1.. are scanned linearly, without branches on the
//     data, when their minimum is needed after it was invalidated (the top slot re-keyed later). A set
//     costs a store and a compare; the scan costs ~2 instructions per slot and no mispredictions,
//     which beats the tree's data-dependent early exits for up to a few dozen slots (docs/PERFORMANCE.md).
//     Tried and slower at N = 10 (wall time, same run): a scan on every read without the cached minimum
//     (fewer instructions, but the scan's dependent chain is then on every event's critical path: +9 %),
//     an SSE2 scan two keys at a time (+10 %), two interleaved scan chains and a branch-free set (no
//     change);
//   - many slots: a tournament tree over slots 1.., O(log N) per set with an early exit.
// Both give the same top for the same keys (ties to the lower slot), so the choice never changes a run.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace microbed {

class Scheduler {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  static constexpr int kLinearMaxSlots = 48;

  void resize(int slots) { resize(slots, slots <= kLinearMaxSlots); }
  // Force a structure (tests compare them).
  void resize(int slots, bool linear) {
    n_ = slots < 1 ? 1 : slots;
    linear_ = linear;
    time_.assign(n_, kNever);
    m_ = n_ - 1;  // slots 1..n_-1 are "the rest"
    p_ = 1;
    while (p_ < m_) p_ <<= 1;
    tree_.assign(2 * p_, 0);
    pad_.assign(p_, kNever);
    for (int i = 0; i < p_; ++i) tree_[p_ + i] = i;
    for (int node = p_ - 1; node >= 1; --node) tree_[node] = win(tree_[2 * node], tree_[2 * node + 1]);
    dirty_ = true;
    rest_idx_ = 1;
    rest_min_ = kNever;
  }
  int slots() const { return n_; }
  bool linear() const { return linear_; }

  void set(int slot, double t) {
    const double old = time_[slot];
    time_[slot] = t;
    if (slot == 0) return;
    if (linear_) {
      if (dirty_) return;
      if (slot == rest_idx_) {
        if (t <= old) rest_min_ = t;  // still the minimum (and still the lowest slot holding it)
        else dirty_ = true;
      } else if (t < rest_min_ || (t == rest_min_ && slot < rest_idx_)) {
        rest_min_ = t;
        rest_idx_ = slot;
      }
      return;
    }
    const int leaf = slot - 1;
    pad_[leaf] = t;
    int node = (leaf + p_) >> 1;
    while (node >= 1) {
      const int w = win(tree_[2 * node], tree_[2 * node + 1]);
      if (tree_[node] == w && w != leaf) break;  // the winner of this subtree did not change
      tree_[node] = w;
      node >>= 1;
    }
  }
  // The earliest key among slots 1.. and its slot (the lowest one on ties).
  double rest_min() {
    refresh();
    return rest_min_;
  }
  struct Top {
    int slot;
    double t;
  };
  // The earliest event: its slot (the lowest one on ties) and key.
  Top top_event() {
    refresh();
    return time_[0] <= rest_min_ ? Top{0, time_[0]} : Top{rest_idx_, rest_min_};
  }
  int top() {
    refresh();
    return time_[0] <= rest_min_ ? 0 : rest_idx_;
  }
  double top_time() {
    refresh();
    return time_[0] <= rest_min_ ? time_[0] : rest_min_;
  }
  double time(int slot) const { return time_[slot]; }
  // Subtract dt from every finite key (order is unchanged, so the structures stay valid).
  void shift(double dt) {
    for (auto& t : time_)
      if (t != kNever) t -= dt;
    for (auto& t : pad_)
      if (t != kNever) t -= dt;
    if (rest_min_ != kNever) rest_min_ -= dt;
  }

 private:
  void refresh() {
    if (!linear_) {
      const int w = tree_[1];
      rest_idx_ = w + 1;
      rest_min_ = pad_[w];  // kNever when there are no other slots (pad_ has one kNever entry)
      return;
    }
    if (!dirty_) return;
    // Branch-free scan: the position of the minimum is unpredictable.
    double best = kNever;
    int bi = 1;
    const double* t = time_.data();
    for (int i = 1; i < n_; ++i) {
      const double x = t[i];
      const bool lt = x < best;
      best = lt ? x : best;
      bi = lt ? i : bi;
    }
    rest_min_ = best;
    rest_idx_ = bi;
    dirty_ = false;
  }
  int win(int a, int b) const { return pad_[b] < pad_[a] ? b : a; }

  int n_ = 1, m_ = 0, p_ = 1;
  bool linear_ = true;
  std::vector<double> time_;  // key of every slot
  std::vector<double> pad_;   // tree mode: keys of slots 1.. at leaves 0.., padded with kNever
  std::vector<int> tree_;
  bool dirty_ = true;
  int rest_idx_ = 1;
  double rest_min_ = kNever;
};

}  // namespace microbed
