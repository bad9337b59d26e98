// microbed._core: the core library (microbed::core) for Python. It adds no physics and no option list:
// keyword arguments become option texts and go through the run-option table (cli::run_options(),
// cli::resolve) exactly as the command line's do, and every number comes from a Session, run_protocol,
// run_sweep or the map. The Python side (python/microbed/__init__.py) wraps these functions in
// Result, Session, Compare and Rows. docs/PYTHON.md.
//
// The GIL is released while the engine runs. Ctrl-C: while the engine runs, SIGINT only records the
// signal (StopSignals, as the commands do); the run stops at the next sample and KeyboardInterrupt is
// raised when the call returns.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "microbed/checkpoint.hpp"
#include "microbed/compare.hpp"
#include "microbed/export.hpp"
#include "microbed/io.hpp"
#include "microbed/map.hpp"
#include "microbed/options.hpp"
#include "microbed/run.hpp"
#include "microbed/session.hpp"
#include "microbed/stop_signals.hpp"
#include "microbed/sweep.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using nlohmann::json;

namespace microbed::python {
namespace {

struct Interrupted {};

// Options as the Python side passes them: a dict of option name (as on the command line, without
// dashes) -> option text, plus "preset" and "config".
using Texts = std::map<std::string, std::string>;

cli::RunArgs run_args(const Texts& t) {
  cli::RunArgs a;
  for (const auto& [name, value] : t) {
    if (name == "preset") {
      a.preset = value;
      a.preset_given = true;
    } else if (name == "config") {
      a.config = value;
      a.config_given = true;
    } else if (name == "validate") {
      a.validate = value == "true";
    } else {
      a.given[name] = value;
    }
  }
  return a;
}

// A UsageError or std::invalid_argument becomes ValueError with the CLI's message.
template <class F>
auto guarded(F&& f) {
  try {
    return f();
  } catch (const cli::UsageError& e) {
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

// SIGINT records only while the engine runs (on the main thread; elsewhere Python gets it afterwards).
struct StopScope {
  std::optional<StopSignals> s;
  explicit StopScope(bool on) {
    if (!on) return;
    StopSignals::clear();
    s.emplace(std::initializer_list<int>{SIGINT});
  }
  static bool caught() { return StopSignals::caught() != 0; }
};

bool main_thread() {
  return py::module_::import("threading")
      .attr("current_thread")()
      .is(py::module_::import("threading").attr("main_thread")());
}

py::array_t<double> vec(const std::vector<double>& v) {
  return py::array_t<double>(v.size(), v.data());
}

// A histogram: lo, hi per bin, centre, density, count (the columns of pdf_*.csv).
py::dict hist(const Histogram& h) {
  std::vector<double> lo, hi, c, d, n;
  for (int b = 0; b < h.bins(); ++b) {
    lo.push_back(h.lo + b * h.width());
    hi.push_back(h.lo + (b + 1) * h.width());
    c.push_back(h.center(b));
    d.push_back(h.density(b));
    n.push_back(h.counts[static_cast<std::size_t>(b)]);
  }
  py::dict out;
  out["lo"] = vec(lo);
  out["hi"] = vec(hi);
  out["center"] = vec(c);
  out["density"] = vec(d);
  out["count"] = vec(n);
  return out;
}

// The result of a run: run --json's text and the measurement's arrays.
py::dict result_dict(const RunResult& r, const json& extra) {
  json j = r.to_json();
  for (const auto& [k, v] : extra.items()) j[k] = v;
  py::dict out;
  out["json"] = j.dump();
  const Measurement& m = *r.measurement;
  out["r_sequence"] = vec(m.r_sequence);
  std::vector<double> t, lam, zb, zcm, en, nr;
  for (const auto& row : m.series) {
    t.push_back(row.t_cycles);
    lam.push_back(row.lambda_inst);
    zb.push_back(row.zbar_inst);
    zcm.push_back(row.zcm_d);
    en.push_back(row.energy);
    nr.push_back(row.n_resting);
  }
  py::dict series;
  series["t_cycles"] = vec(t);
  series["lambda"] = vec(lam);
  series["zbar"] = vec(zb);
  series["zcm_d"] = vec(zcm);
  series["energy"] = vec(en);
  series["n_resting"] = vec(nr);
  out["series"] = series;
  out["pdf_r_all"] = hist(m.r_all);
  out["pdf_r_pair"] = hist(m.r_pair);
  out["pdf_r_plate"] = hist(m.r_plate);
  out["pdf_v"] = hist(m.v_hist);
  return out;
}

py::dict run(const Texts& texts, const std::string& events_file, long long events_max, bool keep_sequence,
             bool keep_series) {
  const Params p = guarded([&] { return cli::resolve(run_args(texts)); });
  RunOptions opt;
  opt.keep_sequence = keep_sequence;
  opt.keep_series = keep_series;
  std::unique_ptr<EventLog> events;
  if (!events_file.empty()) {
    events = std::make_unique<EventLog>(events_file, p, static_cast<std::uint64_t>(events_max));
    opt.observers.emplace_back(events.get(), false);
  }
  const bool on_main = main_thread();
  RunResult r;
  {
    py::gil_scoped_release nogil;
    StopScope stop(on_main);
    opt.stop = [] { return StopScope::caught(); };
    r = guarded([&] { return run_protocol(p, opt); });
    if (on_main && StopScope::caught()) r.stopped = true;  // after the last poll: still a Ctrl-C
  }
  json extra = json::object();
  if (events) {
    events->finish();
    extra["events_written"] = events->written();
    extra["events_dropped"] = events->dropped();
  }
  if (r.stopped) throw Interrupted{};
  return result_dict(r, extra);
}

// ---------------------------------------------------------------------------------------------
// A Session: the protocol (warm-up, then measurement on the sample grid, at most cycles ·
// samples_per_cycle samples, as run) or a live column (measured from t = 0, as the dashboard).

// What the dashboard changes live (tui/sim.cpp's keys); seed gives a fresh column, n re-initialises it.
const std::vector<std::string> kLive = {"gamma", "g-scale", "law", "n", "r", "eps", "tc", "seed"};

std::string live_list() {
  std::string s;
  for (const auto& n : kLive) s += (s.empty() ? "" : ", ") + cli::json_key(n);
  return s;
}

class PySession {
 public:
  PySession(const Texts& texts, bool live) : live_(live) {
    const Params p = guarded([&] { return cli::resolve(run_args(texts)); });
    SessionOptions so;  // no series or r sequence kept: a copy (the view, below) stays small
    so.warm_up = !live;
    if (!live) so.sample_limit = static_cast<std::uint64_t>(std::llround(p.cycles * p.samples_per_cycle));
    s_ = guarded([&] { return std::make_unique<Session>(p, so); });
    if (live) {
      s_->begin_measurement();
      return;
    }
    const bool on_main = main_thread();
    bool stopped = false;
    {
      py::gil_scoped_release nogil;
      StopScope stop(on_main);
      const auto w0 = std::chrono::steady_clock::now();
      const std::uint64_t chunk = std::max<std::uint64_t>(1, s_->warmup_target() / 50 + 1);
      while (!s_->warm_up(chunk))
        if (StopScope::caught()) {
          stopped = true;
          break;
        }
      if (!stopped) s_->begin_measurement();
      wall_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    }
    if (stopped) throw Interrupted{};
  }

  // The Session the caller sees: the view when there is one (below), else the column itself.
  Session& s() { return view_ ? *view_ : *s_; }
  const Session& s() const { return view_ ? *view_ : *s_; }
  // Before a change of the column (an event, new parameters, a statistics restart): the view becomes it.
  Session& own() {
    if (view_) s_ = std::move(view_);
    return *s_;
  }
  bool live() const { return live_; }
  double wall() const { return wall_; }
  std::uint64_t views() const { return views_; }
  double epoch_debug() const { return static_cast<double>(s_->engine().epoch_cycles()); }
  double t() const { return s().engine().time_cycles() - s().measure_start(); }

  // To measurement time t (cycles since the measurement began), giving the state a single advance_to(t)
  // from the start would give, whatever the chunks. Each grid time is reached by its own advance_to, as
  // one advance_to over the whole span does. A chunk end off the grid is reached by the engine too, which
  // leaves the state as if it had not stopped, except for one thing: the engine rebases its clock (by
  // whole blocks of Engine::kRebaseCycles) at the end of an advance past the block, so a stop there would
  // move the rebase off the grid time where one call would make it. Such an end is reached by a copy (the
  // view, an exact checkpoint of the column advanced to t); the column itself waits at the last grid time.
  // Returns false when SIGINT stopped it (`check`: SIGINT is being recorded).
  bool advance_to_nogil(double t_meas, bool check) {
    if (view_) view_.reset();  // the column is at or before the view's time
    Session& c = *s_;
    const double target = c.measure_start() + t_meas;
    const std::uint64_t limit = c.options().sample_limit;
    while (c.grid_index() < limit) {
      const double ts = c.next_sample_time();
      if (!(ts <= target)) break;
      c.advance_to(ts);
      if (check && StopScope::caught()) return false;
    }
    if (c.engine().time_cycles() == target) return true;
    const double from_epoch = target - static_cast<double>(c.engine().epoch_cycles());
    if (from_epoch < Engine::kRebaseCycles - 1e-6) {  // no rebase at this stop (margin for round-off)
      c.advance_to(target);
      return true;
    }
    ++views_;
    view_ = load_checkpoint(save_checkpoint(c), "the Session's copy");
    view_->advance_to(target);
    return true;
  }

  void advance_to(double t_meas) {
    if (!(t_meas >= t()))
      throw py::value_error("advance_to " + std::to_string(t_meas) +
                            ": must be a time (cycles of measurement) >= the current one, " +
                            std::to_string(t()));
    const bool on_main = main_thread();
    bool ok = false;
    {
      py::gil_scoped_release nogil;
      StopScope stop(on_main);
      const auto w0 = std::chrono::steady_clock::now();
      ok = advance_to_nogil(t_meas, on_main) && !(on_main && StopScope::caught());
      wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    }
    if (!ok) throw Interrupted{};
  }

  void set(const Texts& texts) {
    Session& c = own();
    Params p = c.params();
    bool restart = false;
    for (const auto& [name, value] : texts) {
      if (std::find(kLive.begin(), kLive.end(), name) == kLive.end())
        throw py::value_error(cli::json_key(name) + ": cannot be changed live (live: " + live_list() +
                              "); make a new Session");
      guarded([&] {
        cli::apply_option(p, name, value);
        return 0;
      });
      if (name == "seed") restart = true;
    }
    guarded([&] {
      if (!p.r_pdf.empty()) cli::load_r_pdf(p);
      c.reconfigure(p, restart);
      return 0;
    });
  }

 private:
  bool live_;
  std::unique_ptr<Session> s_, view_;
  std::uint64_t views_ = 0;  // copies made (a benchmark and a test read it)
  double wall_ = 0;          // s spent in the engine (warm-up and advances), for the result's wall_s
};

py::dict snapshot(const Session& s) {
  const Snapshot sn = s.snapshot();
  py::dict d;
  d["t"] = s.engine().time_cycles() - s.measure_start();
  d["t_cycles"] = sn.t_cycles;
  d["time_s"] = sn.time_s;
  d["z"] = vec(sn.z);
  d["v"] = vec(sn.v);
  d["plate_z"] = sn.plate_z;
  d["plate_v"] = sn.plate_v;
  d["phase"] = sn.phase;
  d["n_resting"] = sn.n_resting;
  d["lambda"] = sn.lambda;
  d["lambda_err"] = sn.lambda_err;
  d["zbar"] = sn.zbar;
  d["zbar_err"] = sn.zbar_err;
  d["tau_d_f"] = sn.tau_d_f;
  d["tau_d_f_err"] = sn.tau_d_f_err;
  d["mean_energy"] = sn.mean_energy;
  d["power_diss"] = sn.power_diss;
  d["tc_fraction"] = sn.tc_fraction;
  d["guard_dissipation_fraction"] = sn.guard_dissipation_fraction;
  d["contact_time_fraction"] = sn.contact_time_fraction;
  d["lasting_engaged_fraction"] = sn.lasting_engaged_fraction;
  d["samples"] = sn.samples;
  d["collisions"] = sn.collisions;
  d["tc_elastic"] = sn.tc_elastic;
  d["collisions_per_s"] = sn.collisions_per_s;
  d["n"] = sn.params.n;
  d["gamma"] = sn.params.gamma;
  d["g_scale"] = sn.params.g_scale;
  d["law"] = std::string(law_name(sn.params.law));
  d["params"] = params_to_json(sn.params).dump();
  d["pdf_v"] = hist(sn.v_hist);
  d["pdf_r"] = hist(sn.r_hist);
  return d;
}

// ---------------------------------------------------------------------------------------------
// The comparison: the same column under 2-4 laws, lock-stepped (explore --compare).
class PyCompare {
 public:
  PyCompare(const std::string& laws, const Texts& texts, bool live) {
    const Params base = guarded([&] { return cli::resolve(run_args(texts)); });
    entries_ = guarded([&] { return parse_compare(laws, !base.r_pdf.empty(), false); });
    const std::vector<Params> ps = compare_params(base, entries_);
    lock_ = std::make_unique<LockStep>(static_cast<int>(ps.size()));
    for (const Params& p : ps) {
      Texts one = texts;
      one["law"] = std::string(law_name(p.law));
      cols_.push_back(std::make_unique<PySession>(one, live));
    }
  }
  std::vector<std::string> laws() const {
    std::vector<std::string> v;
    for (const auto& e : entries_) v.push_back(e.name());
    return v;
  }
  double t() const { return cols_.front()->t(); }
  void advance_to(double t_meas) {
    if (!(t_meas >= t())) throw py::value_error("advance_to: must be >= the current time");
    const bool on_main = main_thread();
    std::vector<char> ok(cols_.size(), 0);
    {
      py::gil_scoped_release nogil;
      StopScope stop(on_main);
      lock_->run(
          [&](int i) { ok[static_cast<std::size_t>(i)] = cols_[i]->advance_to_nogil(t_meas, on_main); });
      if (on_main && StopScope::caught()) ok[0] = 0;
    }
    for (char o : ok)
      if (!o) throw Interrupted{};
  }
  std::vector<PySession*> cols() {
    std::vector<PySession*> v;
    for (auto& c : cols_) v.push_back(c.get());
    return v;
  }

 private:
  std::vector<CompareEntry> entries_;
  std::unique_ptr<LockStep> lock_;
  std::vector<std::unique_ptr<PySession>> cols_;
};

// ---------------------------------------------------------------------------------------------
// sweep and map.

std::vector<study::GridAxis> grid_axes(cli::RunArgs& args) {
  std::vector<const cli::RunOption*> v;
  for (const cli::RunOption& o : cli::run_options())
    if (o.axis_rank >= 0) v.push_back(&o);
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->axis_rank < b->axis_rank; });
  std::vector<study::GridAxis> axes;
  for (const cli::RunOption* o : v) {
    const std::string name(o->name);
    auto it = args.given.find(name);
    if (it == args.given.end()) continue;
    const std::string val = it->second;
    if (o->always_axis || val.find_first_of(",:") != std::string::npos) {
      axes.push_back(study::GridAxis{name, study::parse_axis_values(name, val)});
      args.given.erase(it);
    }
  }
  return axes;
}

study::SweepOutcome run_points(const std::vector<study::SweepPoint>& pts, study::SweepOptions so) {
  study::SweepOutcome res;
  {
    py::gil_scoped_release nogil;
    res = study::run_sweep(pts, so);
  }
  if (res.interrupted) throw Interrupted{};
  return res;
}

py::dict sweep(const Texts& texts, int jobs, const std::string& out, bool point_dirs) {
  cli::RunArgs args = run_args(texts);
  const auto axes = guarded([&] { return grid_axes(args); });
  const Params base = guarded([&] { return cli::resolve(args); });
  if (jobs < 0) throw py::value_error("jobs " + std::to_string(jobs) + ": must be >= 0 (0 = all cores)");
  if (point_dirs && out.empty()) throw py::value_error("point_dirs needs out=DIR");
  const auto pts = guarded([&] { return study::expand_grid(base, axes); });
  if (!out.empty())
    guarded([&] {
      cli::usable_out_dir("--out", out);
      return 0;
    });
  study::SweepOptions so;
  so.jobs = jobs;
  so.out = out;
  so.point_dirs = point_dirs;
  so.quiet = true;
  const study::SweepOutcome res = run_points(pts, so);
  std::vector<json> rows;
  for (const auto& r : res.records) rows.push_back(study::flat_row(r));
  if (!out.empty()) {
    io::write_atomic(fs::path(out) / "results.csv", study::rows_to_csv(rows));
    io::write_atomic(fs::path(out) / "results.jsonl", study::rows_to_jsonl(rows));
  }
  py::dict d;
  d["jsonl"] = study::rows_to_jsonl(rows);
  d["csv"] = study::rows_to_csv(rows);
  d["errors"] = res.errors;
  return d;
}

// The map's plan file (the keys `microbed map` writes to DIR/map.json), so the folder resumes from
// either front end.
void write_map_plan(const fs::path& dir, const study::MapPlan& plan, const std::string& command) {
  json m;
  m["command"] = command;
  m["version"] = MICROBED_VERSION;
  m["grid"] = plan.grid.to_json();
  m["quick"] = plan.quick;
  m["tag"] = study::MapPlan::kTag;
  m["base_params"] = params_to_json(plan.base);
  m["base_hash"] = plan.base_hash();
  m["fixed_args"] = plan.fixed_args;
  m["total_points"] = plan.points.size();
  m["shard"] = "1/1";
  m["points"] = json::array();
  for (const auto& p : plan.points)
    m["points"].push_back({{"index", p.index}, {"hash", p.hash}, {"label", p.label()}});
  io::write_atomic(dir / "map.json", m.dump(2) + "\n");
}

py::dict map(const Texts& texts, const Texts& grid, int jobs, const std::string& out) {
  study::MapArgs a;
  a.run = run_args(texts);
  for (const auto& [k, v] : grid) {
    if (k == "gammas") a.gammas = v, a.gammas_given = true;
    if (k == "g-scales") a.g_scales = v, a.g_scales_given = true;
    if (k == "laws") a.laws = v, a.laws_given = true;
    if (k == "ns") a.ns = v, a.ns_given = true;
    if (k == "quick") a.quick = v == "true";
    if (k == "seeds") {
      char* end = nullptr;
      const long s = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || s < 1 || s > 1000)
        throw py::value_error("--seeds '" + v + "': must be an integer in 1..1000 (seeds 1..K)");
      a.seeds = static_cast<int>(s);
      a.seeds_given = true;
    }
  }
  if (jobs < 0) throw py::value_error("jobs " + std::to_string(jobs) + ": must be >= 0 (0 = all cores)");
  const study::MapPlan plan = guarded([&] { return study::plan_map(a); });
  if (!out.empty()) {
    guarded([&] {
      cli::usable_out_dir("--out", out);
      return 0;
    });
    write_map_plan(out, plan, "python: microbed.map");
  }
  study::SweepOptions so;
  so.jobs = jobs;
  so.out = out;
  so.quiet = true;
  so.label = "map";
  so.runner = study::map_point;
  const study::SweepOutcome res = run_points(plan.points, so);
  const auto rows = study::map_rows(plan.grid, res.records);
  if (!out.empty())
    study::write_map_folder(out, plan.grid, params_to_json(plan.base), res.records, "python: microbed.map",
                            {}, {{"quick", plan.quick}, {"points", res.records.size()}});
  py::dict d;
  d["csv"] = study::map_csv(rows);
  d["errors"] = res.errors;
  return d;
}

// The option table, for the Python side's keyword names and help.
py::list options() {
  py::list l;
  for (const cli::RunOption& o : cli::run_options()) {
    py::dict d;
    d["name"] = std::string(o.name);
    d["key"] = cli::json_key(o.name);
    d["type"] = std::string(o.type);
    d["help"] = cli::help_text(o);
    d["flag"] = o.kind == cli::OptionKind::Flag;
    d["axis"] = o.axis_rank >= 0;
    d["default"] = o.show(Params{});
    l.append(d);
  }
  return l;
}

}  // namespace
}  // namespace microbed::python

