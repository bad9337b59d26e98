#pragma once
// The paper's comparison: the same column under two to four restitution laws, side by side.
//
// parse_compare() reads `--compare LAWS` (a comma list of 2-4 distinct laws, or `random:auto`: λ_rand
// made live, r drawn from the VDRC column's own running PDF of r). compare_params() gives each column its
// Params: every option shared, only the law differs (same seed, same initial column).
//
// LockStep steps several Sessions to the same simulated time, each on its own thread (the caller's
// thread runs the first), and returns when every one is there: after advance_to(t) every column's clock
// reads t. A Session is touched only by one thread at a time, so lock-stepped columns give exactly the
// numbers each would give alone (tests/core_compare.cpp).
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "microbed/params.hpp"
#include "microbed/session.hpp"

namespace microbed {

// The name of the live λ_rand column: law random drawing from the VDRC column's running PDF of r.
inline constexpr const char* kRandomAuto = "random:auto";

struct CompareEntry {
  Law law = Law::Crc;
  bool random_auto = false;  // kRandomAuto: P(r) from the VDRC column's running histogram
  std::string name() const { return random_auto ? kRandomAuto : std::string(law_name(law)); }
};

inline constexpr int kCompareMin = 2, kCompareMax = 4;
// The r entries the VDRC column must have measured before `random:auto` starts.
inline constexpr std::uint64_t kRandomAutoMin = 1000;

// Parses `--compare LAWS`. Throws std::invalid_argument with one line naming the bad entry and what is
// allowed: fewer than 2 or more than 4 entries, an unknown or duplicate law, `random` without an r PDF
// (`has_r_pdf` false), `random:auto` without the VDRC law in the list (or when `allow_auto` is false), the
// measured law without its table (`has_r_table` false).
std::vector<CompareEntry> parse_compare(const std::string& list, bool has_r_pdf, bool allow_auto = true,
                                        bool has_r_table = false);
std::string compare_names(const std::vector<CompareEntry>& laws);  // e.g. compare_example()
// An example of a comparison for --help and messages: the constant law against VDRC.
std::string compare_example();
// Each column's parameters: `base` with its law. A `random:auto` column gets law random with an empty
// PDF; it cannot run until set_random_pdf() gave it one.
std::vector<Params> compare_params(const Params& base, const std::vector<CompareEntry>& laws);
// Params for law `random` whose P(r) is the measured histogram h (density per bin); false when h is empty.
bool set_random_pdf(const Histogram& h, Params& p);

class LockStep {
 public:
  // `k` columns: k - 1 worker threads (none for k = 1).
  explicit LockStep(int k);
  ~LockStep();
  LockStep(const LockStep&) = delete;
  LockStep& operator=(const LockStep&) = delete;
  int size() const { return k_; }
  // Runs job(i) for every i in 0..k-1 at once (i = 0 on the calling thread) and waits for all. The first
  // exception thrown by any job is rethrown here after every job has finished.
  void run(const std::function<void(int)>& job);
  // Every Session (null entries are skipped) to time t (cycles), in parallel.
  void advance_to(const std::vector<Session*>& cols, double t_cycles);

 private:
  void worker(int i);
  int k_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable go_, done_;
  const std::function<void(int)>* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool quit_ = false;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace microbed
