#pragma once
// The simulation thread of the dashboard. It owns the column's Session, advances it
// in short chunks (a few ms of wall time each, adapted to the event rate), takes samples at exact
// sample times, checks its command queue between chunks (so a key takes effect within milliseconds
// even when the engine runs flat out), and publishes an immutable Frame ~25 times per wall second.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "microbed/engine.hpp"
#include "microbed/measure.hpp"
#include "microbed/session.hpp"
#include "microbed/tui/frame.hpp"

namespace microbed::tui {

enum class Cmd {
  TogglePause,
  StepEvent,   // one event (pauses)
  StepCycle,   // to the next whole plate cycle (pauses)
  Gamma,       // value: additive change of Γ
  GScale,      // value: +1 next, -1 previous in {1, 1e-2, 1e-3, 1e-4}
  Law,         // value: +1 next, -1 previous law
  N,           // value: additive change of N
  Restitution, // value: additive change of ε (r_c for crc)
  Tc,          // value: factor on t_c
  Speed,       // value: +1 faster, -1 slower through the speed ladder
  FlatOut,     // toggle as fast as possible
  ResetStats,
  NewSeed,
  Quit,
};

struct Command {
  Cmd kind;
  double value = 0;
};

// Speeds offered by S/s, simulated plate cycles per wall second.
inline constexpr double kSpeeds[] = {0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
inline constexpr double kGScales[] = {1.0, 1e-2, 1e-3, 1e-4};

struct SimOptions {
  double speed = 5;          // cycles per wall second; <= 0: as fast as possible
  bool paused = false;
  double publish_hz = 25;    // frames per wall second
  std::size_t trace_len = 1024;   // samples kept for the space-time strip
  std::size_t series_len = 600;   // points kept for the observables (decimated by 2 when full)
};

// Pure helpers of the command rules (tested on their own).
double next_g_scale(double g, int dir);
Law next_law(Law law, int dir);
double next_speed(double speed, int dir);  // <= 0 is "flat out", the top of the ladder
// Params for law `random` from a measured r histogram (edges/density); false if it is empty.
bool random_pdf_from(const Histogram& h, Params& p);

class Simulator {
 public:
  using Clock = std::chrono::steady_clock;
  // Throws std::invalid_argument if p is invalid (the Engine does).
  Simulator(const Params& p, const SimOptions& o = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  void start();   // launch the thread
  void stop();    // ask it to finish and join (idempotent)
  void post(const Command& c);
  std::shared_ptr<const Frame> frame() const;

  // Without the thread (tests): process pending commands and run for about `wall_s` seconds.
  void run_for(double wall_s);

 private:
  void loop();
  bool iterate(Clock::time_point now);  // one round; returns false when asked to quit
  void apply(const Command& c);
  void change(Params np, const std::string& what, bool restart_column);
  void reset_stats(const std::string& why);
  void record_sample();
  void publish(Clock::time_point now);
  void say(const std::string& msg);

  SimOptions opt_;
  std::unique_ptr<Session> s_;  // the column, its protocol and observables

  // Thread, queue, published frame.
  std::thread thread_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Command> queue_;
  bool quit_ = false;
  std::shared_ptr<const Frame> frame_;

  // Runner state (sim thread only).
  bool paused_ = false;
  double speed_ = 5;
  double run_until_ = -1;            // >= 0: run flat out to this time, then pause
  double anchor_sim_ = 0;            // cycles
  Clock::time_point anchor_wall_;
  bool lagging_ = false;
  double chunk_ = 1e-3;              // cycles per advance_to_cycles call (adapted)
  std::deque<TraceSample> trace_;
  std::vector<SeriesPoint> series_;
  std::uint64_t series_stride_ = 1, samples_since_reset_ = 0;
  std::string message_, error_;
  std::uint64_t message_id_ = 0, frame_id_ = 0, stats_epoch_ = 0;
  // Rates.
  std::uint64_t rate_coll_ = 0;
  double rate_cycles_ = 0;
  Clock::time_point rate_wall_, last_publish_;
  double coll_per_s_ = 0, cycles_per_s_ = 0;
};

}  // namespace microbed::tui
