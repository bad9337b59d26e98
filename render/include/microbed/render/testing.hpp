#pragma once
// Helpers for the renderer's tests (tests/render_*.cpp) and benchmark: hand-made snapshots, temp folders.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "microbed/engine.hpp"
#include "microbed/snapshot.hpp"

namespace render_test {

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("microbed-render-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The paper's default parameters with rods at the given heights (m) and velocities (m/s).
inline microbed::Snapshot snapshot(const std::vector<double>& z, const std::vector<double>& v) {
  microbed::Snapshot s;
  s.params = microbed::scenario::paper_default();
  s.params.n = static_cast<int>(z.size());
  s.z = z;
  s.v = v;
  s.t_cycles = 12.25;
  s.time_s = s.t_cycles * s.params.period();
  s.plate_z = 0;
  s.plate_v = 0;
  s.lambda = std::nan("");
  return s;
}

}  // namespace render_test
