#include "microbed/session.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace microbed {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
int grid_per_cycle(const Params& p) {
  return std::max(p.samples_per_cycle, 1);
}
}  // namespace

Session::Session(const Params& p, const SessionOptions& o) : opt_(o) {
  e_ = std::make_unique<Engine>(p);
  m_ = std::make_shared<Measurement>(e_->params(), o.keep_sequence, o.keep_series);
  warm_target_ = o.warm_up ? static_cast<std::uint64_t>(std::llround(p.warmup * p.n)) : 0;
  rate_wall_ = Clock::now();
}

bool Session::warm_up(std::uint64_t max_collisions) {
  if (measuring_) return true;
  const Counters& c = e_->counters();
  if (c.collisions >= warm_target_) {
    warm_done_ = c.collisions;
    return true;
  }
  const auto before = c.events;
  e_->advance_collisions(std::min(max_collisions, warm_target_ - c.collisions));
  warm_done_ = c.collisions;
  // Nothing left to happen (e.g. a resting column, Γ < 1): the warm-up is over.
  return c.events == before || c.collisions >= warm_target_;
}

void Session::begin_measurement() {
  if (measuring_) return;
  warm_done_ = e_->counters().collisions;
  // After a warm-up the measurement starts on the next whole cycle; a live column starts where it is.
  t0_ = opt_.warm_up ? std::ceil(e_->time_cycles()) : e_->time_cycles();
  if (opt_.warm_up) e_->advance_to_cycles(t0_);
  coll_base_ += e_->counters().collisions;
  e_->reset_counters();
  measuring_ = true;
  attach_observers();
  k_ = 0;
  stats_t0_s_ = e_->time_s();
  stats_t0_cycles_ = e_->time_cycles();
}

void Session::add_observer(CollisionObserver* o, bool during_warmup) {
  extra_.emplace_back(o, during_warmup);
  attach_observers();
}

void Session::attach_observers() {
  fanout_.to.clear();
  if (measuring_) fanout_.to.push_back(m_.get());
  for (const auto& [o, warm] : extra_)
    if (measuring_ || warm) fanout_.to.push_back(o);
  // One observer is the engine's own: no fan-out on the collision path unless there are several.
  e_->set_observer(fanout_.to.empty() ? nullptr : fanout_.to.size() == 1 ? fanout_.to.front() : &fanout_);
}

double Session::next_sample_time() const {
  return t0_ + static_cast<double>(k_) / grid_per_cycle(params());
}

void Session::advance_to(double t) {
  if (!measuring_) {
    e_->advance_to_cycles(t);
    return;
  }
  const int spc = grid_per_cycle(params());
  // The sample times are t0 + k/spc, each computed afresh (no accumulated rounding). A target on the
  // grid is reached by the sample's own advance: the engine is not called a second time for it.
  bool at_t = false;
  while (k_ < opt_.sample_limit) {
    const double ts = t0_ + static_cast<double>(k_) / spc;
    if (!(ts <= t)) break;
    e_->advance_to_cycles(ts);
    m_->sample(*e_);
    ++k_;
    at_t = ts == t;
    if (on_sample) on_sample(*this);
  }
  if (!at_t) e_->advance_to_cycles(t);
}

void Session::step_event() {
  e_->step();
  sync_grid();
}

void Session::sync_grid() {
  if (!measuring_) return;
  const double t = e_->time_cycles();
  if (t < t0_) t0_ = t;  // the column went back to t = 0
  const int spc = grid_per_cycle(params());
  k_ = static_cast<std::uint64_t>(std::max(0.0, std::ceil((t - t0_) * spc - 1e-9)));
}

void Session::reconfigure(const Params& p, bool restart_column) {
  const std::uint64_t before = e_->counters().collisions;
  e_->reconfigure(p);  // validates first: on a throw nothing has changed
  coll_base_ += before;
  e_->set_observer(nullptr);
  if (restart_column) e_->reset(p.seed);
  m_ = std::make_shared<Measurement>(e_->params(), opt_.keep_sequence, opt_.keep_series);
  attach_observers();
  rate_coll_ = total_collisions();
  rate_wall_ = Clock::now();
  reset_statistics();
}

