// Sweeps: grid expansion, hashing, sharding, the parallel resumable runner, tables. See sweep.hpp.
#include "microbed/sweep.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "microbed/io.hpp"
#include "microbed/law_table.hpp"
#include "microbed/options.hpp"
#include "microbed/stop_signals.hpp"

namespace microbed::study {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
std::string format_number(double x) {
  for (int prec = 6; prec <= 17; ++prec) {
    std::string s = fmt::format("{:.{}g}", x, prec);
    if (std::strtod(s.c_str(), nullptr) == x) return s;
  }
  return fmt::format("{:.17g}", x);
}
std::string csv_number(double x) {
  return std::isfinite(x) ? format_number(x) : "";
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::stringstream ss(s);
  while (std::getline(ss, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

namespace {

double num(const std::string& item, const std::string& s) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || !std::isfinite(x))
    throw cli::UsageError(fmt::format("'{}': '{}' is not a finite number", item, s));
  return x;
}

int count_of(const std::string& item, const std::string& s) {
  const double c = num(item, s);
  if (c < 1 || c != std::floor(c) || c > 1e6)
    throw cli::UsageError(fmt::format("'{}': count '{}' must be an integer in 1..1000000", item, s));
  return static_cast<int>(c);
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

struct Interrupted {};

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

std::string fmt_rate(double r) {
  if (r >= 1e6) return fmt::format("{:.2f}M", r / 1e6);
  if (r >= 1e3) return fmt::format("{:.1f}k", r / 1e3);
  return fmt::format("{:.0f}", r);
}

// A PDF as stored in a record (HistView::to_json: only the non-empty range of bins; PDFs of r with fine
// bins over [0,1] are mostly empty).
json hist_json(const Histogram& h) {
  return HistView::of(h).to_json();
}

std::string point_file_name(const SweepPoint& pt, bool index_in_name) {
  return index_in_name ? fmt::format("p{:06}-{}.json", pt.index, pt.hash) : pt.hash + ".json";
}

void flatten_into(const json& j, const std::string& prefix, json& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flatten_into(*it, key, out);
    else if (it->is_array())
      out[key] = it->dump();
    else
      out[key] = *it;
  }
}

// A value of a flat row as the text of its CSV cell (io::csv_row quotes it).
std::string csv_text(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) return format_number(v.get<double>());
  return v.dump();
}

}  // namespace

std::vector<double> parse_number_list(const std::string& spec) {
  std::vector<double> out;
  if (spec.empty()) throw cli::UsageError("empty list of values");
  for (const std::string& item : split(spec, ',')) {
    if (item.empty()) throw cli::UsageError(fmt::format("'{}': empty item in the list", spec));
    auto parts = split(item, ':');
    const bool log = parts.size() == 4 && parts[0] == "log";
    if (log) parts.erase(parts.begin());
    if (parts.size() == 1 && !log) {
      out.push_back(num(item, parts[0]));
    } else if (parts.size() == 3) {
      const double a = num(item, parts[0]), b = num(item, parts[1]);
      const int n = count_of(item, parts[2]);
      if (log && !(a > 0 && b > 0))
        throw cli::UsageError(fmt::format("'{}': a log range needs start > 0 and stop > 0", item));
      if (n == 1 && a != b) throw cli::UsageError(fmt::format("'{}': count 1 needs start = stop", item));
      for (int i = 0; i < n; ++i) {
        const double t = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
        double x = log ? std::exp(std::log(a) + t * (std::log(b) - std::log(a))) : a + t * (b - a);
        x = std::strtod(fmt::format("{:.6g}", x).c_str(), nullptr);  // clean labels: 6 significant digits
        if (i == 0) x = a;
        if (i == n - 1) x = b;
        out.push_back(x);
      }
    } else {
      throw cli::UsageError(
          fmt::format("'{}': an item must be a number, start:stop:count or log:start:stop:count", item));
    }
  }
  return out;
}

static std::vector<std::string> parse_axis_values_impl(const std::string& name, const std::string& spec);

std::vector<std::string> parse_axis_values(const std::string& name, const std::string& spec) {
  try {
    return parse_axis_values_impl(name, spec);
  } catch (const cli::UsageError& e) {
    const std::string msg = e.what();
    if (msg.rfind("--", 0) == 0) throw;
    throw cli::UsageError(fmt::format("--{} '{}': {}", name, spec, msg));
  }
}

static std::vector<std::string> parse_axis_values_impl(const std::string& name, const std::string& spec) {
  std::vector<std::string> out;
  if (name == "law") {
    if (spec == "all") return split(law_names(",", LawSet::NoFile), ',');
    for (const auto& s : split(spec, ',')) {
      const auto law = parse_law(s);
      if (!law)
        throw cli::UsageError(
            fmt::format("--law '{}': allowed: {}, all{}", s, law_names(), law_suggestion(s)));
      out.emplace_back(law_name(*law));  // as the runs' JSON spells it
    }
    return out;
  }
  const cli::RunOption* o = cli::find_run_option(name);
  const cli::OptionKind kind = o ? o->kind : cli::OptionKind::Real;
  if (kind == cli::OptionKind::Text || kind == cli::OptionKind::Choice) return split(spec, ',');
  if (kind == cli::OptionKind::Integer) {
    for (double x : parse_number_list(spec)) {
      if (x != std::floor(x) || x < 0 || x > 1.8e19)
        throw cli::UsageError(
            fmt::format("--{} '{}': {} is not a non-negative integer", name, spec, format_number(x)));
      out.push_back(fmt::format("{:.0f}", x));
    }
    return out;
  }
  for (double x : parse_number_list(spec)) out.push_back(format_number(x));
  return out;
}

std::string SweepPoint::label() const {
  std::string s;
  for (const auto& [k, v] : coords) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s.empty() ? "(single point)" : s;
}

std::string point_hash(const Params& p, const std::string& tag) {
  json j = params_to_json(p);
  // params_to_json gives only the bin count of a random law's PDF: hash the PDF itself too.
  j["r_pdf_edges"] = p.r_pdf_edges;
  j["r_pdf_density"] = p.r_pdf_density;
  j["max_r_sequence"] = p.max_r_sequence;
  j["tag"] = tag;
  j["version"] = MICROBED_VERSION;  // a new version never reuses an old result
  return fmt::format("{:016x}", fnv1a(j.dump()));
}

std::vector<SweepPoint> expand_grid(const Params& base, const std::vector<GridAxis>& axes) {
  std::size_t total = 1;
  for (const auto& a : axes) {
    if (a.values.empty()) throw cli::UsageError(fmt::format("--{}: no values", a.name));
    total *= a.values.size();
    if (total > 10'000'000) throw cli::UsageError("the grid has more than 10^7 points");
  }
  std::vector<SweepPoint> pts;
  pts.reserve(total);
  // Bad points are reported on ONE line: each distinct problem once (up to 3) with the first point
  // that has it, and how many points are bad.
  std::vector<std::string> problems, seen;  // seen: the raw messages of `problems`
  std::size_t bad_points = 0;
  bool more = false;
  for (std::size_t idx = 0; idx < total; ++idx) {
    SweepPoint pt;
    pt.index = idx;
    pt.params = base;
    std::size_t rem = idx;
    std::vector<std::size_t> sel(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      sel[a] = rem % axes[a].values.size();
      rem /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::string& v = axes[a].values[sel[a]];
      cli::apply_option(pt.params, axes[a].name, v);
      pt.coords.emplace_back(axes[a].name, v);
    }
    cli::load_law_data(pt.params);
    const auto errs = pt.params.validate_all();
    if (!errs.empty()) ++bad_points;
    for (const auto& e : errs) {
      if (std::find(seen.begin(), seen.end(), e) != seen.end()) continue;
      if (seen.size() == 3) {
        more = true;
        continue;
      }
      seen.push_back(e);
      problems.push_back(fmt::format("{} (grid point {}: {})", e, idx, pt.label()));
    }
    pt.hash = point_hash(pt.params);
    pts.push_back(std::move(pt));
  }
  if (!problems.empty()) {
    std::string msg;
    for (const auto& p : problems) msg += (msg.empty() ? "" : "; ") + p;
    if (more) msg += "; and other problems";
    if (total > 1) msg += fmt::format("; {} of {} grid points invalid", bad_points, total);
    throw cli::UsageError(msg);
  }
  return pts;
}

void report_missing_points(const char* command, const std::vector<std::size_t>& missing, std::size_t total,
                           const std::set<std::string>& shard_labels) {
  std::string list;
  for (std::size_t k = 0; k < std::min<std::size_t>(missing.size(), 20); ++k)
    list += " " + std::to_string(missing[k]);
  std::fprintf(stderr, "microbed %s: %zu of %zu points missing:%s%s\n", command, missing.size(), total,
               list.c_str(), missing.size() > 20 ? " ..." : "");
  std::set<int> ms;
  for (const auto& s : shard_labels)
    ms.insert(s.find('/') == std::string::npos ? 0 : std::atoi(s.c_str() + s.find('/') + 1));
  if (ms.size() != 1 || *ms.begin() <= 1) return;
  const int m = *ms.begin();
  std::set<std::size_t> ks;
  for (std::size_t i : missing) ks.insert(i % static_cast<std::size_t>(m) + 1);
  std::string kl;
  for (std::size_t k : ks) kl += fmt::format("{}{}/{}", kl.empty() ? "" : ", ", k, m);
  std::fprintf(stderr, "microbed %s: the missing points are in shard%s %s\n", command,
               ks.size() == 1 ? "" : "s", kl.c_str());
}

Shard parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  auto bad = [&] {
    return cli::UsageError(fmt::format("--shard '{}': must be K/M with integers 1 <= K <= M", s));
  };
  if (slash == std::string::npos) throw bad();
  char* e1 = nullptr;
  char* e2 = nullptr;
  const std::string a = s.substr(0, slash), b = s.substr(slash + 1);
  const long k = std::strtol(a.c_str(), &e1, 10), m = std::strtol(b.c_str(), &e2, 10);
  if (a.empty() || b.empty() || *e1 || *e2 || m < 1 || k < 1 || k > m || m > 1'000'000) throw bad();
  return Shard{static_cast<int>(k), static_cast<int>(m)};
}

