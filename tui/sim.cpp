#include "microbed/tui/sim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "microbed/compare.hpp"
#include "microbed/law_table.hpp"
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
  const auto laws = law_table();
  const int n = static_cast<int>(laws.size());
  int k = 0;
  while (k < n && laws[static_cast<std::size_t>(k)].law != law) ++k;
  return laws[static_cast<std::size_t>(((k + dir) % n + n) % n)].law;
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

Simulator::Simulator(const Params& p, const SimOptions& o) : opt_(o) {
  std::vector<CompareEntry> entries = o.compare;
  if (entries.empty()) entries.push_back(CompareEntry{p.law, false});
  const std::vector<Params> ps = compare_params(p, entries);
  cols_.reserve(entries.size());  // the sample hooks hold references into cols_: it never reallocates
  for (std::size_t i = 0; i < entries.size(); ++i) {
    cols_.emplace_back();
    Col& c = cols_.back();
    c.entry = entries[i];
    if (c.entry.random_auto) continue;  // starts when the VDRC column has its PDF of r
    SessionOptions so;
    so.warm_up = false;  // a live column: measured from t = 0, every change restarts the statistics
    c.s = std::make_unique<Session>(ps[i], so);
    c.s->begin_measurement();
  }
  // The clock is the first column that runs from the start (random:auto never does).
  std::stable_partition(cols_.begin(), cols_.end(), [](const Col& c) { return c.s != nullptr; });
  for (Col& c : cols_)
    if (c.s) c.s->on_sample = [this, &c](const Session&) { record_sample(c); };
  if (compare()) lock_ = std::make_unique<LockStep>(static_cast<int>(cols_.size()));
  paused_ = o.paused;
  speed_ = o.speed;
  const auto now = Clock::now();
  anchor_wall_ = rate_wall_ = last_publish_ = now;
  anchor_sim_ = rate_cycles_ = clock().engine().time_cycles();
  if (compare()) {
    std::string names;
    for (const Col& c : cols_) names += (names.empty() ? "" : " | ") + c.entry.name();
    say("comparing " + names + ", N=" + std::to_string(p.n) + " - Tab selects a column, ? for keys");
  } else {
    say("started: " + std::string(law_name(p.law)) + ", N=" + std::to_string(p.n) + " - press ? for keys");
  }
  publish(now);
}

Simulator::~Simulator() {
  stop();
}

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

std::vector<Params> Simulator::all_params() const {
  std::vector<Params> ps;
  for (const Col& c : cols_) {
    if (c.s) {
      ps.push_back(c.s->params());
    } else {  // random:auto, waiting: the shared parameters with law random and no PDF yet
      Params p = clock().params();
      p.law = Law::Random;
      p.r_pdf.clear();
      p.r_pdf_edges.clear();
      p.r_pdf_density.clear();
      ps.push_back(p);
    }
  }
  return ps;
}

// After each of a Session's samples (on the thread stepping that column): its space-time trace and
// running-value series.
void Simulator::record_sample(Col& c) {
  const Engine& e = c.s->engine();
  ++c.samples_since_reset;
  TraceSample ts;
  ts.t_cycles = e.time_cycles();
  ts.time_s = e.time_s();
  ts.plate_z = e.plate_z();
  ts.plate_v = e.plate_v();
  e.state(ts.z, ts.v);
  c.trace.push_back(std::move(ts));
  // Keep the copy published 25 times a second small for big columns (~200k heights and velocities at most).
  const std::size_t cap = std::max<std::size_t>(
      64, std::min<std::size_t>(opt_.trace_len, 200000 / (std::max(e.n(), 1) * cols_.size())));
  while (c.trace.size() > cap) c.trace.pop_front();
  if (c.samples_since_reset % c.series_stride == 0) {
    const Observables o = c.s->observables();
    SeriesPoint sp;
    sp.t_cycles = e.time_cycles();
    sp.lambda = o.lambda;
    sp.lambda_err = o.lambda_err;
    sp.zbar = o.zbar;
    sp.zbar_err = o.zbar_err;
    sp.tau_d_f = o.tau_d_f;
    sp.tau_d_f_err_energy = std::fabs(sp.tau_d_f) * c.s->measurement().energy_rel_err();
    sp.tau_d_f_err = o.tau_d_f_err;
    sp.err_factor = c.s->measurement().error_correlation_factor(sp.tau_d_f);
    sp.err_known = c.s->measurement().error_correlation_known(sp.tau_d_f);
    c.series.push_back(sp);
    if (c.series.size() > opt_.series_len) {
      std::vector<SeriesPoint> kept;
      for (size_t k = 0; k < c.series.size(); k += 2) kept.push_back(c.series[k]);
      c.series = std::move(kept);
      c.series_stride *= 2;
    }
  }
}