void Session::reset_statistics() {
  coll_base_ += e_->counters().collisions;
  e_->reset_counters();
  m_->clear();
  stats_t0_s_ = e_->time_s();
  stats_t0_cycles_ = e_->time_cycles();
  sync_grid();
}

void Session::meter_rate() const {
  const auto now = Clock::now();
  const double wall = std::chrono::duration<double>(now - rate_wall_).count();
  if (wall < 0.5) return;
  const std::uint64_t total = total_collisions();
  coll_per_s_ = static_cast<double>(total - std::min(rate_coll_, total)) / wall;
  rate_coll_ = total;
  rate_wall_ = now;
}

Observables Session::observables(double duration_s) const {
  const Engine& e = *e_;
  const Measurement& m = *m_;
  const Params& p = e.params();
  const Counters& c = e.counters();
  Observables o;
  const double t_meas = duration_s >= 0 ? duration_s : e.time_s() - stats_t0_s_;
  o.duration_s = t_meas;
  o.samples = m.samples();
  o.collisions = c.collisions;
  o.lambda = m.lambda();
  o.lambda_err = m.lambda_err();
  o.zbar = m.zbar();
  o.zbar_err = m.zbar_err();
  o.zcm_d = m.zcm_d();
  o.mean_energy = m.mean_energy();
  o.power_diss = (c.d_pair + c.d_plate) / t_meas;
  o.power_in = e.plate_work() / t_meas;  // from the impulses: independent of every dissipation formula
  const double tau = o.power_diss > 0 ? o.mean_energy / o.power_diss : kNaN;
  o.tau_d_f = tau * p.freq();
  // Error of τ_D f = ⟨E⟩/P_diss f from the batch means of E and of the dissipation rate per sample
  // interval, taken together per batch (ratio_rel_error: their correlation is kept). Fallback when
  // there are too few batches: the error of ⟨E⟩ alone.
  o.tau_d_f_err = std::isfinite(m.tau_rel_err()) || o.mean_energy != 0
                      ? std::fabs(o.tau_d_f) * m.tau_rel_err_or_energy()
                      : 0;
  o.tc_elastic_fraction = c.collisions ? static_cast<double>(c.tc_elastic) / c.collisions : 0;
  o.contact_time_fraction = e.rest_time_rods() / (p.n * t_meas);
  const double d_total = c.d_pair + c.d_plate;
  o.lasting_engaged_fraction = std::min(1.0, c.lasting_time_s / t_meas);
  o.guard_dissipation_fraction = d_total > 0 ? (c.d_merge + c.d_rest + c.d_stack) / d_total : 0;
  return o;
}

namespace {
void add_warnings(RunResult& res, const Counters& c, const Params& p) {
  const double d_total = c.d_pair + c.d_plate;
  if (res.guard_dissipation_fraction > 0.05)
    res.warnings.push_back(
        fmt::format("{:.1f}% of the dissipated energy went through the contact model (merges {:.1f}%, "
                    "landings that came to "
                    "rest {:.1f}%, bounces on the resting stack {:.1f}%; contact model {}, t_c = {:.3g} s): "
                    "the result is "
                    "partly the contact model's, not the restitution law's",
                    100 * res.guard_dissipation_fraction, 100 * c.d_merge / d_total, 100 * c.d_rest / d_total,
                    100 * c.d_stack / d_total, contact_name(p.contact), p.tc_s()));
  if (res.tc_elastic_fraction > 0.2)
    res.warnings.push_back(
        fmt::format("{:.1f}% of the collisions came within t_c = {:.3g} s of the previous one (the TC "
                    "guard's case; contact "
                    "model {}): the result is set by the guard, not by the restitution law",
                    100 * res.tc_elastic_fraction, p.tc_s(), contact_name(p.contact)));
  if (res.contact_time_fraction > 0.2)
    res.warnings.push_back(
        fmt::format("rods spent {:.1f}% of the time in resting contact on the plate: the contact model sets "
                    "much of the result",
                    100 * res.contact_time_fraction));
  if (c.collisions > 0 && c.resting > 0.2 * c.collisions)
    res.warnings.push_back(
        fmt::format("{:.1f}% of the collisions ended in resting contact", 100.0 * c.resting / c.collisions));
  if (c.collisions == 0) res.warnings.push_back("no collision during the measurement");
  // Batch-means error bars assume batches longer than the correlation time; the column's state (E, λ,
  // Z̄) relaxes over ~τ_D, which for near-elastic laws is longer than the batches of a paper-protocol run.
  // (τ_D f's paired error has a second, opposite bias in short runs: docs/REPRODUCTION.md, "Per-run error".)
  if (res.error_correlation_factor >= kErrorCorrelationWarn)
    res.warnings.push_back(fmt::format(
        "the error bars of λ and Z̄ are probably {:.1f}× too small (τ_D f's can be off either way): their "
        "batches ({:.3g} cycles) are not much longer than τ_D f = {:.3g} cycles, over which the column's "
        "state "
        "stays correlated; measure for ≥ {:.3g} cycles (--cycles), or use the scatter over seeds",
        res.error_correlation_factor, res.batch_cycles, res.tau_d_f, 100 * res.tau_d_f));
}
}  // namespace