// ---------------------------------------------------------------------------------------------
json point_record(const SweepPoint& pt, const RunResult& r) {
  json j;
  j["index"] = pt.index;
  j["hash"] = pt.hash;
  j["label"] = pt.label();
  json g = json::object();
  for (const auto& [k, v] : pt.coords) g[k] = v;
  j["grid"] = g;
  j["result"] = r.to_json();
  if (r.measurement) {
    const Measurement& m = *r.measurement;
    j["pdf"] = {{"r", hist_json(m.r_all)},
                {"r_pair", hist_json(m.r_pair)},
                {"r_plate", hist_json(m.r_plate)},
                {"v", hist_json(m.v_hist)}};
  }
  return j;
}

HistView widen(const HistView& v, int doublings) {
  // Histogram's own doubling on the densities as weights; a density halves when its bin doubles.
  Histogram h(v.lo, v.hi, v.bins);
  h.counts = v.density;
  for (int k = 0; k < doublings && h.bins() % 4 == 0 && h.bins() > 0; ++k) h.double_range();
  HistView w = v;
  w.lo = h.lo;
  w.hi = h.hi;
  w.density = h.counts;
  for (double& d : w.density) d = std::ldexp(d, -h.growth);
  return w;
}

int doublings_between(const HistView& v, const HistView& to) {
  if (v.bins != to.bins || v.bins <= 0 || !(v.hi > v.lo) || !(to.hi > to.lo)) return -1;
  const double scale = to.hi - to.lo;
  if (std::fabs(0.5 * (v.lo + v.hi) - 0.5 * (to.lo + to.hi)) > 1e-9 * scale) return -1;
  const double ratio = scale / (v.hi - v.lo);
  const int k = static_cast<int>(std::lround(std::log2(ratio)));
  if (k < 0 || std::fabs(ratio - std::ldexp(1.0, k)) > 1e-9 * ratio || (k > 0 && v.bins % 4 != 0)) return -1;
  return k;
}

