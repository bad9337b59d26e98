// `microbed run`: one parameter point with the paper's protocol.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "microbed/bench.hpp"
#include "microbed/cli.hpp"
#include "microbed/io.hpp"
#include "microbed/output.hpp"
#include "microbed/run.hpp"

namespace microbed {

namespace fs = std::filesystem;

Progress stderr_progress(const std::string& label) {
  const bool tty = isatty(STDERR_FILENO);
  auto last = std::make_shared<int>(-1);
  return [tty, last, label](double f, const char* phase) {
    const int pct = static_cast<int>(f * 100);
    if (tty) {
      if (pct == *last) return;
      *last = pct;
      const int w = 30, fill = static_cast<int>(f * w);
      std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %-8s", label.c_str(), fill, "##############################",
                   w - fill, "", pct, phase);
      if (pct >= 100) std::fputc('\n', stderr);
    } else {
      const int step = pct / 10 * 10;
      if (step == *last) return;
      *last = step;
      std::fprintf(stderr, "%s: %d%% (%s)\n", label.c_str(), step, phase);
    }
    std::fflush(stderr);
  };
}

void print_summary(std::FILE* out, const RunResult& r) {
  const Params& p = r.params;
  fmt::print(out, "microbed run: N = {}, law {}, Γ = {}, g = {} g0, A0 = {} d, t_c = {:.3g} s ({}), contact {}, seed {}\n",
             p.n, law_name(p.law), p.gamma, p.g_scale, p.a0, p.tc_s(), tc_rule_name(p.tc_rule),
             contact_name(p.contact), p.seed);
  fmt::print(out, "  f = {:.6g} Hz, ω = {:.6g} rad/s, A0ω = {:.4g} m/s, v_c = {:.4g} m/s, A0Γ = {:.4g} m\n", p.freq(),
             p.omega(), p.a0_m() * p.omega(), p.vc(), p.a0_gamma());
  fmt::print(out, "  protocol: warm-up {} collisions, then {} cycles, {} samples\n", r.warmup_collisions, p.cycles,
             r.samples);
  fmt::print(out, "  λ      = {:.5g} ± {:.2g}\n", r.lambda, r.lambda_err);
  fmt::print(out, "  Z̄      = {:.5g} ± {:.2g}   (⟨z_cm⟩ = {:.5g} d)\n", r.zbar, r.zbar_err, r.zcm_d);
  fmt::print(out, "  τ_D f  = {:.5g} ± {:.2g}   (⟨E⟩ = {:.4g} J/kg, P_diss = {:.4g} W/kg, P_in = {:.4g} W/kg)\n",
             r.tau_d_f, r.tau_d_f_err, r.mean_energy, r.power_diss, r.power_in);
  fmt::print(out, "  ⟨r⟩    = {:.5f} (pair {:.5f}, plate {:.5f})\n", r.mean_r, r.mean_r_pair, r.mean_r_plate);
  fmt::print(out, "  collisions {} (pair {}, plate {}, on resting stack {}), TC-elastic {:.2f}%, resting {}\n",
             r.collisions, r.pair_collisions, r.plate_collisions, r.stack_collisions, 100 * r.tc_elastic_fraction,
             r.resting_events);
  fmt::print(out, "  merges {}, contact time {:.2f}% of rod-time, contact-model share of the dissipation {:.2f}%\n",
             r.merges, 100 * r.contact_time_fraction, 100 * r.guard_dissipation_fraction);
  fmt::print(out, "  {:.3g} s simulated in {:.3g} s wall ({:.3g} collisions/s)\n", r.sim_time_s, r.wall_s,
             r.collisions_per_s);
}

int run_main(int argc, char** argv) {
  CLI::App app{"microbed run: one parameter point with the paper's protocol (docs/PHYSICS.md §5)", "microbed run"};
  cli::RunArgs args;
  cli::add_run_options(app, args);
  bool json = false, quiet = false;
  std::string out;
  app.add_flag("--json", json, "print exactly one JSON object with every observable on stdout");
  app.add_option("--out", out, "write summary.json, PDFs (CSV), the time series (CSV) and the r sequence (.npy) to DIR")
      ->type_name("DIR");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  bool out_given = false;
  app.get_option("--out")->each([&](const std::string&) { out_given = true; });
  if (auto rc = cli::parse(app, argc, argv, "run")) return *rc;
  return cli::guarded_main("run", [&] {
    if (out_given && out.empty()) throw cli::UsageError("--out '': needs a folder name");
    const Params p = cli::resolve(args);
    if (!out.empty()) {
      try {
        io::ensure_writable_dir(out);
      } catch (const std::exception& e) {
        throw cli::UsageError(fmt::format("--out {}: {}", out, e.what()));
      }
    }
    RunOptions opt;
    opt.keep_sequence = !out.empty();
    opt.keep_series = !out.empty();
    if (!quiet) opt.progress = stderr_progress("run");
    const RunResult r = run_protocol(p, opt);
    for (const auto& w : r.warnings) std::fprintf(stderr, "microbed run: warning: %s\n", w.c_str());
    if (!out.empty()) write_run_outputs(r, out);
    if (json)
      std::printf("%s\n", r.to_json().dump().c_str());
    else
      print_summary(stdout, r);
    if (!out.empty() && !json) std::printf("  outputs in %s/\n", out.c_str());
    return 0;
  });
}

}  // namespace microbed
