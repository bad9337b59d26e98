#pragma once
// The simulation thread of the dashboard. It owns the column's Session (one per law in compare mode,
// stepped in lock-step: every chunk takes every column to the same simulated time, each on its own
// thread), advances it in short chunks (a few ms of wall time each, adapted to the event rate), takes
// samples at exact sample times, checks its command queue between chunks (so a key takes effect within
// milliseconds even when the engine runs flat out), and publishes an immutable Frame ~25 times per wall
// second. Recording (R) hands frames taken at exact times to a FrameSink.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "microbed/compare.hpp"
#include "microbed/engine.hpp"
#include "microbed/measure.hpp"
#include "microbed/session.hpp"
#include "microbed/tui/frame.hpp"
#include "microbed/tui/record.hpp"

namespace microbed::tui {

enum class Cmd {
  TogglePause,
  StepEvent,    // one event (pauses)
  StepCycle,    // to the next whole plate cycle (pauses)
  Gamma,        // value: additive change of Γ
  GScale,       // value: +1 next, -1 previous in {1, 1e-2, 1e-3, 1e-4}
  Law,          // value: +1 next, -1 previous law
  N,            // value: additive change of N
  Restitution,  // value: additive change of ε (r_c for the constant law)
  Tc,           // value: factor on t_c
  Speed,        // value: +1 faster, -1 slower through the speed ladder
  FlatOut,      // toggle as fast as possible
  ResetStats,
  NewSeed,
  Select,  // compare mode: value +1 next column, -1 previous (Tab / Shift-Tab)
  Record,  // start / stop recording (needs a FrameSink)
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
  double speed = 5;  // cycles per wall second; <= 0: as fast as possible
  bool paused = false;
  double publish_hz = 25;        // frames per wall second
  std::size_t trace_len = 1024;  // samples kept for the space-time strip
  std::size_t series_len = 600;  // points kept for the observables (decimated by 2 when full)
  // Compare mode: 2-4 laws (parse_compare), one column each; p.law is then ignored. Empty: one column.
  std::vector<CompareEntry> compare;
  double record_every = 0.1;        // cycles between recorded frames (R)
  std::shared_ptr<FrameSink> sink;  // where R records to (none: R says so)
};

// Pure helpers of the command rules (tested on their own).
double next_g_scale(double g, int dir);
Law next_law(Law law, int dir);
double next_speed(double speed, int dir);  // <= 0 is "flat out", the top of the ladder

class Simulator {
 public:
  using Clock = std::chrono::steady_clock;
  // Throws std::invalid_argument if p is invalid (the Engine does).
  Simulator(const Params& p, const SimOptions& o = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  void start();  // launch the thread
  void stop();   // ask it to finish and join (idempotent)
  void post(const Command& c);
  std::shared_ptr<const Frame> frame() const;

  // Without the thread (tests): process pending commands and run for about `wall_s` seconds.
  void run_for(double wall_s);

 private:
  // One column: its Session and the histories the dashboard plots.
  struct Col {
    CompareEntry entry;
    std::unique_ptr<Session> s;  // null: random:auto waiting for the VDRC column's PDF
    std::deque<TraceSample> trace;
    std::vector<SeriesPoint> series;
    std::uint64_t series_stride = 1, samples_since_reset = 0;
    std::uint64_t pdf_from = 0;  // random:auto: the VDRC r count its PDF was drawn from
    std::uint64_t rate_coll = 0;
    double coll_per_s = 0;
  };
  void loop();
  bool iterate(Clock::time_point now);  // one round; returns false when asked to quit
  void apply(const Command& c);
  void step_event();
  void set_speed(double speed);
  void select(int dir);
  void change_restitution(std::vector<Params>& ps, double delta);
  void change_law(std::vector<Params>& ps, int dir);
  void change(std::vector<Params> np, const std::string& what, bool restart_column);
  void reset_stats(const std::string& why);
  void record_sample(Col& c);
  void publish(Clock::time_point now);
  void say(const std::string& msg);
  Session& clock() const { return *cols_.front().s; }  // the first column (never random:auto)
  bool compare() const { return cols_.size() > 1; }
  std::vector<Params> all_params() const;
  void advance_all(double t);  // every running column to t (lock-step)
  void random_auto();          // start / re-draw random:auto from the VDRC column's PDF
  void toggle_record();
  bool record_due() const;
  bool take_record_frame();  // false: the sink is full
  ColumnFrame column_frame(const Col& c) const;

  SimOptions opt_;
  std::vector<Col> cols_;
  std::unique_ptr<LockStep> lock_;
  int selected_ = 0;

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
  double run_until_ = -1;  // >= 0: run flat out to this time, then pause
  double anchor_sim_ = 0;  // cycles
  Clock::time_point anchor_wall_;
  bool lagging_ = false;
  double chunk_ = 1e-3;  // cycles per advance_to_cycles call (adapted)
  std::string message_, error_;
  std::uint64_t message_id_ = 0, frame_id_ = 0, stats_epoch_ = 0;
  // Recording.
  bool recording_ = false;
  double rec_next_ = 0;  // cycles: time of the next recorded frame (rec_t0_ + index·every)
  double rec_t0_ = 0;
  std::uint64_t rec_index_ = 0;
  std::string rec_dir_;
  // Rates.
  double rate_cycles_ = 0;
  Clock::time_point rate_wall_, last_publish_;
  double cycles_per_s_ = 0;
};

}  // namespace microbed::tui
