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
//     which beats the tree's data-dependent early exits for up to a few dozen slots (the alternatives
//     measured against it: docs/PERFORMANCE.md);
//   - many slots: a hierarchy of block minima over slots 1.. (docs/PERFORMANCE.md, "Long columns").
//     Level 0 holds the keys in blocks of 32 (four cache lines); level 1 the minimum of every block and,
//     beside it, the position of that minimum in its block; level 2 the minimum of every 8 entries of
//     level 1 (one cache line), and so on up to a top level of one block. A set rewrites its key and
//     climbs only while the minimum of its block changes (a rescan of the block when its minimum grew).
//     The earliest slot is found by descending from the top, in each block to the first entry equal to
//     the minimum (ties to the lower slot), down to level 1, whose stored position names the slot without
//     reading the keys. At N = 10^6 the events are scattered over 8 MB of keys and 40 MB of rods: the
//     binary tournament tree of slot indices this replaces read one random key per level (a cache miss
//     each); here the levels above the keys (250 KB at N = 10^6) stay in the core's L2, and the descent
//     ends with prefetches of the keys and rods the event will touch (set_prefetch).
// Both give the same top for the same keys (ties to the lower slot), so the choice never changes a run.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "microbed/memory.hpp"

namespace microbed {

namespace ckpt {
class Writer;
class Reader;
}  // namespace ckpt

class Scheduler {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  static constexpr int kLinearMaxSlots = 48;
  static constexpr int kB0 = 32;  // keys per block of level 0: four 64-byte cache lines
  static constexpr int kB = 8;    // entries per block above: one cache line

  void resize(int slots) { resize(slots, slots <= kLinearMaxSlots); }
  // Force a structure (tests compare them).
  void resize(int slots, bool linear) {
    n_ = slots < 1 ? 1 : slots;
    linear_ = linear;
    time_.assign(linear_ ? n_ : 1, kNever);
    levels_.clear();
    lv_.clear();
    if (!linear_) {
      // Level sizes: whole blocks (kB0 keys at level 0, kB entries above), each level holding one entry per
      // block of the level below, until a level is a single block.
      std::size_t m = static_cast<std::size_t>(n_ - 1);
      for (int bs = kB0;; bs = kB) {
        const std::size_t blocks = m == 0 ? 1 : (m + bs - 1) / bs;
        levels_.push_back(blocks * bs);
        if (blocks == 1) break;
        m = blocks;
      }
      std::size_t total = 0;
      for (const auto sz : levels_) total += sz;
      store_.assign(total, kNever);
      arg1_.assign(levels_.size() > 1 ? levels_[1] : 0, 0);
      std::size_t off = 0;
      for (const auto sz : levels_) {
        lv_.push_back(off);
        off += sz;
      }
    } else {
      store_.clear();
    }
    dirty_ = true;
    rest_idx_ = 1;
    rest_min_ = kNever;
  }
  // Memory the caller will read for the event in slot s >= 1: elements s + lo .. s + hi of an array of
  // `count` elements of `stride` bytes at `base`. The tree's search fetches it ahead (prefetch), with the
  // slot's block of keys, as soon as it has found the earliest slot, so the event's cache misses overlap
  // each other (and, with the engine's lookahead, the previous event's work). A hint only: nothing is
  // read through it.
  void set_prefetch(const void* base, std::size_t stride, std::size_t count, int lo, int hi) {
    pf_base_ = static_cast<const char*>(base);
    pf_stride_ = stride;
    pf_count_ = count;
    pf_lo_ = lo;
    pf_hi_ = hi;
  }
  // Find the earliest slot of the rest now (kept until a set changes it), and so start fetching its
  // memory; returns it.
  int warm() {
    refresh();
    return rest_idx_;
  }
  // Whether the next read must search the structure (the cached earliest slot is out of date), and the
  // cached slot when it is not.
  bool stale() const { return dirty_; }
  int cached_rest_slot() const { return rest_idx_; }
  int slots() const { return n_; }
  bool linear() const { return linear_; }