json run_point(const SweepPoint& pt, const RunOptions& opt) {
  return point_record(pt, run_protocol(pt.params, opt));
}

namespace {

void write_point_dir(const fs::path& dir, const json& rec) {
  io::ensure_writable_dir(dir);
  io::write_atomic(dir / "result.json", rec["result"].dump(2) + "\n");
  if (!rec.contains("pdf")) return;
  auto hist_csv = [](const json& h, const char* var) {
    std::string s = fmt::format("{0}_lo,{0}_hi,density\n", var);
    const HistView v = HistView::from_json(h);
    for (int b = 0; b < v.bins; ++b)
      s += fmt::format("{},{},{}\n", format_number(v.edge(b)), format_number(v.edge(b + 1)),
                       format_number(v.density[b]));
    return s;
  };
  io::write_atomic(dir / "r_pdf.csv", hist_csv(rec["pdf"]["r"], "r"));
  io::write_atomic(dir / "v_pdf.csv", hist_csv(rec["pdf"]["v"], "v"));
}

}  // namespace

namespace {

using SweepClock = std::chrono::steady_clock;

// The record of a finished point in the cache, relabelled for this grid, or null (missing, another
// point's hash, unreadable — atomic writes make the last impossible, and it is recomputed anyway).
json cached_record(const fs::path& pdir, const SweepPoint& pt, bool index_in_name) {
  const fs::path f = pdir / point_file_name(pt, index_in_name);
  std::error_code ec;
  if (!fs::is_regular_file(f, ec)) return nullptr;
  try {
    json j = json::parse(io::read_file(f));
    if (j.value("hash", "") != pt.hash) return nullptr;
    j["index"] = pt.index;  // a cache hit may come from another grid
    j["label"] = pt.label();
    json g = json::object();
    for (const auto& [k, v] : pt.coords) g[k] = v;
    j["grid"] = g;
    return j;
  } catch (const std::exception&) {
    return nullptr;
  }
}

// A warning's kind: its text with every number left out, so "probably 6.0× too small" at one point and
// "probably 5.2× too small" at another are the same warning.
std::string warning_kind(const std::string& w) {
  std::string k;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const bool digit = std::isdigit(static_cast<unsigned char>(w[i])) != 0;
    if (digit || (w[i] == '.' && i + 1 < w.size() && std::isdigit(static_cast<unsigned char>(w[i + 1])))) {
      if (k.empty() || k.back() != '#') k += '#';
    } else {
      k += w[i];
    }
  }
  return k;
}

