#pragma once
// Data out to the tools physicists already use (docs/EXPORTS.md):
//   - TrajectoryWriter: extended XYZ (the ASE/OVITO convention), plain or gzip (`.xyz.gz`), one frame per
//     call, streamed to a temporary name and renamed into place by finish();
//   - EventLog: every collision as one record of a numpy structured array (.npy), streamed in chunks,
//     its header (the record count) patched by finish(), then renamed into place;
//   - sidecar_json: the FILE.json beside a data file (parameters, seed, version, command line, fields).
// A writer that is destroyed without finish() removes its temporary file: nothing half-written is left.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "microbed/engine.hpp"

namespace microbed {

// The sidecar of a data file: `traj.xyz` -> `traj.json`, `traj.xyz.gz` -> `traj.json`, `e.npy` -> `e.json`.
std::filesystem::path sidecar_path(const std::filesystem::path& data);
// Its content: what the file is, the parameters (params_to_json), seed, version, command line, the fields.
nlohmann::json sidecar_json(const std::string& what, const Params& p, const std::string& command,
                            const nlohmann::json& fields);

// A file written under a temporary name in its folder and renamed into place by commit(); removed when
// the object dies uncommitted. Plain stdio, or zlib when `gzip`.
class StagedFile {
 public:
  StagedFile(const std::filesystem::path& path, bool gzip);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  void write(const void* data, std::size_t n);  // throws std::runtime_error naming the path
  // Rewrite `n` bytes at `offset` from the start (plain files only; the header of an .npy).
  void overwrite(std::uint64_t offset, const void* data, std::size_t n);
  void commit();  // flush, fsync, rename; throws std::runtime_error naming the path
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_, tmp_;
  std::FILE* f_ = nullptr;
  void* gz_ = nullptr;  // gzFile
  bool done_ = false;
};

// Extended XYZ: line 1 the rod count, line 2 the frame's properties (Lattice, Properties, Time, cycle,
// plate_z, plate_v, pbc and the run's n, law, gamma, g_scale, tc, seed, microbed_version), then one line
// per rod from the bottom: `Fe 0 0 z 0 0 v id` (m, m/s, 0-based id). Lattice: d wide, as tall as the
// highest rod so far plus d.
class TrajectoryWriter {
 public:
  TrajectoryWriter(const std::filesystem::path& path, const Params& p);  // .xyz, or .xyz.gz for gzip
  void frame(const Engine& e);
  // A frame from recorded data (the dashboard's space-time trace): heights z (m) and velocities v (m/s) from
  // the bottom, the plate's position and velocity, the time in s and in cycles.
  void frame(double time_s, double t_cycles, double plate_z, double plate_v, const std::vector<double>& z,
             const std::vector<double>& v);
  void finish();
  std::uint64_t frames() const { return frames_; }

 private:
  StagedFile file_;
  std::string fixed_;  // the run's part of line 2
  double top_ = 0;     // highest rod centre so far, m
  std::uint64_t frames_ = 0;
  std::vector<double> z_, v_;
  std::string buf_;
};

// One record per collision: t (f8, s since the start), kind (u1: 0 rod-rod, 1 rod-plate, 2 rod on the
// resting stack), i (i4, the upper rod, 0-based), v_below, v_above (f8, m/s, just before the impact), r (f8,
// the restitution applied), flags (u1: bit 0 TC-flagged, bit 1 ended in rest or a merge). Packed: 38 bytes.
class EventLog : public CollisionObserver {
 public:
  static constexpr std::size_t kRecordBytes = 38;
  EventLog(const std::filesystem::path& path, const Params& p, std::uint64_t max_records);
  void on_collision(const Collision& c) override;
  void finish();  // the header gets the count, the file its name
  std::uint64_t written() const { return written_; }
  std::uint64_t dropped() const { return dropped_; }
  static nlohmann::json fields();  // names, types and meanings, for the sidecar

 private:
  void flush_chunk();
  StagedFile file_;
  double period_;
  std::uint64_t max_, written_ = 0, dropped_ = 0;
  std::vector<unsigned char> chunk_;
};

}  // namespace microbed