void Simulator::reset_stats(const std::string& why) {
  for (Col& c : cols_) {
    if (c.s) c.s->reset_statistics();
    c.series.clear();
    c.series_stride = 1;
    c.samples_since_reset = 0;
  }
  ++stats_epoch_;
  char buf[64];
  std::snprintf(buf, sizeof buf, " - statistics restarted at t=%.1f cyc", clock().engine().time_cycles());
  say(why + buf + (compare() ? " (every column)" : ""));
}

// New parameters for every column (np[i] for column i); all statistics restart together.
void Simulator::change(std::vector<Params> np, const std::string& what, bool restart_column) {
  for (std::size_t i = 0; i < cols_.size(); ++i) {
    if (!cols_[i].s) continue;
    const auto problems = np[i].validate_all();
    if (!problems.empty()) {
      say("rejected (" + what + "): " + problems.front());
      return;
    }
  }
  const int n_before = clock().engine().n();
  std::size_t done = 0;
  try {
    for (; done < cols_.size(); ++done) {
      Col& c = cols_[done];
      if (!c.s) continue;
      if (c.entry.random_auto && restart_column) {  // a fresh VDRC column: wait for its PDF again
        c.s.reset();
        c.pdf_from = 0;
        continue;
      }
      c.s->reconfigure(np[done], restart_column);  // validates first: on a throw nothing has changed
    }
    if (restart_column || np.front().n != n_before) {
      for (Col& c : cols_) {
        c.trace.clear();
        c.rate_coll = c.s ? c.s->total_collisions() : 0;
      }
      anchor_sim_ = rate_cycles_ = clock().engine().time_cycles();
      anchor_wall_ = rate_wall_ = Clock::now();
    }
    error_.clear();
    reset_stats(what);
  } catch (const std::exception& ex) {
    // Only a column after the first can fail here (all were validated): say so, the rest are changed.
    say("rejected (" + what + "): " + ex.what() +
        (done > 0 ? " (for " + cols_[done].entry.name() + ")" : ""));
  }
}

void Simulator::advance_all(double t) {
  if (!compare()) {
    clock().advance_to(t);
    return;
  }
  std::vector<Session*> ptrs;
  for (Col& c : cols_) ptrs.push_back(c.s.get());
  lock_->advance_to(ptrs, t);
}

// random:auto (λ_rand made live): starts once the VDRC column has kRandomAutoMin values of r, drawing r from
// that column's running PDF; re-drawn each time that PDF has doubled (its own statistics restart then).
void Simulator::random_auto() {
  const Col* source = nullptr;
  for (const Col& c : cols_)
    if (c.s && !c.entry.random_auto && c.entry.law == Law::Vdrc) source = &c;
  if (!source) return;
  const Histogram& h = source->s->measurement().r_all;
  for (Col& c : cols_) {
    if (!c.entry.random_auto) continue;
    if (h.total < kRandomAutoMin || (c.s && h.total < 2 * c.pdf_from)) continue;
    Params p = source->s->params();
    if (!set_random_pdf(h, p)) continue;
    const double t = clock().engine().time_cycles();
    char buf[160];
    if (!c.s) {
      // A fresh column from the same initial state, run on to the others' time, then measured with them.
      SessionOptions so;
      so.warm_up = false;
      c.s = std::make_unique<Session>(p, so);
      c.s->begin_measurement();
      c.s->advance_to(t);
      c.s->reset_statistics();
      c.trace.clear();
      c.series.clear();
      c.series_stride = 1;
      c.samples_since_reset = 0;
      c.s->on_sample = [this, &c](const Session&) { record_sample(c); };
      c.rate_coll = c.s->total_collisions();
      std::snprintf(buf, sizeof buf,
                    "random:auto started at t=%.1f cyc: r drawn from the VDRC column's PDF (%llu values)", t,
                    static_cast<unsigned long long>(h.total));
    } else {
      c.s->reconfigure(p, false);
      c.series.clear();
      c.series_stride = 1;
      c.samples_since_reset = 0;
      std::snprintf(buf, sizeof buf,
                    "random:auto re-drawn at t=%.1f cyc from %llu VDRC values of r; its statistics restart",
                    t, static_cast<unsigned long long>(h.total));
    }
    c.pdf_from = h.total;
    say(buf);
  }
}

