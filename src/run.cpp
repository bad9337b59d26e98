#include "microbed/run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "microbed/options.hpp"
#include "microbed/session.hpp"

namespace microbed {

nlohmann::json params_to_json(const Params& p) {
  nlohmann::json j;
  // Every run option under its key (the option table), then what the options imply.
  for (const cli::RunOption& o : cli::run_options())
    if (nlohmann::json v = o.to_json(p); !v.is_null()) j[cli::json_key(o.name)] = std::move(v);
  j["tc_rule"] = std::string(tc_rule_name(p.tc_rule));
  if (p.law == Law::Random) j["r_pdf_bins"] = p.r_pdf_density.size();
  if (p.law == Law::Table) {
    j["r_table_rows"] = p.r_table_v.size();
    j["r_table_hash"] = p.r_table_hash;  // FNV-1a 64 of the file's bytes
  }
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
  auto num = [](double x) -> nlohmann::json {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
  };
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
  j["lasting_switched_on"] = lasting_switched_on;
  j["lasting_switched_off"] = lasting_switched_off;
  j["dissipation_merge"] = num(d_merge);
  j["dissipation_rest"] = num(d_rest);
  j["dissipation_stack"] = num(d_stack);
  j["samples"] = samples;
  j["warmup_collisions"] = warmup_collisions;
  j["sim_time_s"] = num(sim_time_s);
  j["wall_s"] = num(wall_s);
  j["collisions_per_s"] = num(collisions_per_s);
  j["worst_ledger_error"] = num(worst_ledger_error);
  j["plate_work"] = num(plate_work);
  j["ledger_residual"] = num(ledger_residual);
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
  SessionOptions so;
  so.keep_sequence = opt.keep_sequence;
  so.keep_series = opt.keep_series;
  Session s(p, so);
  return continue_protocol(s, opt);
}

RunResult continue_protocol(Session& s, const RunOptions& opt) {
  const Params& p = s.params();
  const auto t_wall0 = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  };
  auto check_wall = [&] {
    if (p.max_wall_s > 0 && wall() > p.max_wall_s)
      throw std::runtime_error(fmt::format("run exceeded its wall-time limit of {} s", p.max_wall_s));
  };
  const auto total = static_cast<std::uint64_t>(std::llround(p.cycles * p.samples_per_cycle));
  s.set_sample_limit(total);
  for (const auto& [o, warm] : opt.observers) s.add_observer(o, warm);
  if (opt.on_sample) s.on_sample = opt.on_sample;
  const auto stopped = [&] { return opt.stop && opt.stop(); };
  // Checkpoints: only read the Session (the run is the same with or without them).
  const bool periodic = opt.checkpoint && opt.checkpoint_every > 0;
  double next_checkpoint = 0;
  const auto checkpoint_due = [&] {
    if (!periodic || s.engine().time_cycles() < next_checkpoint) return;
    opt.checkpoint(s);
    next_checkpoint =
        (std::floor(s.engine().time_cycles() / opt.checkpoint_every) + 1) * opt.checkpoint_every;
  };
  checkpoint_due();

  if (!s.measuring()) {
    // 1. Warm-up: warmup·N collisions, in chunks (progress, wall limit).
    const std::uint64_t warm = s.warmup_target();
    const std::uint64_t chunk = std::max<std::uint64_t>(1, std::min<std::uint64_t>(warm / 50 + 1, 1'000'000));
    while (!s.warm_up(chunk)) {
      if (opt.progress) opt.progress(0.2 * static_cast<double>(s.warmup_collisions()) / warm, "warmup");
      check_wall();
      if (stopped()) {
        RunResult r = s.result(wall());
        r.stopped = true;
        return r;
      }
      checkpoint_due();
    }
    // 2. To the next whole plate cycle.
    s.begin_measurement();
  }
  // 3. Measure for T cycles on the sample grid (from the grid index reached: 0 unless resumed).
  const double start = s.measure_start();
  const std::uint64_t report_every = std::max<std::uint64_t>(1, total / 100);
  const bool may_stop = static_cast<bool>(opt.stop);
  for (std::uint64_t k = s.grid_index(); k < total; ++k) {
    s.advance_to(start + static_cast<double>(k) / p.samples_per_cycle);
    if (k % report_every == 0) {
      if (opt.progress) opt.progress(0.2 + 0.8 * static_cast<double>(k) / total, "measure");
      check_wall();
    }
    if (may_stop && opt.stop()) {
      RunResult r = s.result(wall());
      r.stopped = true;
      return r;
    }
    checkpoint_due();
  }
  if (opt.checkpoint) opt.checkpoint(s);
  s.advance_to(start + p.cycles);
  return s.result(wall());
}

}  // namespace microbed