// One sweep in progress: the points to run, shared by the worker threads (next point, progress per
// worker, records) and the status line.
struct SweepRun {
  const std::vector<SweepPoint>& points;
  const SweepOptions& opt;
  PointRunner runner;
  fs::path pdir;
  bool on_disk, tty;
  SweepClock::time_point t0;
  SweepOutcome& out;
  std::vector<json>& records;
  std::vector<std::size_t> todo;
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<std::uint64_t> collisions{0};
  std::mutex mu;                          // guards records, out.errors, progress output
  std::vector<std::atomic<double>> frac;  // each worker's progress through its point, -1 when idle
  // Warnings printed so far (under mu): kind (warning_kind) -> points with it and the first of them. A
  // warning is printed at its first point only; the end of the sweep says at how many it came.
  std::map<std::string, std::pair<std::size_t, std::size_t>> warned;

  double elapsed() const { return std::chrono::duration<double>(SweepClock::now() - t0).count(); }

  // The terminal's one-line progress bar (redrawn in place).
  void status(bool final_line) {
    const double el = elapsed();
    double partial = 0;
    for (auto& f : frac) {
      const double v = f.load();
      if (v > 0) partial += v;
    }
    const double eq = static_cast<double>(done.load()) + partial;
    const double rate = el > 0 ? static_cast<double>(collisions.load()) / el : 0;
    const double eta = eq > 0 ? el * (static_cast<double>(todo.size()) - eq) / eq : NAN;
    const std::size_t all_done = done.load() + out.reused;
    if (!tty) return;
    const int width = 30;
    const double f = points.empty() ? 1.0 : (static_cast<double>(out.reused) + eq) / points.size();
    const int fill = std::clamp(static_cast<int>(f * width + 0.5), 0, width);
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu points  %s coll/s  %s left   ", opt.label.c_str(),
                 std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(), all_done,
                 points.size(), fmt_rate(rate).c_str(), final_line ? "0s" : fmt_duration(eta).c_str());
    if (final_line) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

