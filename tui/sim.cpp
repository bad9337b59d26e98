#include "microbed/tui/sim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "microbed/session.hpp"
#include "microbed/snapshot.hpp"
#include "microbed/tui/widgets.hpp"

namespace microbed::tui {

namespace {
constexpr auto kChunkBudget = std::chrono::microseconds(4000);  // wall time per round of chunks
}  // namespace

double next_g_scale(double g, int dir) {
  constexpr int n = static_cast<int>(std::size(kGScales));
  int best = 0;
  for (int k = 1; k < n; ++k)
    if (std::fabs(std::log10(kGScales[k] / g)) < std::fabs(std::log10(kGScales[best] / g))) best = k;
  // A value off the ladder moves to its nearest rung first.
  if (std::fabs(std::log10(kGScales[best] / g)) > 1e-9) return kGScales[best];
  return kGScales[((best + dir) % n + n) % n];
}

Law next_law(Law law, int dir) {
  constexpr int n = static_cast<int>(std::size(kAllLaws));
  int k = 0;
  while (k < n && kAllLaws[k] != law) ++k;
  return kAllLaws[((k + dir) % n + n) % n];
}

double next_speed(double speed, int dir) {
  constexpr int n = static_cast<int>(std::size(kSpeeds));
  if (speed <= 0) return dir > 0 ? 0.0 : kSpeeds[n - 1];
  int k = 0;
  for (int j = 0; j < n; ++j)
    if (std::fabs(std::log(kSpeeds[j] / speed)) < std::fabs(std::log(kSpeeds[k] / speed))) k = j;
  k += dir;
  if (k >= n) return 0.0;  // past the top: flat out
  return kSpeeds[std::max(k, 0)];
}

bool random_pdf_from(const Histogram& h, Params& p) {
  if (h.total == 0 || h.bins() == 0) return false;
  double sum = 0;
  for (double c : h.counts) sum += c;
  if (sum <= 0) return false;
  p.r_pdf.clear();
  p.r_pdf_edges.resize(static_cast<size_t>(h.bins() + 1));
  p.r_pdf_density.resize(static_cast<size_t>(h.bins()));
  for (int b = 0; b <= h.bins(); ++b) p.r_pdf_edges[static_cast<size_t>(b)] = h.lo + b * h.width();
  for (int b = 0; b < h.bins(); ++b)
    p.r_pdf_density[static_cast<size_t>(b)] = h.counts[static_cast<size_t>(b)] / (sum * h.width());
  return true;
}

Simulator::Simulator(const Params& p, const SimOptions& o) : opt_(o) {
  SessionOptions so;
  so.warm_up = false;  // a live column: measured from t = 0, every change restarts the statistics
  s_ = std::make_unique<Session>(p, so);
  s_->begin_measurement();
  s_->on_sample = [this](const Session&) { record_sample(); };
  paused_ = o.paused;
  speed_ = o.speed;
  const auto now = Clock::now();
  anchor_wall_ = rate_wall_ = last_publish_ = now;
  anchor_sim_ = rate_cycles_ = s_->engine().time_cycles();
  say("started: " + std::string(law_name(p.law)) + ", N=" + std::to_string(p.n) + " - press ? for keys");
  publish(now);
}

Simulator::~Simulator() { stop(); }

void Simulator::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { loop(); });
}

