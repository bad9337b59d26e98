#pragma once
// "Save the current data": the frame as JSON (parameters, observables, counters, both PDFs, the
// observables' time series) and the time series as CSV. Pure text builders plus a writer.
#include <string>

#include "microbed/tui/frame.hpp"

namespace microbed::tui {

std::string frame_json(const Frame& f);
std::string series_csv(const Frame& f);
// Write <dir>/<stem>.json, <dir>/<stem>.csv and (when the frame has a space-time trace) <dir>/<stem>.xyz, the
// trace as an extended-XYZ trajectory, atomically; returns the JSON path. Throws
// std::runtime_error naming the path on failure.
std::string save_frame(const Frame& f, const std::string& dir, const std::string& stem);
// A file stem like "explore-20261212-140102-3" (local time, counter k).
std::string save_stem(int k);

}  // namespace microbed::tui