void Simulator::toggle_record() {
  if (!opt_.sink) {
    say("recording needs the renderer (this build has none)");
    return;
  }
  if (recording_) {
    recording_ = false;
    say(opt_.sink->end());
    return;
  }
  try {
    rec_dir_ = opt_.sink->begin(opt_.record_every);
  } catch (const std::exception& ex) {
    say(std::string("cannot record: ") + ex.what());
    return;
  }
  recording_ = true;
  rec_index_ = 0;
  rec_next_ = rec_t0_ = clock().engine().time_cycles();
  say("recording to " + rec_dir_ + " every " + fmt_num(opt_.record_every) + " cycles (R stops)");
}

bool Simulator::record_due() const {
  return recording_ && clock().engine().time_cycles() >= rec_next_ - 1e-12;
}

bool Simulator::take_record_frame() {
  RecordFrame rf;
  rf.index = rec_index_;
  for (const Col& c : cols_) {
    if (!c.s) continue;
    rf.snaps.push_back(c.s->snapshot());
    if (compare()) rf.labels.push_back(c.entry.name());
  }
  if (!opt_.sink->push(std::move(rf))) return false;
  ++rec_index_;
  rec_next_ = rec_t0_ + static_cast<double>(rec_index_) * opt_.record_every;
  return true;
}

// One event of the selected column; in compare mode the others are taken on to its time.
void Simulator::step_event() {
  paused_ = true;
  run_until_ = -1;
  if (!error_.empty()) return;
  try {
    Col& sel = cols_[static_cast<std::size_t>(selected_)].s ? cols_[static_cast<std::size_t>(selected_)]
                                                            : cols_.front();
    sel.s->step_event();
    if (compare()) advance_all(sel.s->engine().time_cycles());
  } catch (const std::exception& ex) {
    error_ = ex.what();
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "one event: t=%.6f cyc", clock().engine().time_cycles());
  say(buf);
}

void Simulator::set_speed(double speed) {
  speed_ = speed;
  anchor_sim_ = clock().engine().time_cycles();
  anchor_wall_ = Clock::now();
  lagging_ = false;
  say(speed_ > 0 ? "speed -> " + fmt_num(speed_) + " cycles per second"
                 : std::string("speed -> as fast as possible"));
}

void Simulator::select(int dir) {
  if (!compare()) {
    say("Tab selects a column in compare mode (explore --compare LAWS)");
    return;
  }
  const int k = static_cast<int>(cols_.size());
  selected_ = ((selected_ + dir) % k + k) % k;
  say("selected column " + std::to_string(selected_ + 1) + ": " +
      cols_[static_cast<std::size_t>(selected_)].entry.name() + " (l/L change its law)");
}

