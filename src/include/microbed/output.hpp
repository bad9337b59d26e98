#pragma once
// Writing a run's results to a folder (all writes atomic).
#include <cstdio>
#include <string>

#include "microbed/run.hpp"

namespace microbed {
// summary.json, pdf_r.csv (all, pair, plate), pdf_v.csv, series.csv, r_sequence.npy (if kept) and its
// sidecar r_sequence.json (parameters, version, `command`, the field).
void write_run_outputs(const RunResult& r, const std::string& dir, const std::string& command = "");
std::string histogram_csv(const std::vector<const Histogram*>& h, const std::vector<std::string>& names,
                          const char* x_name);
}  // namespace microbed
