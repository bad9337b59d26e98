#include "microbed/run.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

namespace microbed {

nlohmann::json params_to_json(const Params& p) {
  nlohmann::json j;
  j["n"] = p.n;
  j["law"] = std::string(law_name(p.law));
  j["r"] = p.r_c;
  j["eps"] = p.eps;
  j["vc"] = p.vc();
  j["gamma"] = p.gamma;
  j["g_scale"] = p.g_scale;
  j["a0"] = p.a0;
  j["cycles"] = p.cycles;
  j["warmup"] = p.warmup;
  j["samples_per_cycle"] = p.samples_per_cycle;
  j["tc"] = p.tc_s();  // the t_c in force, s
  j["tc_rule"] = std::string(tc_rule_name(p.tc_rule));
  j["seed"] = p.seed;
  j["contact"] = std::string(contact_name(p.contact));
  if (p.contact == Contact::Lasting) {
    j["lasting_span"] = p.lasting_span;
    j["lasting_count"] = p.lasting_count;
    j["lasting_rate"] = p.lasting_rate;
    j["lasting_off_rate"] = p.lasting_off_rate;
  }
  j["resting"] = p.resting == Resting::Tc ? "tc" : "off";
  j["fast_math"] = p.fast_math;
  if (!p.r_pdf.empty()) j["r_pdf"] = p.r_pdf;
  if (p.law == Law::Random) j["r_pdf_bins"] = p.r_pdf_density.size();
  j["r_bins"] = p.r_bins;
  j["v_bins"] = p.v_bins;
  j["v_range"] = p.v_range;
  j["validate"] = p.validate;
  // Derived.
  j["d_m"] = kD;
  j["g0"] = kG0;
  j["g"] = p.g();
  j["a0_m"] = p.a0_m();
  j["omega"] = p.omega();
  j["f"] = p.freq();
  j["period_s"] = p.period();
  j["v_c"] = p.vc();
  j["a0_omega"] = p.a0_m() * p.omega();
  j["a0_gamma_m"] = p.a0_gamma();
  j["v_pdf_range"] = v_pdf_range(p);  // ± half-width of the velocity PDF actually used, m/s
  return j;
}

nlohmann::json RunResult::to_json() const {
  nlohmann::json j;
  auto num = [](double x) -> nlohmann::json { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  j["lambda"] = num(lambda);
  j["lambda_err"] = num(lambda_err);
  j["zbar"] = num(zbar);
  j["zbar_err"] = num(zbar_err);
  j["zcm_d"] = num(zcm_d);
  j["tau_d_f"] = num(tau_d_f);
  j["tau_d_f_err"] = num(tau_d_f_err);
  j["mean_energy"] = num(mean_energy);
  j["power_in"] = num(power_in);
  j["power_diss"] = num(power_diss);
  j["mean_r"] = num(mean_r);
  j["mean_r_pair"] = num(mean_r_pair);
  j["mean_r_plate"] = num(mean_r_plate);
  j["collisions"] = collisions;
  j["pair_collisions"] = pair_collisions;
  j["plate_collisions"] = plate_collisions;
  j["stack_collisions"] = stack_collisions;
  j["tc_elastic"] = tc_elastic;
  j["tc_elastic_fraction"] = num(tc_elastic_fraction);
  j["resting_events"] = resting_events;
  j["merges"] = merges;
  j["contact_time_fraction"] = num(contact_time_fraction);
  j["guard_dissipation_fraction"] = num(guard_dissipation_fraction);
  j["lasting_engaged_fraction"] = num(lasting_engaged_fraction);
  j["dissipation_merge"] = num(d_merge);
  j["dissipation_rest"] = num(d_rest);
  j["dissipation_stack"] = num(d_stack);
  j["samples"] = samples;
  j["warmup_collisions"] = warmup_collisions;
  j["sim_time_s"] = num(sim_time_s);
  j["wall_s"] = num(wall_s);
  j["collisions_per_s"] = num(collisions_per_s);
  j["worst_ledger_error"] = num(worst_ledger_error);
  j["batch_cycles"] = num(batch_cycles);
  j["error_correlation_factor"] = num(error_correlation_factor);
  if (measurement) {
    const Measurement& m = *measurement;
    j["mean_energy_err"] = num(m.energy_err());
    j["power_diss_err"] = num(m.power_diss_err());
    // The error τ_D f had before P_diss's error was included (⟨E⟩'s error alone), for comparison.
    j["tau_d_f_err_energy_only"] = num(std::fabs(tau_d_f) * m.energy_rel_err());
    j["energy_diss_batch_correlation"] = num(m.energy_diss_correlation());
    j["v_out_of_range_fraction"] = num(m.v_out_of_range_fraction());
    j["v_min"] = num(m.v_min);
    j["v_max"] = num(m.v_max);
    // Half-width of the velocity PDF's final range (the automatic range grows to hold every velocity).
    j["v_pdf_range_used"] = num(m.v_hist.hi);
  }
  j["warnings"] = warnings;
  j["params"] = params_to_json(params);
  j["version"] = MICROBED_VERSION;
  return j;
}

RunResult run_protocol(const Params& p, const RunOptions& opt) {
  const auto t_wall0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count(); };
  auto check_wall = [&] {
    if (p.max_wall_s > 0 && wall() > p.max_wall_s)
      throw std::runtime_error(fmt::format("run exceeded its wall-time limit of {} s", p.max_wall_s));
  };
  Engine e(p);
  RunResult res;
  res.params = p;
  auto m = std::make_shared<Measurement>(p, opt.keep_sequence, opt.keep_series);
  res.measurement = m;

  // 1. Warm-up: warmup·N collisions, in chunks (progress, wall limit).
  const auto warm = static_cast<std::uint64_t>(std::llround(p.warmup * p.n));
  const std::uint64_t chunk = std::max<std::uint64_t>(1, std::min<std::uint64_t>(warm / 50 + 1, 1'000'000));
  while (e.counters().collisions < warm) {
    const auto before = e.counters().events;
    e.advance_collisions(std::min(chunk, warm - e.counters().collisions));
    if (e.counters().events == before) break;  // nothing left to happen (e.g. a resting column, Γ < 1)
    if (opt.progress) opt.progress(0.2 * static_cast<double>(e.counters().collisions) / warm, "warmup");
    check_wall();
  }
  res.warmup_collisions = e.counters().collisions;
  const std::uint64_t warm_coll = e.counters().collisions;

  // 2. To the next whole plate cycle; 3. measure for T cycles.
  const double start = std::ceil(e.time_cycles());
  e.advance_to_cycles(start);
  e.reset_counters();
  e.set_observer(m.get());
  const auto total = static_cast<std::uint64_t>(std::llround(p.cycles * p.samples_per_cycle));
  const std::uint64_t report_every = std::max<std::uint64_t>(1, total / 100);
  for (std::uint64_t k = 0; k < total; ++k) {
    e.advance_to_cycles(start + static_cast<double>(k) / p.samples_per_cycle);
    m->sample(e);
    if (k % report_every == 0) {
      if (opt.progress) opt.progress(0.2 + 0.8 * static_cast<double>(k) / total, "measure");
      check_wall();
    }
  }
  e.advance_to_cycles(start + p.cycles);
  e.set_observer(nullptr);

  const Counters& c = e.counters();
  const double t_meas = p.cycles * p.period();
  res.lambda = m->lambda();
  res.lambda_err = m->lambda_err();
  res.zbar = m->zbar();
  res.zbar_err = m->zbar_err();
  res.zcm_d = m->zcm_d();
  res.mean_energy = m->mean_energy();
  res.power_diss = (c.d_pair + c.d_plate) / t_meas;
  res.power_in = (e.plate_work_net() + c.d_plate) / t_meas;
  const double tau = res.power_diss > 0 ? res.mean_energy / res.power_diss : std::nan("");
  res.tau_d_f = tau * p.freq();
  // Error of τ_D f = ⟨E⟩/P_diss f from the batch means of E and of the dissipation rate per sample
  // interval, taken together per batch (ratio_rel_error: their correlation is kept). Fallback when
  // there are too few batches: the error of ⟨E⟩ alone.
  res.tau_d_f_err = std::isfinite(m->tau_rel_err()) || res.mean_energy != 0
                        ? std::fabs(res.tau_d_f) * m->tau_rel_err_or_energy()
                        : 0;
  const double nb = static_cast<double>(m->r_all.total);
  res.mean_r = nb > 0 ? m->sum_r / nb : std::nan("");
  res.mean_r_pair = m->n_pair ? m->sum_r_pair / m->n_pair : std::nan("");
  res.mean_r_plate = m->n_plate ? m->sum_r_plate / m->n_plate : std::nan("");
  res.collisions = c.collisions;
  res.pair_collisions = c.pair;
  res.plate_collisions = c.plate;
  res.stack_collisions = c.stack;
  res.tc_elastic = c.tc_elastic;
  res.resting_events = c.resting;
  res.merges = c.sticky;
  res.tc_elastic_fraction = c.collisions ? static_cast<double>(c.tc_elastic) / c.collisions : 0;
  res.contact_time_fraction = e.rest_time_rods() / (p.n * t_meas);
  res.samples = m->samples();
  res.sim_time_s = e.time_s();
  res.wall_s = wall();
  res.collisions_per_s = res.wall_s > 0 ? (warm_coll + c.collisions) / res.wall_s : 0;
  res.worst_ledger_error = e.worst_ledger_error();
  const double d_total = c.d_pair + c.d_plate;
  res.lasting_engaged_fraction = std::min(1.0, c.lasting_time_s / t_meas);
  res.d_merge = c.d_merge;
  res.d_rest = c.d_rest;
  res.d_stack = c.d_stack;
  res.guard_dissipation_fraction = d_total > 0 ? (c.d_merge + c.d_rest + c.d_stack) / d_total : 0;
  if (res.guard_dissipation_fraction > 0.05)
    res.warnings.push_back(fmt::format(
        "{:.1f}% of the dissipated energy went through the contact model (merges {:.1f}%, landings that came to "
        "rest {:.1f}%, bounces on the resting stack {:.1f}%; contact model {}, t_c = {:.3g} s): the result is "
        "partly the contact model's, not the restitution law's",
        100 * res.guard_dissipation_fraction, 100 * c.d_merge / d_total, 100 * c.d_rest / d_total,
        100 * c.d_stack / d_total, contact_name(p.contact), p.tc_s()));
  if (res.tc_elastic_fraction > 0.2)
    res.warnings.push_back(fmt::format(
        "{:.1f}% of the collisions came within t_c = {:.3g} s of the previous one (the TC guard's case; contact "
        "model {}): the result is set by the guard, not by the restitution law",
        100 * res.tc_elastic_fraction, p.tc_s(), contact_name(p.contact)));
  if (res.contact_time_fraction > 0.2)
    res.warnings.push_back(fmt::format(
        "rods spent {:.1f}% of the time in resting contact on the plate: the contact model sets much of the result",
        100 * res.contact_time_fraction));
  if (c.collisions > 0 && c.resting > 0.2 * c.collisions)
    res.warnings.push_back(fmt::format("{:.1f}% of the collisions ended in resting contact",
                                       100.0 * c.resting / c.collisions));
  if (c.collisions == 0) res.warnings.push_back("no collision during the measurement");
  // Batch-means error bars assume batches longer than the correlation time; the column's state (E, λ,
  // Z̄) relaxes over ~τ_D, which for near-elastic laws is longer than the batches of a paper-protocol run.
  // (τ_D f's paired error has a second, opposite bias in short runs: docs/REPRODUCTION.md, "Per-run error".)
  res.batch_cycles = m->batch_cycles();
  res.error_correlation_factor = m->error_correlation_factor(res.tau_d_f);
  if (res.error_correlation_factor >= kErrorCorrelationWarn)
    res.warnings.push_back(fmt::format(
        "the error bars of λ and Z̄ are probably {:.1f}× too small (τ_D f's can be off either way): their "
        "batches ({:.3g} cycles) are not much longer than τ_D f = {:.3g} cycles, over which the column's state "
        "stays correlated; measure for ≥ {:.3g} cycles (--cycles), or use the scatter over seeds",
        res.error_correlation_factor, res.batch_cycles, res.tau_d_f, 100 * res.tau_d_f));
  return res;
}

}  // namespace microbed