void Simulator::stop() {
  {
    std::lock_guard lk(mu_);
    quit_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Simulator::post(const Command& c) {
  {
    std::lock_guard lk(mu_);
    queue_.push_back(c);
  }
  cv_.notify_all();
}

std::shared_ptr<const Frame> Simulator::frame() const {
  std::lock_guard lk(mu_);
  return frame_;
}

void Simulator::say(const std::string& msg) {
  message_ = msg;
  ++message_id_;
}

// After each of the Session's samples: the space-time trace and the running-value series.
void Simulator::record_sample() {
  const Engine& e = s_->engine();
  ++samples_since_reset_;
  TraceSample ts;
  ts.t_cycles = e.time_cycles();
  ts.plate_z = e.plate_z();
  std::vector<double> v;
  e.state(ts.z, v);
  trace_.push_back(std::move(ts));
  // Keep the copy published 25 times a second small for big columns (~200k heights at most).
  const std::size_t cap = std::max<std::size_t>(64, std::min<std::size_t>(opt_.trace_len, 200000 / std::max(e.n(), 1)));
  while (trace_.size() > cap) trace_.pop_front();
  if (samples_since_reset_ % series_stride_ == 0) {
    const Observables o = s_->observables();
    SeriesPoint sp;
    sp.t_cycles = e.time_cycles();
    sp.lambda = o.lambda;
    sp.lambda_err = o.lambda_err;
    sp.zbar = o.zbar;
    sp.zbar_err = o.zbar_err;
    sp.tau_d_f = o.tau_d_f;
    sp.tau_d_f_err_energy = std::fabs(sp.tau_d_f) * s_->measurement().energy_rel_err();
    sp.tau_d_f_err = o.tau_d_f_err;
    sp.err_factor = s_->measurement().error_correlation_factor(sp.tau_d_f);
    series_.push_back(sp);
    if (series_.size() > opt_.series_len) {
      std::vector<SeriesPoint> kept;
      for (size_t k = 0; k < series_.size(); k += 2) kept.push_back(series_[k]);
      series_ = std::move(kept);
      series_stride_ *= 2;
    }
  }
}

void Simulator::reset_stats(const std::string& why) {
  s_->reset_statistics();
  series_.clear();
  series_stride_ = 1;
  samples_since_reset_ = 0;
  ++stats_epoch_;
  char buf[64];
  std::snprintf(buf, sizeof buf, " - statistics restarted at t=%.1f cyc", s_->engine().time_cycles());
  say(why + buf);
}

void Simulator::change(Params np, const std::string& what, bool restart_column) {
  const auto problems = np.validate_all();
  if (!problems.empty()) {
    say("rejected (" + what + "): " + problems.front());
    return;
  }
  const int n_before = s_->engine().n();
  try {
    s_->reconfigure(np, restart_column);  // validates first: on a throw nothing has changed
    if (restart_column || np.n != n_before) {
      trace_.clear();
      anchor_sim_ = rate_cycles_ = s_->engine().time_cycles();
      anchor_wall_ = rate_wall_ = Clock::now();
      rate_coll_ = s_->total_collisions();
    }
    error_.clear();
    reset_stats(what);
  } catch (const std::exception& ex) {
    say("rejected (" + what + "): " + ex.what());
  }
}

void Simulator::apply(const Command& c) {
  Params p = s_->params();
  char buf[96];
  switch (c.kind) {
    case Cmd::TogglePause:
      paused_ = !paused_;
      run_until_ = -1;
      anchor_sim_ = s_->engine().time_cycles();
      anchor_wall_ = Clock::now();
      say(paused_ ? "paused" : "running");
      break;
    case Cmd::StepEvent:
      paused_ = true;
      run_until_ = -1;
      if (error_.empty()) {
        try {
          s_->step_event();
        } catch (const std::exception& ex) {
          error_ = ex.what();
        }
        std::snprintf(buf, sizeof buf, "one event: t=%.6f cyc", s_->engine().time_cycles());
        say(buf);
      }
      break;
    case Cmd::StepCycle:
      paused_ = true;
      run_until_ = std::floor(s_->engine().time_cycles() + 1e-9) + 1.0;
      std::snprintf(buf, sizeof buf, "one cycle: to t=%.0f cyc", run_until_);
      say(buf);
      break;
    case Cmd::Gamma: {
      p.gamma = std::round((p.gamma + c.value) * 100) / 100;
      if (p.gamma < 0.1) p.gamma = 0.1;
      std::snprintf(buf, sizeof buf, "Gamma -> %.2f", p.gamma);
      change(p, buf, false);
      break;
    }
    case Cmd::GScale:
      p.g_scale = next_g_scale(p.g_scale, c.value >= 0 ? 1 : -1);
      change(p, "g -> " + g_label(p.g_scale) + " g0", false);
      break;
    case Cmd::Law: {
      const int dir = c.value >= 0 ? 1 : -1;
      p.law = next_law(p.law, dir);
      if (p.law == Law::Random && !random_pdf_from(s_->measurement().r_all, p)) {
        p.law = next_law(p.law, dir);
        change(p, "law random skipped (no r histogram yet); law -> " + std::string(law_name(p.law)), false);
        break;
      }
      std::string what = "law -> " + std::string(law_name(p.law));
      if (p.law == Law::Random) what += " (P(r) from the current r histogram)";
      change(p, what, false);
      break;
    }
    case Cmd::N:
      p.n = std::max(1, p.n + static_cast<int>(c.value));
      change(p, "N -> " + std::to_string(p.n), false);
      break;
    case Cmd::Restitution:
      if (p.law == Law::Crc) {
        p.r_c = std::clamp(std::round((p.r_c + c.value) * 1000) / 1000, 0.0, 1.0);
        std::snprintf(buf, sizeof buf, "r_c -> %.3f", p.r_c);
      } else {
        p.eps = std::clamp(std::round((p.eps + c.value) * 1000) / 1000, 0.01, 1.0);
        std::snprintf(buf, sizeof buf, "eps -> %.3f", p.eps);
      }
      change(p, buf, false);
      break;
    case Cmd::Tc:
      // From the t_c in force (scaled by default), fixed in seconds from then on.
      p.set_tc(std::clamp(p.tc_s() > 0 ? p.tc_s() * c.value : kTcRef, 1e-9, 1e-2));
      change(p, "t_c -> " + fmt_num(p.tc_s(), 2) + " s", false);
      break;
    case Cmd::Speed:
      speed_ = next_speed(speed_, c.value >= 0 ? 1 : -1);
      anchor_sim_ = s_->engine().time_cycles();
      anchor_wall_ = Clock::now();
      lagging_ = false;
      say(speed_ > 0 ? "speed -> " + fmt_num(speed_) + " cycles per second" : std::string("speed -> as fast as possible"));
      break;
    case Cmd::FlatOut:
      speed_ = speed_ > 0 ? 0.0 : opt_.speed > 0 ? opt_.speed : 5.0;
      anchor_sim_ = s_->engine().time_cycles();
      anchor_wall_ = Clock::now();
      lagging_ = false;
      say(speed_ > 0 ? "speed -> " + fmt_num(speed_) + " cycles per second" : std::string("speed -> as fast as possible"));
      break;
    case Cmd::ResetStats:
      reset_stats("reset");
      break;
    case Cmd::NewSeed:
      p.seed = p.seed * 6364136223846793005ULL + 1442695040888963407ULL;
      change(p, "new seed " + std::to_string(p.seed % 100000) + "…: fresh column", true);
      break;
    case Cmd::Quit:
      break;
  }
}

void Simulator::publish(Clock::time_point now) {
  auto f = std::make_shared<Frame>();
  f->snap = s_->snapshot();
  const double t = s_->engine().time_cycles();
  // Rates over the last >= 0.5 s of wall time (0 while paused).
  const double wall = std::chrono::duration<double>(now - rate_wall_).count();
  const std::uint64_t coll_total = s_->total_collisions();
  if (wall >= 0.5) {
    coll_per_s_ = static_cast<double>(coll_total - std::min(rate_coll_, coll_total)) / wall;
    cycles_per_s_ = (t - rate_cycles_) / wall;
    rate_coll_ = coll_total;
    rate_cycles_ = t;
    rate_wall_ = now;
  }
  f->snap.collisions_per_s = paused_ && run_until_ < 0 ? 0.0 : coll_per_s_;
  f->trace.assign(trace_.begin(), trace_.end());
  f->series = series_;
  f->stats_since_cycles = s_->stats_since_cycles();
  f->stats_epoch = stats_epoch_;
  f->p_diss = f->snap.power_diss;
  f->tc_fraction = f->snap.tc_fraction;
  f->paused = paused_ && run_until_ < 0;
  f->speed = speed_;
  f->lagging = lagging_;
  f->cycles_per_s = f->paused ? 0.0 : cycles_per_s_;
  f->message = message_;
  f->message_id = message_id_;
  f->frame_id = ++frame_id_;
  f->error = error_;
  last_publish_ = now;
  std::lock_guard lk(mu_);
  frame_ = std::move(f);
}

bool Simulator::iterate(Clock::time_point now) {
  std::deque<Command> cmds;
  {
    std::lock_guard lk(mu_);
    if (quit_) return false;
    cmds.swap(queue_);
  }
  bool changed = !cmds.empty();
  for (const auto& c : cmds) {
    if (c.kind == Cmd::Quit) return false;
    apply(c);
  }
  const bool running = error_.empty() && (!paused_ || run_until_ >= 0);
  if (running) {
    double target = std::numeric_limits<double>::infinity();
    if (run_until_ >= 0) target = run_until_;
    else if (speed_ > 0) target = anchor_sim_ + speed_ * std::chrono::duration<double>(now - anchor_wall_).count();
    const auto budget_end = now + kChunkBudget;
    const Engine& e = s_->engine();
    try {
      // Chunks of simulated time (adapted to a few ms of wall time each), never past the next sample:
      // the Session samples on its grid on the way.
      while (e.time_cycles() < target && Clock::now() < budget_end) {
        const double next = std::min({s_->next_sample_time(), target, e.time_cycles() + chunk_});
        const auto c0 = Clock::now();
        if (next >= e.time_cycles()) s_->advance_to(next);
        const double used = std::chrono::duration<double>(Clock::now() - c0).count();
        if (used < 0.3e-3) chunk_ = std::min(chunk_ * 2, 1.0);
        else if (used > 1.5e-3) chunk_ = std::max(chunk_ * 0.5, 1e-9);
      }
    } catch (const std::exception& ex) {
      error_ = ex.what();
      say("engine stopped: " + error_);
      paused_ = true;
      run_until_ = -1;
      changed = true;
    }
    if (run_until_ >= 0 && s_->engine().time_cycles() >= run_until_) {
      run_until_ = -1;
      paused_ = true;
      changed = true;
    }
    // Cannot keep up with the target speed: re-anchor instead of running behind forever.
    if (speed_ > 0 && run_until_ < 0 && std::isfinite(target)) {
      const double behind = target - s_->engine().time_cycles();
      if (behind > std::max(speed_ * 0.5, 0.05)) {
        lagging_ = true;
        anchor_sim_ = s_->engine().time_cycles();
        anchor_wall_ = Clock::now();
      } else if (behind <= 0) {
        lagging_ = false;
      }
    }
  }
  const auto after = Clock::now();
  const auto period = std::chrono::duration<double>(1.0 / opt_.publish_hz);
  if (changed || after - last_publish_ >= period) publish(after);
  return true;
}

void Simulator::loop() {
  for (;;) {
    const auto now = Clock::now();
    if (!iterate(now)) break;
    // Idle (paused, or caught up with the target speed): wait for a command or the next frame.
    const bool running = error_.empty() && (!paused_ || run_until_ >= 0);
    bool idle = !running;
    if (running && speed_ > 0 && run_until_ < 0) {
      const double target = anchor_sim_ + speed_ * std::chrono::duration<double>(Clock::now() - anchor_wall_).count();
      idle = s_->engine().time_cycles() >= target;
    }
    if (idle) {
      std::unique_lock lk(mu_);
      const auto until_publish = std::chrono::duration_cast<std::chrono::milliseconds>(
          last_publish_ + std::chrono::duration<double>(1.0 / opt_.publish_hz) - Clock::now());
      const auto wait = std::clamp(until_publish, std::chrono::milliseconds(1),
                                   std::chrono::milliseconds(running ? 2 : 20));
      cv_.wait_for(lk, wait, [this] { return quit_ || !queue_.empty(); });
    }
  }
}

void Simulator::run_for(double wall_s) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wall_s));
  do {
    if (!iterate(Clock::now())) break;
  } while (Clock::now() < end);
  publish(Clock::now());
}

}  // namespace microbed::tui