RunResult Session::result(double wall_s) const {
  const Engine& e = *e_;
  const Params& p = e.params();
  const Counters& c = e.counters();
  const Measurement& m = *m_;
  const Observables o = observables(p.cycles * p.period());
  RunResult res;
  res.params = p;
  res.measurement = m_;
  res.warmup_collisions = warm_done_;
  res.lambda = o.lambda;
  res.lambda_err = o.lambda_err;
  res.zbar = o.zbar;
  res.zbar_err = o.zbar_err;
  res.zcm_d = o.zcm_d;
  res.mean_energy = o.mean_energy;
  res.power_diss = o.power_diss;
  res.power_in = o.power_in;
  res.plate_work = e.plate_work();
  res.ledger_residual = e.ledger_residual();
  res.tau_d_f = o.tau_d_f;
  res.tau_d_f_err = o.tau_d_f_err;
  const double nb = static_cast<double>(m.r_all.total);
  res.mean_r = nb > 0 ? m.sum_r / nb : kNaN;
  res.mean_r_pair = m.n_pair ? m.sum_r_pair / m.n_pair : kNaN;
  res.mean_r_plate = m.n_plate ? m.sum_r_plate / m.n_plate : kNaN;
  res.collisions = c.collisions;
  res.pair_collisions = c.pair;
  res.plate_collisions = c.plate;
  res.stack_collisions = c.stack;
  res.tc_elastic = c.tc_elastic;
  res.resting_events = c.resting;
  res.merges = c.sticky;
  res.tc_elastic_fraction = o.tc_elastic_fraction;
  res.contact_time_fraction = o.contact_time_fraction;
  res.samples = m.samples();
  res.sim_time_s = e.time_s();
  res.wall_s = wall_s;
  res.collisions_per_s = wall_s > 0 ? (warm_done_ + c.collisions) / wall_s : 0;
  res.worst_ledger_error = e.worst_ledger_error();
  res.lasting_engaged_fraction = o.lasting_engaged_fraction;
  res.lasting_switched_on = c.lasting_on;
  res.lasting_switched_off = c.lasting_off;
  res.d_merge = c.d_merge;
  res.d_rest = c.d_rest;
  res.d_stack = c.d_stack;
  res.guard_dissipation_fraction = o.guard_dissipation_fraction;
  res.batch_cycles = m.batch_cycles();
  res.error_correlation_factor = m.error_correlation_factor(res.tau_d_f);
  add_warnings(res, c, p);
  return res;
}

Snapshot Session::snapshot() const {
  Snapshot s = make_snapshot(*e_, m_.get());
  const Observables o = observables();
  s.tau_d_f = o.samples > 0 ? o.tau_d_f : kNaN;
  s.tau_d_f_err = o.samples > 0 ? o.tau_d_f_err : kNaN;
  s.power_diss = o.duration_s > 0 ? o.power_diss : kNaN;
  s.tc_fraction = o.tc_elastic_fraction;
  s.guard_dissipation_fraction = o.guard_dissipation_fraction;
  s.contact_time_fraction = o.duration_s > 0 ? o.contact_time_fraction : 0;
  s.lasting_engaged_fraction = o.duration_s > 0 ? o.lasting_engaged_fraction : 0;
  if (o.samples > 0 && m_->error_correlation_known(o.tau_d_f))
    s.err_factor = m_->error_correlation_factor(o.tau_d_f);
  meter_rate();
  s.collisions_per_s = coll_per_s_;
  return s;
}

}  // namespace microbed
