// `microbed run`: one parameter point with the paper's protocol.
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/checkpoint.hpp"
#include "microbed/export.hpp"
#include "microbed/io.hpp"
#include "microbed/output.hpp"
#include "microbed/run.hpp"
#include "microbed/session.hpp"
#include "microbed/stop_signals.hpp"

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
  fmt::print(out,
             "microbed run: N = {}, law {}, Γ = {}, g = {} g0, A0 = {} d, t_c = {:.3g} s ({}), contact {}, "
             "seed {}\n",
             p.n, law_name(p.law), p.gamma, p.g_scale, p.a0, p.tc_s(), tc_rule_name(p.tc_rule),
             contact_name(p.contact), p.seed);
  fmt::print(out, "  f = {:.6g} Hz, ω = {:.6g} rad/s, A0ω = {:.4g} m/s, v_c = {:.4g} m/s, A0Γ = {:.4g} m\n",
             p.freq(), p.omega(), p.a0_m() * p.omega(), p.vc(), p.a0_gamma());
  fmt::print(out, "  protocol: warm-up {} collisions, then {} cycles, {} samples\n", r.warmup_collisions,
             p.cycles, r.samples);
  fmt::print(out, "  λ      = {:.5g} ± {:.2g}\n", r.lambda, r.lambda_err);
  fmt::print(out, "  Z̄      = {:.5g} ± {:.2g}   (⟨z_cm⟩ = {:.5g} d)\n", r.zbar, r.zbar_err, r.zcm_d);
  fmt::print(out,
             "  τ_D f  = {:.5g} ± {:.2g}   (⟨E⟩ = {:.4g} J/kg, P_diss = {:.4g} W/kg, P_in = {:.4g} W/kg)\n",
             r.tau_d_f, r.tau_d_f_err, r.mean_energy, r.power_diss, r.power_in);
  fmt::print(out, "  ⟨r⟩    = {:.5f} (pair {:.5f}, plate {:.5f})\n", r.mean_r, r.mean_r_pair, r.mean_r_plate);
  fmt::print(out,
             "  collisions {} (pair {}, plate {}, on resting stack {}), TC-elastic {:.2f}%, resting {}\n",
             r.collisions, r.pair_collisions, r.plate_collisions, r.stack_collisions,
             100 * r.tc_elastic_fraction, r.resting_events);
  fmt::print(
      out, "  merges {}, contact time {:.2f}% of rod-time, contact-model share of the dissipation {:.2f}%\n",
      r.merges, 100 * r.contact_time_fraction, 100 * r.guard_dissipation_fraction);
  fmt::print(out, "  {:.3g} s simulated in {:.3g} s wall ({:.3g} collisions/s)\n", r.sim_time_s, r.wall_s,
             r.collisions_per_s);
}