  // Without a terminal, a line per finished point with its warnings (under mu).
  void report_done(const SweepPoint& pt, const json& rec, std::size_t d) {
    if (opt.quiet || tty) return;
    const double el = elapsed();
    const double eta = el * static_cast<double>(todo.size() - d) / static_cast<double>(d);
    std::fprintf(stderr, "%s: %zu/%zu done  point %zu (%s)  %.1f s  %s coll/s  %s left\n", opt.label.c_str(),
                 d + out.reused, points.size(), pt.index, pt.label().c_str(),
                 rec["result"].value("wall_s", 0.0), fmt_rate(el > 0 ? collisions.load() / el : 0).c_str(),
                 fmt_duration(eta).c_str());
    for (const auto& wmsg : rec["result"].value("warnings", json::array())) {
      const std::string text = wmsg.get<std::string>();
      const auto it = warned.try_emplace(warning_kind(text), 0, pt.index).first;
      if (++it->second.first == 1)
        std::fprintf(stderr, "%s:   warning at point %zu: %s\n", opt.label.c_str(), pt.index, text.c_str());
    }
  }

  // The warnings that came at more than one point, once each with their count.
  void report_warnings() const {
    for (const auto& [kind, seen] : warned)
      if (seen.first > 1)
        std::fprintf(stderr,
                     "%s: the warning at point %zu came at %zu points in all (each result has its own)\n",
                     opt.label.c_str(), seen.second, seen.first);
  }

  // Runs point i on worker w and files its record (on disk first: atomically).
  void run_one(int w, std::size_t i) {
    const SweepPoint& pt = points[i];
    auto& my_frac = frac[static_cast<std::size_t>(w)];
    RunOptions ro;
    ro.progress = [&my_frac](double f, const char*) {
      my_frac.store(f);
      if (StopSignals::caught() != 0) throw Interrupted{};
    };
    my_frac.store(0.0);
    json rec = runner(pt, ro);
    const std::uint64_t c = rec["result"].value("collisions", std::uint64_t{0}) +
                            rec["result"].value("warmup_collisions", std::uint64_t{0});
    if (on_disk) {
      io::write_atomic(pdir / point_file_name(pt, opt.index_in_name), rec.dump() + "\n");
      if (opt.point_dirs) write_point_dir(opt.out / fmt::format("point-{:06}", pt.index), rec);
    }
    collisions.fetch_add(c);
    my_frac.store(-1.0);
    const std::size_t d = done.fetch_add(1) + 1;
    std::lock_guard<std::mutex> lock(mu);
    report_done(pt, rec, d);
    records[i] = std::move(rec);
  }

  // A worker thread: takes the next point until none is left or a stop signal came.
  void work(int w) {
    while (StopSignals::caught() == 0) {
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) break;
      const std::size_t i = todo[k];
      try {
        run_one(w, i);
      } catch (const Interrupted&) {
        frac[static_cast<std::size_t>(w)].store(-1.0);
        break;
      } catch (const std::exception& e) {
        frac[static_cast<std::size_t>(w)].store(-1.0);
        const SweepPoint& pt = points[i];
        std::lock_guard<std::mutex> lock(mu);
        out.errors.push_back(fmt::format("point {} ({}): {}", pt.index, pt.label(), e.what()));
        if (!opt.quiet)
          std::fprintf(stderr, "%s%s: point %zu (%s) failed: %s\n", tty ? "\n" : "", opt.label.c_str(),
                       pt.index, pt.label().c_str(), e.what());
      }
    }
  }

  // `jobs` workers, and on a terminal a thread redrawing the status line twice a second.
  void run_workers(int jobs) {
    std::vector<std::thread> threads;
    std::atomic<bool> finished{false};
    std::thread monitor;
    if (tty && !todo.empty())
      monitor = std::thread([&] {
        while (!finished.load()) {
          {
            std::lock_guard<std::mutex> lock(mu);
            status(false);
          }
          for (int t = 0; t < 5 && !finished.load(); ++t)
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
    for (int w = 0; w < jobs; ++w) threads.emplace_back([this, w] { work(w); });
    for (auto& t : threads) t.join();
    finished.store(true);
    if (monitor.joinable()) monitor.join();
    if (tty && !todo.empty()) status(true);
  }
};

}  // namespace

SweepOutcome run_sweep(const std::vector<SweepPoint>& points, const SweepOptions& opt) {
  SweepOutcome out;
  std::vector<json> records(points.size());
  SweepRun run{points,
               opt,
               opt.runner ? opt.runner : PointRunner(run_point),
               opt.out / "points",
               !opt.out.empty(),
               !opt.quiet && ::isatty(STDERR_FILENO),
               SweepClock::now(),
               out,
               records};
  if (run.on_disk) io::ensure_writable_dir(run.pdir);

  // 1. Finished points are reused.
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (run.on_disk) records[i] = cached_record(run.pdir, points[i], opt.index_in_name);
    if (!records[i].is_null())
      ++out.reused;
    else
      run.todo.push_back(i);
  }
  if (!opt.quiet && out.reused > 0)
    std::fprintf(stderr, "%s: %zu of %zu points already finished in %s, %zu to run\n", opt.label.c_str(),
                 out.reused, points.size(), opt.out.c_str(), run.todo.size());

  // 2. Workers; SIGINT/SIGTERM finish the running points' files and stop.
  int jobs = opt.jobs > 0 ? opt.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, run.todo.size()))));
  run.frac = std::vector<std::atomic<double>>(static_cast<std::size_t>(jobs));
  for (auto& f : run.frac) f.store(-1.0);
  StopSignals::clear();
  std::optional<StopSignals> stop_signals(std::in_place);
  run.run_workers(jobs);
  run.report_warnings();
  stop_signals.reset();
  out.interrupted = StopSignals::caught() != 0;

  for (auto& r : records)
    if (!r.is_null()) out.records.push_back(std::move(r));
  std::sort(out.records.begin(), out.records.end(), [](const json& a, const json& b) {
    return a["index"].get<std::size_t>() < b["index"].get<std::size_t>();
  });
  out.computed = run.done.load();
  out.collisions = run.collisions.load();
  out.wall_s = run.elapsed();
  return out;
}