PYBIND11_MODULE(_core, m) {
  using namespace microbed::python;
  m.doc() = "microbed's core library (use the microbed package, not this module)";
  m.attr("version") = MICROBED_VERSION;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const microbed::cli::UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("options", &options);
  m.def("run", &run, py::arg("texts"), py::arg("events_file") = "", py::arg("events_max") = 10'000'000,
        py::arg("keep_sequence") = true, py::arg("keep_series") = true);
  m.def("sweep", &sweep);
  m.def("map", &map);
  py::class_<PySession>(m, "Session")
      .def(py::init<const Texts&, bool>())
      .def_property_readonly("t", &PySession::t)
      .def_property_readonly("live", &PySession::live)
      .def_property_readonly("_views", &PySession::views)
      .def_property_readonly("_epoch", &PySession::epoch_debug)
      .def("advance_to", &PySession::advance_to)
      .def("step", [](PySession& s) { s.own().step_event(); })
      .def("snapshot", [](PySession& s) { return snapshot(s.s()); })
      .def("set", &PySession::set)
      .def("reset_statistics", [](PySession& s) { s.own().reset_statistics(); })
      .def("result", [](PySession& s) { return result_dict(s.s().result(s.wall()), json::object()); });
  py::class_<PyCompare>(m, "Compare")
      .def(py::init<const std::string&, const Texts&, bool>())
      .def_property_readonly("t", &PyCompare::t)
      .def_property_readonly("laws", &PyCompare::laws)
      .def("advance_to", &PyCompare::advance_to)
      .def("columns", &PyCompare::cols, py::return_value_policy::reference_internal);
}