namespace {
std::string command_line(int argc, char** argv) {
  std::string s = "microbed";
  for (int i = 0; i < argc; ++i) s += " " + std::string(argv[i]);
  return s;
}

bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

struct ExportArgs {
  std::string trajectory, events;
  double trajectory_every = 0;  // 0: every sample
  bool every_given = false;
  long long events_max = 10'000'000;
  bool events_warmup = false;
};

void add_export_options(CLI::App& app, ExportArgs& x) {
  app.add_option(
         "--trajectory", x.trajectory,
         "write an extended-XYZ trajectory (OVITO, ASE, ParaView) to FILE.xyz, or gzip it: FILE.xyz.gz")
      ->type_name("FILE");
  cli::add_noted_option(app, "--trajectory-every", x.trajectory_every, x.every_given,
                        "a trajectory frame every CYCLES (on the sample grid; default: every sample)")
      ->type_name("CYCLES");
  app.add_option("--events", x.events,
                 "write every collision of the measurement to FILE.npy (a numpy structured array)")
      ->type_name("FILE");
  app.add_option("--events-max", x.events_max,
                 "records at most in --events (default 1e7, ~0.4 GB); past it, counted as dropped")
      ->type_name("M");
  app.add_flag("--events-warmup", x.events_warmup, "--events records the warm-up's collisions too");
}

// Checks the export options' values (exit 2, one line, nothing written yet).
void check_export_values(const ExportArgs& x, const CLI::App& app, const Params& p) {
  if (app.count("--trajectory") && !ends_with(x.trajectory, ".xyz") && !ends_with(x.trajectory, ".xyz.gz"))
    throw cli::UsageError(
        fmt::format("--trajectory '{}': must end in .xyz (or .xyz.gz for gzip)", x.trajectory));
  if (x.every_given) {
    if (!app.count("--trajectory")) throw cli::UsageError("--trajectory-every needs --trajectory FILE");
    if (!(x.trajectory_every > 0) || !std::isfinite(x.trajectory_every))
      throw cli::UsageError(
          fmt::format("--trajectory-every {}: must be a number of cycles > 0", x.trajectory_every));
    const double samples = x.trajectory_every * p.samples_per_cycle;
    if (samples < 0.5 || std::fabs(samples - std::round(samples)) > 1e-9 * samples)
      throw cli::UsageError(
          fmt::format("--trajectory-every {}: must be a whole number of sample intervals (1/{} cycle)",
                      x.trajectory_every, p.samples_per_cycle));
  }
  if (app.count("--events") && !ends_with(x.events, ".npy"))
    throw cli::UsageError(fmt::format("--events '{}': must end in .npy", x.events));
  if (x.events_max < 0) throw cli::UsageError(fmt::format("--events-max {}: must be >= 0", x.events_max));
  if ((app.count("--events-max") || x.events_warmup) && !app.count("--events"))
    throw cli::UsageError("--events-max and --events-warmup need --events FILE.npy");
  if (app.count("--events") && app.count("--trajectory") &&
      sidecar_path(x.events).lexically_normal() == sidecar_path(x.trajectory).lexically_normal())
    throw cli::UsageError(
        fmt::format("--events '{}' and --trajectory '{}': their descriptions would both be {}", x.events,
                    x.trajectory, sidecar_path(x.events).string()));
}

// The export files' folders: those inside --out once it exists (inside = true), the others before.
void check_export_paths(const ExportArgs& x, const std::string& out, bool inside) {
  const auto in_out = [&](const std::string& f) {
    return !out.empty() &&
           (fs::path(f).parent_path() / "").lexically_normal() == (fs::path(out) / "").lexically_normal();
  };
  if (!x.trajectory.empty() && in_out(x.trajectory) == inside)
    cli::usable_out_file("--trajectory", x.trajectory);
  if (!x.events.empty() && in_out(x.events) == inside) cli::usable_out_file("--events", x.events);
}

// The run's exports: opened before it, streamed while it goes (RunOptions' sample hook and collision
// observers), closed after it with their sidecars. While they are open, SIGINT/SIGTERM stop the run and
// leave complete files of what was done.
struct Exports {
  std::unique_ptr<TrajectoryWriter> traj;
  std::unique_ptr<EventLog> events;
  std::optional<StopSignals> stop_signals;

  void open(const ExportArgs& x, const Params& p, RunOptions& opt) {
    if (!x.trajectory.empty()) {
      traj = std::make_unique<TrajectoryWriter>(x.trajectory, p);
      const auto every =
          x.every_given ? static_cast<std::uint64_t>(std::llround(x.trajectory_every * p.samples_per_cycle))
                        : 1;
      opt.on_sample = [t = traj.get(), every, k = std::uint64_t{0}](const Session& s) mutable {
        if (k++ % every == 0) t->frame(s.engine());
      };
    }
    if (!x.events.empty()) {
      events = std::make_unique<EventLog>(x.events, p, static_cast<std::uint64_t>(x.events_max));
      opt.observers.emplace_back(events.get(), x.events_warmup);
    }
    if (traj || events) {
      StopSignals::clear();
      stop_signals.emplace();
      opt.stop = [] { return StopSignals::caught() != 0; };
    }
  }