// ---------------------------------------------------------------------------------------------
json flat_row(const json& rec) {
  json row = json::object();
  if (rec.contains("result")) flatten_into(rec["result"], "", row);
  row["index"] = rec.value("index", std::size_t{0});
  row["hash"] = rec.value("hash", "");
  return row;
}

std::string rows_to_csv(const std::vector<json>& rows) {
  std::vector<std::string> cols{"index", "hash"};
  {
    std::vector<std::string> rest;
    for (const auto& r : rows)
      for (auto it = r.begin(); it != r.end(); ++it)
        if (it.key() != "index" && it.key() != "hash") rest.push_back(it.key());
    std::sort(rest.begin(), rest.end());
    rest.erase(std::unique(rest.begin(), rest.end()), rest.end());
    cols.insert(cols.end(), rest.begin(), rest.end());
  }
  std::string s = io::csv_row(cols);
  for (const auto& r : rows) {
    std::vector<std::string> cells;
    for (const auto& c : cols) cells.push_back(r.contains(c) ? csv_text(r[c]) : "");
    s += io::csv_row(cells);
  }
  return s;
}

std::string rows_to_jsonl(const std::vector<json>& rows) {
  std::string s;
  for (const auto& r : rows) s += r.dump() + "\n";
  return s;
}

std::vector<json> read_point_records(const fs::path& dir) {
  std::vector<json> out;
  const fs::path pdir = dir / "points";
  std::error_code ec;
  if (!fs::is_directory(pdir, ec))
    throw std::runtime_error(fmt::format("{}: no points/ folder (not a sweep folder?)", dir.string()));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(pdir, ec))
    if (e.path().extension() == ".json" && e.path().filename().string()[0] != '.') files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    try {
      out.push_back(json::parse(io::read_file(f)));
    } catch (const json::exception& e) {
      throw std::runtime_error(fmt::format("{}: not a point record: {}", f.string(), e.what()));
    }
  }
  std::sort(out.begin(), out.end(),
            [](const json& a, const json& b) { return a.value("index", 0ul) < b.value("index", 0ul); });
  return out;
}

// ---------------------------------------------------------------------------------------------
json plot_to_json(const PlotDesc& p) {
  json j;
  j["title"] = p.title;
  j["xlabel"] = p.xlabel;
  j["ylabel"] = p.ylabel;
  j["logx"] = p.logx;
  j["logy"] = p.logy;
  j["text"] = p.text;
  j["series"] = json::array();
  for (const auto& s : p.series)
    j["series"].push_back({{"name", s.name}, {"x", s.x}, {"y", s.y}, {"yerr", s.yerr}, {"style", s.style}});
  return j;
}

}  // namespace microbed::study
