#pragma once
// Writing a run's results to a folder (all writes atomic) and shared CLI progress/summary helpers.
#include <cstdio>
#include <string>

#include "microbed/run.hpp"

namespace microbed {
// summary.json, pdf_r.csv (all, pair, plate), pdf_v.csv, series.csv, r_sequence.npy (if kept) and its
// sidecar r_sequence.json (parameters, version, `command`, the field).
void write_run_outputs(const RunResult& r, const std::string& dir, const std::string& command = "");
std::string histogram_csv(const std::vector<const Histogram*>& h, const std::vector<std::string>& names,
                          const char* x_name);
// Progress on stderr: a bar on a terminal, plain lines every 10% otherwise.
Progress stderr_progress(const std::string& label);
void print_summary(std::FILE* out, const RunResult& r);
}  // namespace microbed