  // Finishes the files and writes the sidecars; returns the keys they add to `run --json`.
  nlohmann::json close(const ExportArgs& x, const Params& p, const std::string& command) {
    nlohmann::json keys = nlohmann::json::object();
    if (traj) {
      traj->finish();
      const nlohmann::json fields = {
          {"species", "Fe for every rod (steel beads)"},
          {"pos", "x, y, z of the rod's centre, m (rods on the z axis, x = y = 0)"},
          {"velocities", "vx, vy, vz, m/s"},
          {"id", "0-based rod index from the bottom"},
          {"Time", "s since the start of the run"},
          {"cycle", "plate cycles since the start"},
          {"plate_z", "plate position, m"},
          {"plate_v", "plate velocity, m/s"}};
      auto side = sidecar_json("microbed trajectory (extended XYZ)", p, command, fields);
      side["frames"] = traj->frames();
      io::write_atomic(sidecar_path(x.trajectory), side.dump(2) + "\n");
      keys["trajectory_frames"] = traj->frames();
    }
    if (events) {
      events->finish();
      auto side =
          sidecar_json("microbed collision events (numpy structured array)", p, command, EventLog::fields());
      side["records"] = events->written();
      side["dropped"] = events->dropped();
      side["warmup_included"] = x.events_warmup;
      io::write_atomic(sidecar_path(x.events), side.dump(2) + "\n");
      keys["events_written"] = events->written();
      keys["events_dropped"] = events->dropped();
      if (events->dropped() > 0)
        std::fprintf(
            stderr,
            "microbed run: --events: %llu records written, %llu more dropped past --events-max %lld\n",
            static_cast<unsigned long long>(events->written()),
            static_cast<unsigned long long>(events->dropped()), x.events_max);
    }
    stop_signals.reset();
    return keys;
  }
};
struct CheckpointArgs {
  std::string save_state, resume, every_text;
  double every = 0;
};

void add_checkpoint_options(CLI::App& app, CheckpointArgs& c) {
  app.add_option("--save-state", c.save_state,
                 "write the run's complete state to FILE at its end, to continue it exactly with --resume "
                 "(docs/EXPORTS.md, \"Checkpoints\")")
      ->type_name("FILE");
  app.add_option(
         "--checkpoint-every", c.every_text,
         "rewrite --save-state FILE (atomically) every CYCLES plate cycles of the run, warm-up included; "
         "Ctrl-C then leaves the last one")
      ->type_name("CYCLES");
  app.add_option(
         "--resume", c.resume,
         "continue the run saved in FILE (its parameters); --cycles T then measures T cycles more than it "
         "planned, bit for bit the run of that total")
      ->type_name("FILE");
}

// The options a resumed run may take: the rest are the checkpoint's.
constexpr const char* kResumeAllowed =
    "--cycles, --save-state, --checkpoint-every, --json, --out, --quiet, --trajectory, --trajectory-every, "
    "--events, "
    "--events-max, --events-warmup";

// Checks the checkpoint options' values and paths (exit 2, one line, before anything runs).
void check_checkpoint_options(const CheckpointArgs& c, const CLI::App& app, const cli::RunArgs& args) {
  if (app.count("--resume")) {
    if (c.resume.empty()) throw cli::UsageError("--resume '': needs a checkpoint file");
    std::string bad;
    if (args.preset_given)
      bad = "--preset";
    else if (args.config_given)
      bad = "--config";
    else if (args.validate)
      bad = "--validate";
    for (const auto& [name, v] : args.given)
      if (bad.empty() && name != "cycles") bad = "--" + name;
    if (!bad.empty())
      throw cli::UsageError(fmt::format(
          "{} cannot be given with --resume (the parameters come from the checkpoint; allowed: {})", bad,
          kResumeAllowed));
  }
  if (app.count("--checkpoint-every")) {
    if (!app.count("--save-state")) throw cli::UsageError("--checkpoint-every needs --save-state FILE");
    char* end = nullptr;
    const double x = std::strtod(c.every_text.c_str(), &end);
    if (c.every_text.empty() || *end != '\0' || !(x > 0) || !std::isfinite(x))
      throw cli::UsageError(
          fmt::format("--checkpoint-every '{}': must be a number of cycles > 0", c.every_text));
  }
  if (app.count("--save-state")) cli::usable_out_file("--save-state", c.save_state);
}

// A resumed run: the Session and its parameters from the checkpoint, measuring --cycles more.
std::unique_ptr<Session> resume_session(const CheckpointArgs& ck, const cli::RunArgs& args,
                                        const std::string& out) {
  double more = 0;
  if (const auto it = args.given.find("cycles"); it != args.given.end()) {
    Params q;
    cli::apply_option(q, "cycles", it->second);
    more = q.cycles;
    if (!(more >= 0))
      throw cli::UsageError(
          fmt::format("--cycles {}: with --resume, the cycles to measure beyond the "
                      "checkpoint's run must be >= 0",
                      it->second));
  }
  std::unique_ptr<Session> resumed;
  try {
    resumed = read_checkpoint(ck.resume, [more](Params& q) { q.cycles += more; });
  } catch (const CheckpointError& e) {
    throw cli::UsageError(fmt::format("--resume {}", e.what()));
  }
  const SessionOptions& so = resumed->options();
  if (!out.empty() && !(so.keep_sequence && so.keep_series))
    throw cli::UsageError(
        fmt::format("--out {}: the checkpoint {} has no r sequence and time series (its run "
                    "had no --out); resume it without --out",
                    out, ck.resume));
  return resumed;
}

// --save-state with --checkpoint-every: the checkpoints written while the run goes, and where the
// protocol was at the last one (for the interrupted message).
struct Checkpoints {
  std::uint64_t written = 0;
  std::string last;

