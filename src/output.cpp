#include "microbed/output.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "microbed/export.hpp"
#include "microbed/io.hpp"

namespace microbed {

namespace fs = std::filesystem;

std::string histogram_csv(const std::vector<const Histogram*>& h, const std::vector<std::string>& names,
                          const char* x_name) {
  std::string s = fmt::format("{}_lo,{}_hi,{}", x_name, x_name, x_name);
  for (const auto& n : names) s += ",density_" + n + ",count_" + n;
  s += "\n";
  const Histogram& ref = *h.front();
  for (int b = 0; b < ref.bins(); ++b) {
    s += fmt::format("{:.10g},{:.10g},{:.10g}", ref.lo + b * ref.width(), ref.lo + (b + 1) * ref.width(),
                     ref.center(b));
    for (const Histogram* x : h) s += fmt::format(",{:.10g},{:.0f}", x->density(b), x->counts[b]);
    s += "\n";
  }
  return s;
}

void write_run_outputs(const RunResult& r, const std::string& dir, const std::string& command) {
  const fs::path d(dir);
  const Measurement& m = *r.measurement;
  io::write_atomic(d / "pdf_r.csv",
                   histogram_csv({&m.r_all, &m.r_pair, &m.r_plate}, {"all", "pair", "plate"}, "r"));
  io::write_atomic(d / "pdf_v.csv", histogram_csv({&m.v_hist}, {"v"}, "v"));
  std::string s = "t_cycles,lambda,zbar,zcm_d,energy,n_resting\n";
  for (const auto& row : m.series)
    s += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.0f}\n", row.t_cycles, row.lambda_inst,
                     row.zbar_inst, row.zcm_d, row.energy, row.n_resting);
  io::write_atomic(d / "series.csv", s);
  io::write_atomic(d / "r_sequence.npy", io::npy_f64(m.r_sequence));
  auto side =
      sidecar_json("microbed r sequence (numpy float64 array)", r.params, command,
                   {{"r",
                     "f8: the restitution of every bounce of the measurement, in collision order (1 "
                     "where the TC guard made it elastic); a landing into rest and a merge are no "
                     "bounce and are left out (the event log holds them with r = 0 and flags bit 1)"}});
  side["length"] = m.r_sequence.size();
  side["truncated"] = m.r_sequence_truncated;
  io::write_atomic(d / "r_sequence.json", side.dump(2) + "\n");
  auto j = r.to_json();
  j["r_sequence_length"] = m.r_sequence.size();
  j["r_sequence_truncated"] = m.r_sequence_truncated;
  io::write_atomic(d / "summary.json", j.dump(2) + "\n");  // last: its presence means the folder is complete
}

}  // namespace microbed