// ε (r_c for the constant law) by `delta`; in compare mode every column's r_c and ε together.
void Simulator::change_restitution(std::vector<Params>& ps, double delta) {
  const Params& p = ps.front();
  auto step = [&](double v, double lo) { return std::clamp(std::round((v + delta) * 1000) / 1000, lo, 1.0); };
  char buf[96];
  if (compare()) {
    const double rc = step(p.r_c, 0.0), eps = step(p.eps, 0.01);
    for (Params& q : ps) {
      q.r_c = rc;
      q.eps = eps;
    }
    std::snprintf(buf, sizeof buf, "r_c -> %.3f, eps -> %.3f", rc, eps);
  } else if (p.law == Law::Crc) {
    ps.front().r_c = step(p.r_c, 0.0);
    std::snprintf(buf, sizeof buf, "r_c -> %.3f", ps.front().r_c);
  } else {
    ps.front().eps = step(p.eps, 0.01);
    std::snprintf(buf, sizeof buf, "eps -> %.3f", ps.front().eps);
  }
  change(ps, buf, false);
}

// The selected column's law, one step in `dir`; in compare mode the laws stay distinct. Law random draws
// from that column's r histogram (skipped while it is empty).
void Simulator::change_law(std::vector<Params>& ps, int dir) {
  const std::size_t k = static_cast<std::size_t>(selected_);
  Col& col = cols_[k];
  Params& q = ps[k];
  auto used = [&](Law l) {
    for (std::size_t i = 0; i < cols_.size(); ++i)
      if (i != k && cols_[i].entry.law == l) return true;
    return false;
  };
  const Histogram* rh = col.s ? &col.s->measurement().r_all : nullptr;
  std::string skipped;
  const Law from = q.law;
  Law l = from;
  for (std::size_t tries = 0; tries < law_table().size(); ++tries) {
    l = next_law(l, dir);
    if (used(l)) continue;
    if (l == Law::Random && !(rh && set_random_pdf(*rh, q))) {
      skipped += "law " + std::string(law_name(l)) + " skipped (no r histogram yet); ";
      continue;
    }
    if (l == Law::Table && q.r_table_v.empty()) {
      skipped += "law " + std::string(law_name(l)) + " skipped (no --r-table); ";
      continue;
    }
    break;
  }
  if (l == from || used(l)) {
    say("no other law free for this column");
    return;
  }
  q.law = l;
  std::string what = skipped + "law -> " + std::string(law_name(l));
  if (l == Law::Random) what += " (P(r) from the current r histogram)";
  if (!col.s) {  // random:auto waiting: becomes an ordinary column of law l from the shared initial state
    SessionOptions so;
    so.warm_up = false;
    col.s = std::make_unique<Session>(q, so);
    col.s->begin_measurement();
    col.s->advance_to(clock().engine().time_cycles());
    col.s->on_sample = [this, &col](const Session&) { record_sample(col); };
  }
  col.entry = CompareEntry{l, false};
  if (compare()) what = col.entry.name() + " column: " + what;
  change(ps, what, false);
}