  void install(const CheckpointArgs& ck, RunOptions& opt, Exports& exports) {
    // Test hook (tests/e2e/checkpoint.sh): SIGINT to itself right after the K-th checkpoint, a Ctrl-C at a
    // known point of the run.
    const char* sigint_env = std::getenv("MICROBED_TEST_SIGINT_AFTER_CHECKPOINT");
    const long sigint_after = sigint_env ? std::atol(sigint_env) : 0;
    opt.checkpoint = [this, sigint_after, file = ck.save_state](const Session& s) {
      write_checkpoint(file, s);
      ++written;
      last = s.measuring()
                 ? fmt::format("measurement, {} of {} samples taken", s.grid_index(),
                               std::llround(s.params().cycles * s.params().samples_per_cycle))
                 : fmt::format("warm-up, {} of {} collisions", s.warmup_collisions(), s.warmup_target());
      if (sigint_after > 0 && written == static_cast<std::uint64_t>(sigint_after)) std::raise(SIGINT);
    };
    opt.checkpoint_every = ck.every;
    if (!exports.stop_signals) {  // Ctrl-C stops between samples and leaves the last checkpoint
      StopSignals::clear();
      exports.stop_signals.emplace();
      opt.stop = [] { return StopSignals::caught() != 0; };
    }
  }
};

// What an interrupted run leaves, in one line.
std::string interrupted_what(const Exports& exports, const nlohmann::json& export_keys,
                             const CheckpointArgs& ck, const Checkpoints& cps) {
  std::string what;
  if (exports.traj || exports.events) what = "the exports hold what was done (" + export_keys.dump() + ")";
  if (!ck.save_state.empty())
    what += (what.empty() ? "" : "; ") +
            (cps.written > 0 ? ck.save_state + " holds the last checkpoint (" + cps.last + ")"
                             : "no checkpoint was written to " + ck.save_state);
  return what;
}

// The run's options besides the run options.
struct RunCmdArgs {
  bool json = false, quiet = false, out_given = false;
  std::string out;
  ExportArgs x;
  CheckpointArgs ck;
};

void add_run_cmd_options(CLI::App& app, RunCmdArgs& a) {
  app.add_flag("--json", a.json, "print exactly one JSON object with every observable on stdout");
  app.add_option("--out", a.out,
                 "write summary.json, PDFs (CSV), the time series (CSV) and the r sequence (.npy) to DIR")
      ->type_name("DIR")
      ->each([&a](const std::string&) { a.out_given = true; });
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
  add_export_options(app, a.x);
  add_checkpoint_options(app, a.ck);
}

// Every check of the options and outputs, before anything runs; the parameters of the run.
Params checked_params(RunCmdArgs& a, const CLI::App& app, const cli::RunArgs& args,
                      std::unique_ptr<Session>& resumed) {
  if (a.out_given && a.out.empty()) throw cli::UsageError("--out '': needs a folder name");
  check_checkpoint_options(a.ck, app, args);
  if (app.count("--checkpoint-every")) a.ck.every = std::strtod(a.ck.every_text.c_str(), nullptr);
  if (!a.ck.resume.empty()) resumed = resume_session(a.ck, args, a.out);
  const Params p = resumed ? resumed->params() : cli::resolve(args);
  check_export_values(a.x, app, p);
  check_export_paths(a.x, a.out, false);
  if (!a.out.empty()) {
    try {
      io::ensure_writable_dir(a.out);
    } catch (const std::exception& e) {
      throw cli::UsageError(fmt::format("--out {}: {}", a.out, e.what()));
    }
  }
  check_export_paths(a.x, a.out, true);
  return p;
}

int run_body(RunCmdArgs& a, const CLI::App& app, const cli::RunArgs& args, const std::string& command) {
  std::unique_ptr<Session> resumed;
  const Params p = checked_params(a, app, args, resumed);
  RunOptions opt;
  opt.keep_sequence = !a.out.empty();
  opt.keep_series = !a.out.empty();
  if (!a.quiet) opt.progress = stderr_progress("run");
  Exports exports;
  exports.open(a.x, p, opt);
  Checkpoints cps;
  if (!a.ck.save_state.empty()) cps.install(a.ck, opt, exports);
  const RunResult r = resumed ? continue_protocol(*resumed, opt) : run_protocol(p, opt);
  const nlohmann::json export_keys = exports.close(a.x, p, command);
  if (r.stopped) {
    std::fprintf(stderr, "microbed run: interrupted; %s\n",
                 interrupted_what(exports, export_keys, a.ck, cps).c_str());
    return 128 + StopSignals::caught();
  }
  for (const auto& w : r.warnings) std::fprintf(stderr, "microbed run: warning: %s\n", w.c_str());
  if (!a.out.empty()) write_run_outputs(r, a.out, command);
  if (a.json) {
    auto j = r.to_json();
    for (auto& [k, v] : export_keys.items()) j[k] = v;
    std::printf("%s\n", j.dump().c_str());
  } else {
    print_summary(stdout, r);
  }
  if (!a.out.empty() && !a.json) std::printf("  outputs in %s/\n", a.out.c_str());
  return 0;
}

}  // namespace

int run_main(int argc, char** argv) {
  CLI::App app{"microbed run: one parameter point with the paper's protocol (docs/PHYSICS.md §5)",
               "microbed run"};
  cli::RunArgs args;
  cli::add_run_options(app, args);
  RunCmdArgs a;
  add_run_cmd_options(app, a);
  if (auto rc = cli::parse(app, argc, argv, "run")) return *rc;
  return cli::guarded_main("run", [&] { return run_body(a, app, args, command_line(argc, argv)); });
}

}  // namespace microbed
