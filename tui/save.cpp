#include "microbed/tui/save.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "microbed/export.hpp"
#include "microbed/io.hpp"

namespace microbed::tui {

namespace {
nlohmann::json num(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}
nlohmann::json hist_json(const Histogram& h) {
  nlohmann::json j;
  j["lo"] = h.lo;
  j["hi"] = h.hi;
  j["total"] = h.total;
  j["below"] = h.below;
  j["above"] = h.above;
  std::vector<double> centre, density;
  double sum = 0;
  for (double c : h.counts) sum += c;
  for (int b = 0; b < h.bins(); ++b) {
    centre.push_back(h.center(b));
    density.push_back(sum > 0 ? h.counts[static_cast<size_t>(b)] / (sum * h.width()) : 0.0);
  }
  j["center"] = centre;
  j["density"] = density;
  return j;
}
}  // namespace

std::string frame_json(const Frame& f) {
  const Snapshot& s = f.snap;
  const Params& p = s.params;
  nlohmann::json j;
  j["params"] = {{"n", p.n},
                 {"law", std::string(law_name(p.law))},
                 {"r_c", p.r_c},
                 {"eps", p.eps},
                 {"v_c", p.v_c},
                 {"gamma", p.gamma},
                 {"g_scale", p.g_scale},
                 {"a0_d", p.a0},
                 {"tc_s", p.tc_s()},
                 {"seed", p.seed},
                 {"samples_per_cycle", p.samples_per_cycle}};
  if (p.law == Law::Random) j["params"]["r_pdf"] = {{"edges", p.r_pdf_edges}, {"density", p.r_pdf_density}};
  j["t_cycles"] = s.t_cycles;
  j["stats_since_cycles"] = f.stats_since_cycles;
  j["samples"] = s.samples;
  j["observables"] = {
      {"lambda", num(s.lambda)},
      {"lambda_err", num(s.lambda_err)},
      {"zbar", num(s.zbar)},
      {"zbar_err", num(s.zbar_err)},
      {"tau_d_f", num(s.tau_d_f)},
      {"tau_d_f_err", num(f.series.empty() ? NAN : f.series.back().tau_d_f_err)},
      {"tau_d_f_err_from_energy", num(f.series.empty() ? NAN : f.series.back().tau_d_f_err_energy)},
      {"error_correlation_factor", num(f.series.empty() ? NAN : f.series.back().err_factor)},
      {"mean_energy", num(s.mean_energy)},
      {"p_diss", num(f.p_diss)}};
  j["counters"] = {{"collisions", s.collisions},
                   {"tc_elastic", s.tc_elastic},
                   {"tc_fraction", f.tc_fraction},
                   {"collisions_per_s", s.collisions_per_s}};
  j["state"] = {{"z_m", s.z},
                {"v_m_s", s.v},
                {"plate_z_m", s.plate_z},
                {"plate_v_m_s", s.plate_v},
                {"n_resting", s.n_resting}};
  j["pdf_v"] = hist_json(s.v_hist);
  j["pdf_r"] = hist_json(s.r_hist);
  if (f.tc_fraction > 0.1)
    j["warning"] = "the TC guard made more than 10% of the collisions elastic: the result is the guard's";
  return j.dump(1) + "\n";
}

std::string series_csv(const Frame& f) {
  std::string out = "t_cycles,lambda,lambda_err,zbar,zbar_err,tau_d_f,tau_d_f_err\n";
  char buf[256];
  auto v = [](double x) { return std::isfinite(x) ? x : NAN; };
  for (const auto& p : f.series) {
    std::snprintf(buf, sizeof buf, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", p.t_cycles, v(p.lambda),
                  v(p.lambda_err), v(p.zbar), v(p.zbar_err), v(p.tau_d_f), v(p.tau_d_f_err));
    out += buf;
  }
  return out;
}

std::string save_frame(const Frame& f, const std::string& dir, const std::string& stem) {
  io::ensure_writable_dir(dir);
  const auto base = std::filesystem::path(dir) / stem;
  const auto json = base.string() + ".json";
  io::write_atomic(json, frame_json(f));
  io::write_atomic(base.string() + ".csv", series_csv(f));
  if (!f.trace.empty()) {  // the space-time trace as an extended-XYZ trajectory (OVITO, ASE)
    TrajectoryWriter tw(base.string() + ".xyz", f.snap.params);
    for (const TraceSample& t : f.trace) tw.frame(t.time_s, t.t_cycles, t.plate_z, t.plate_v, t.z, t.v);
    tw.finish();
  }
  return json;
}

std::string save_stem(int k) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "explore-%Y%m%d-%H%M%S", &tm);
  return std::string(buf) + "-" + std::to_string(k);
}

}  // namespace microbed::tui