void Simulator::apply(const Command& c) {
  std::vector<Params> ps = all_params();
  auto each = [&](auto&& f) {
    for (Params& p : ps) f(p);
  };
  const Params& p = ps.front();
  char buf[96];
  switch (c.kind) {
    case Cmd::TogglePause:
      paused_ = !paused_;
      run_until_ = -1;
      anchor_sim_ = clock().engine().time_cycles();
      anchor_wall_ = Clock::now();
      say(paused_ ? "paused" : "running");
      break;
    case Cmd::StepEvent:
      step_event();
      break;
    case Cmd::StepCycle:
      paused_ = true;
      run_until_ = std::floor(clock().engine().time_cycles() + 1e-9) + 1.0;
      std::snprintf(buf, sizeof buf, "one cycle: to t=%.0f cyc", run_until_);
      say(buf);
      break;
    case Cmd::Gamma: {
      const double g = std::max(0.1, std::round((p.gamma + c.value) * 100) / 100);
      each([&](Params& q) { q.gamma = g; });
      std::snprintf(buf, sizeof buf, "Gamma -> %.2f", g);
      change(ps, buf, false);
      break;
    }
    case Cmd::GScale: {
      const double g = next_g_scale(p.g_scale, c.value >= 0 ? 1 : -1);
      each([&](Params& q) { q.g_scale = g; });
      std::string what = "g -> " + g_label(g) + " g0";
      // With the scaled rule t_c follows g (docs/PHYSICS.md): say so, with its new value.
      if (p.tc_rule == TcRule::Scaled) {
        Params q = p;
        q.g_scale = g;
        what += ", t_c -> " + fmt_num(q.tc_s(), 2) + " s (scaled)";
      }
      change(ps, what, false);
      break;
    }
    case Cmd::Law:
      change_law(ps, c.value >= 0 ? 1 : -1);
      break;
    case Cmd::N: {
      const int n = std::max(1, p.n + static_cast<int>(c.value));
      each([&](Params& q) { q.n = n; });
      change(ps, "N -> " + std::to_string(n), false);
      break;
    }
    case Cmd::Restitution:
      change_restitution(ps, c.value);
      break;
    case Cmd::Tc: {
      // From the t_c in force (scaled by default), fixed in seconds from then on.
      const double tc = std::clamp(p.tc_s() > 0 ? p.tc_s() * c.value : kTcRef, 1e-9, 1e-2);
      each([&](Params& q) { q.set_tc(tc); });
      change(ps, "t_c -> " + fmt_num(ps.front().tc_s(), 2) + " s", false);
      break;
    }
    case Cmd::Speed:
      set_speed(next_speed(speed_, c.value >= 0 ? 1 : -1));
      break;
    case Cmd::FlatOut:
      set_speed(speed_ > 0 ? 0.0 : opt_.speed > 0 ? opt_.speed : 5.0);
      break;
    case Cmd::ResetStats:
      reset_stats("reset");
      break;
    case Cmd::NewSeed: {
      const std::uint64_t seed = p.seed * 6364136223846793005ULL + 1442695040888963407ULL;
      each([&](Params& q) { q.seed = seed; });
      change(ps, "new seed " + std::to_string(seed % 100000) + "…: fresh column" + (compare() ? "s" : ""),
             true);
      break;
    }
    case Cmd::Select:
      select(c.value >= 0 ? 1 : -1);
      break;
    case Cmd::Record:
      toggle_record();
      break;
    case Cmd::Quit:
      break;
  }
}

ColumnFrame Simulator::column_frame(const Col& c) const {
  ColumnFrame cf;
  cf.label = c.entry.name();
  if (c.s) {
    cf.snap = c.s->snapshot();
  } else {
    cf.waiting = true;
    cf.snap.params = all_params()[static_cast<std::size_t>(&c - cols_.data())];
    cf.snap.t_cycles = clock().engine().time_cycles();
    std::uint64_t have = 0;
    for (const Col& o : cols_)
      if (o.s && o.entry.law == Law::Vdrc) have = o.s->measurement().r_all.total;
    cf.note = "waiting for " + std::to_string(kRandomAutoMin) + " VDRC values of r (" + std::to_string(have) +
              " so far)";
  }
  if (c.entry.random_auto && c.s) cf.note = "P(r) from " + std::to_string(c.pdf_from) + " VDRC values of r";
  cf.trace.assign(c.trace.begin(), c.trace.end());
  cf.series = c.series;
  cf.coll_per_s = c.coll_per_s;
  return cf;
}