  void set(int slot, double t) {
    if (slot == 0) {
      time_[0] = t;
      return;
    }
    double old;
    if (linear_) {
      old = time_[slot];
      time_[slot] = t;
    } else {
      old = set_tree(slot - 1, t);
    }
    // The cached minimum of the rest (both structures): exact unless the minimum itself grew.
    if (dirty_) return;
    if (slot == rest_idx_) {
      if (t <= old)
        rest_min_ = t;  // still the minimum (and still the lowest slot holding it)
      else
        dirty_ = true;
    } else if (t < rest_min_ || (t == rest_min_ && slot < rest_idx_)) {
      rest_min_ = t;
      rest_idx_ = slot;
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
  // Subtract dt from every finite key. Rounding is monotonic, so the order is kept, and a block minimum
  // shifted is the minimum of the shifted block: the structures stay exact.
  void shift(double dt) {
    for (auto& t : time_)
      if (t != kNever) t -= dt;
    for (auto& t : store_)
      if (t != kNever) t -= dt;
    // The first position of each block's minimum, recomputed: the shift may have made keys equal.
    if (lv_.size() > 1)
      for (std::size_t b = 0; b < levels_[0] / kB0; ++b)  // the blocks of keys (level 1 has padding)
        arg1_[b] = static_cast<std::uint8_t>(first_equal<kB0>(store_.data() + b * kB0, store_[lv_[1] + b]));
    if (rest_min_ != kNever) rest_min_ -= dt;
    dirty_ = true;  // a shift can make two keys equal: the lowest slot of the minimum may change
  }
  // Checkpoints (checkpoint.cpp): every array as it is, with the cached minimum; load() resizes to the
  // stored slot count (which must be `slots`) and structure first. The prefetch hint is the owner's to set
  // again.
  void save(ckpt::Writer& w) const;
  void load(ckpt::Reader& r, int slots);

 private:
  // Minimum of a block and the first position holding a value, without branches on the data (the
  // position of the minimum is unpredictable). SSE2 is part of x86-64: two keys per instruction.
  template <int B>
  static double block_min(const double* b) {
#if defined(__SSE2__)
    // Four accumulators loaded straight from the block (an array of vectors here made GCC copy a block of 32
    // keys to the stack with `rep movsq` and reduce it in a loop: 16 % of the tree's time at N = 10^6).
    static_assert(B % 8 == 0);
    __m128d m0 = _mm_load_pd(b), m1 = _mm_load_pd(b + 2), m2 = _mm_load_pd(b + 4), m3 = _mm_load_pd(b + 6);
#pragma GCC unroll 4
    for (int k = 8; k < B; k += 8) {
      m0 = _mm_min_pd(m0, _mm_load_pd(b + k));
      m1 = _mm_min_pd(m1, _mm_load_pd(b + k + 2));
      m2 = _mm_min_pd(m2, _mm_load_pd(b + k + 4));
      m3 = _mm_min_pd(m3, _mm_load_pd(b + k + 6));
    }
    m0 = _mm_min_pd(_mm_min_pd(m0, m1), _mm_min_pd(m2, m3));
    return _mm_cvtsd_f64(_mm_min_sd(m0, _mm_unpackhi_pd(m0, m0)));
#else
    double m = b[0];
    for (int k = 1; k < B; ++k) m = b[k] < m ? b[k] : m;
    return m;
#endif
  }
  template <int B>
  static int first_equal(const double* b, double m) {
#if defined(__SSE2__)
    const __m128d mm = _mm_set1_pd(m);
    std::uint64_t mask = 0;
    for (int k = 0; k < B / 2; ++k)
      mask |= static_cast<std::uint64_t>(_mm_movemask_pd(_mm_cmpeq_pd(_mm_load_pd(b + 2 * k), mm)))
              << (2 * k);
    return __builtin_ctzll(mask);
#else
    std::uint64_t mask = 0;
    for (int k = 0; k < B; ++k) mask |= static_cast<std::uint64_t>(b[k] == m) << k;
    return __builtin_ctzll(mask);
#endif
  }
  // Store key t at position i of level 0 and climb while a block minimum changes; returns the old key.
  // Level 1 also keeps, for every block of keys, the position of its minimum (the first one on ties),
  // so the descent to the earliest slot ends there and never waits for a line of keys.
  double set_tree(std::size_t i, double t) {
    double* const base = store_.data();
    const double old0 = base[i];
    base[i] = t;
    const std::size_t top = lv_.size() - 1;
    if (top == 0) return old0;
    std::size_t b = i / kB0;
    const auto pos = static_cast<std::uint8_t>(i % kB0);
    double& pm = base[lv_[1] + b];
    std::uint8_t& pa = arg1_[b];
    const double m = pm;
    double nm;
    if (t < m) {
      nm = t;
      pa = pos;
    } else if (t == m) {
      if (pos < pa) pa = pos;  // a tie: the minimum is unchanged, its first position may move down
      return old0;
    } else if (pos != pa) {
      return old0;  // the minimum is held at another position
    } else {
      nm = block_min<kB0>(base + b * kB0);  // the minimum grew: rescan its block
      pa = static_cast<std::uint8_t>(first_equal<kB0>(base + b * kB0, nm));
      if (nm == m) return old0;
    }
    pm = nm;
    double old = m;
    t = nm;
    i = b;
    for (std::size_t l = 1; l < top; ++l) {
      b = i / kB;
      double* const k = base + lv_[l];
      double& qm = base[lv_[l + 1] + b];
      const double mm = qm;
      if (t < mm) {
        nm = t;
      } else if (old != mm || t == mm) {
        break;  // the block minimum did not change
      } else {
        nm = block_min<kB>(k + b * kB);
        if (nm == mm) break;
      }
      qm = nm;
      old = mm;
      t = nm;
      i = b;
    }
    return old0;
  }
  static void prefetch(const char* p) {
#if defined(__x86_64__) || defined(__i386__)
    // GCC 12 drops __builtin_prefetch in this loop (seen in the generated code); the instruction itself
    // cannot be dropped. A prefetch never faults.
    asm volatile("prefetcht0 %0" : : "m"(*p));
#else
    __builtin_prefetch(p);
#endif
  }
  // Fetch ahead what the event in slot s will read (its part of the caller's array) and its line of keys.
  void prefetch_slot(std::size_t s) const {
    const double* const keys = store_.data() + (s - 1) / kB0 * kB0;  // its block of keys (a rescan reads it)
    for (int k = 0; k < kB0; k += 8) prefetch(reinterpret_cast<const char*>(keys + k));
    if (!pf_base_ || pf_count_ == 0) return;
    const long first = static_cast<long>(s) + pf_lo_, last = static_cast<long>(s) + pf_hi_;
    const std::size_t lo = first < 0 ? 0 : static_cast<std::size_t>(first);
    const std::size_t hi = std::min(static_cast<std::size_t>(last < 0 ? 0 : last), pf_count_ - 1);
    if (lo > hi) return;
    const char* p = pf_base_ + lo * pf_stride_;
    const char* const end = pf_base_ + (hi + 1) * pf_stride_;
    for (p -= reinterpret_cast<std::uintptr_t>(p) & 63; p < end; p += 64) prefetch(p);
  }
  // The tree's search for the earliest slot (out of line: it keeps the linear path's code tight).
  [[gnu::noinline]] void descend() {
    const std::size_t top = lv_.size() - 1;
    const double* const base = store_.data();
    const double m = top == 0 ? block_min<kB0>(base) : block_min<kB>(base + lv_[top]);
    rest_min_ = m;
    if (m == kNever) {
      rest_idx_ = 1;
    } else {
      std::size_t i = 0;
      if (top == 0) {
        i = first_equal<kB0>(base, m);
      } else {
        for (std::size_t l = top; l >= 2; --l) i = i * kB + first_equal<kB>(base + lv_[l] + i * kB, m);
        prefetch(reinterpret_cast<const char*>(arg1_.data() + i * kB));
        const std::size_t j = i * kB + first_equal<kB>(base + lv_[1] + i * kB, m);  // the block of keys
        i = j * kB0 + arg1_[j];
      }
      prefetch_slot(i + 1);
      rest_idx_ = static_cast<int>(i) + 1;
    }
    dirty_ = false;
  }
  void refresh() {
    if (!dirty_) return;
    if (!linear_) {
      descend();
      return;
    }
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

  int n_ = 1;
  bool linear_ = true;
  std::vector<double> time_;  // linear: key of every slot; tree: slot 0 only
  // Tree: level l has levels_[l] entries from store_[lv_[l]] (one allocation, level 0 at offset 0); level 0
  // holds the keys of slots 1.. at positions 0.., padded with kNever.
  std::vector<double, BigAllocator<double>> store_;
  std::vector<std::size_t> levels_;
  std::vector<std::uint8_t, BigAllocator<std::uint8_t>> arg1_;  // tree: position of each block's minimum
  std::vector<std::size_t> lv_;  // offset of every level in store_ (copies stay valid)
  const char* pf_base_ = nullptr;
  std::size_t pf_stride_ = 0, pf_count_ = 0;
  int pf_lo_ = 0, pf_hi_ = 0;
  bool dirty_ = true;
  int rest_idx_ = 1;
  double rest_min_ = kNever;
};

}  // namespace microbed