void Simulator::publish(Clock::time_point now) {
  auto f = std::make_shared<Frame>();
  const double t = clock().engine().time_cycles();
  // Rates over the last >= 0.5 s of wall time (0 while paused).
  const double wall = std::chrono::duration<double>(now - rate_wall_).count();
  const bool idle = paused_ && run_until_ < 0;
  if (wall >= 0.5) {
    for (Col& c : cols_) {
      const std::uint64_t total = c.s ? c.s->total_collisions() : 0;
      c.coll_per_s = static_cast<double>(total - std::min(c.rate_coll, total)) / wall;
      c.rate_coll = total;
    }
    cycles_per_s_ = (t - rate_cycles_) / wall;
    rate_cycles_ = t;
    rate_wall_ = now;
  }
  const Col& sel = cols_[static_cast<std::size_t>(selected_)].s ? cols_[static_cast<std::size_t>(selected_)]
                                                                : cols_.front();
  f->snap = sel.s->snapshot();
  f->snap.collisions_per_s = idle ? 0.0 : sel.coll_per_s;
  f->trace.assign(sel.trace.begin(), sel.trace.end());
  f->series = sel.series;
  if (compare()) {
    for (const Col& c : cols_) {
      f->cols.push_back(column_frame(c));
      if (idle) f->cols.back().coll_per_s = 0;
    }
    f->selected = selected_;
  }
  f->stats_since_cycles = clock().stats_since_cycles();
  f->stats_epoch = stats_epoch_;
  f->p_diss = f->snap.power_diss;
  f->tc_fraction = f->snap.tc_fraction;
  f->paused = idle;
  f->speed = speed_;
  f->lagging = lagging_;
  f->cycles_per_s = f->paused ? 0.0 : cycles_per_s_;
  f->recording = recording_;
  f->rec_frames = opt_.sink ? opt_.sink->written() : 0;
  f->rec_dir = rec_dir_;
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
  if (recording_ && opt_.sink && !opt_.sink->error().empty()) {
    recording_ = false;
    say("recording stopped: " + opt_.sink->error() + "; " + opt_.sink->end());
    changed = true;
  }
  const bool running = error_.empty() && (!paused_ || run_until_ >= 0);
  if (running) {
    double target = std::numeric_limits<double>::infinity();
    if (run_until_ >= 0)
      target = run_until_;
    else if (speed_ > 0)
      target = anchor_sim_ + speed_ * std::chrono::duration<double>(now - anchor_wall_).count();
    const auto budget_end = now + kChunkBudget;
    const Engine& e = clock().engine();
    try {
      if (compare()) random_auto();
      // Chunks of simulated time (adapted to a few ms of wall time each), never past the next sample or
      // recorded frame: the Sessions sample on their grid on the way; every column reaches each chunk's end.
      while (e.time_cycles() < target && Clock::now() < budget_end) {
        if (record_due() && !take_record_frame()) break;  // the recorder is full: wait for it
        // One column: chunks end on the sample grid (as they always have). Several: each column samples on
        // its own thread inside the chunk, so a chunk may span many samples and the columns meet once per
        // chunk (~1 ms of work), not once per sample.
        double next = std::min(target, e.time_cycles() + chunk_);
        if (!compare()) next = std::min(next, clock().next_sample_time());
        if (recording_) next = std::min(next, rec_next_);
        const auto c0 = Clock::now();
        if (next >= e.time_cycles()) advance_all(next);
        const double used = std::chrono::duration<double>(Clock::now() - c0).count();
        if (used < 0.3e-3)
          chunk_ = std::min(chunk_ * 2, compare() ? 1e3 : 1.0);
        else if (used > 1.5e-3)
          chunk_ = std::max(chunk_ * 0.5, 1e-9);
      }
      if (record_due()) take_record_frame();
    } catch (const std::exception& ex) {
      error_ = ex.what();
      say("engine stopped: " + error_);
      paused_ = true;
      run_until_ = -1;
      changed = true;
    }
    if (run_until_ >= 0 && clock().engine().time_cycles() >= run_until_) {
      run_until_ = -1;
      paused_ = true;
      changed = true;
    }
    // Cannot keep up with the target speed: re-anchor instead of running behind forever.
    if (speed_ > 0 && run_until_ < 0 && std::isfinite(target)) {
      const double behind = target - clock().engine().time_cycles();
      if (behind > std::max(speed_ * 0.5, 0.05)) {
        lagging_ = true;
        anchor_sim_ = clock().engine().time_cycles();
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
      const double target =
          anchor_sim_ + speed_ * std::chrono::duration<double>(Clock::now() - anchor_wall_).count();
      idle = clock().engine().time_cycles() >= target;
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
  if (recording_ && opt_.sink) {  // quitting while recording: the recording ends complete
    recording_ = false;
    opt_.sink->end();
  }
}

void Simulator::run_for(double wall_s) {
  const auto end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wall_s));
  do {
    if (!iterate(Clock::now())) break;
  } while (Clock::now() < end);
  publish(Clock::now());
}

}  // namespace microbed::tui
