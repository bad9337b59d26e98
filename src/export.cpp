#include "microbed/export.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "microbed/io.hpp"
#include "microbed/run.hpp"

namespace microbed {

namespace fs = std::filesystem;

fs::path sidecar_path(const fs::path& data) {
  std::string name = data.filename().string();
  for (const char* ext : {".xyz.gz", ".xyz", ".npy"}) {
    const std::string e(ext);
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) {
      name.resize(name.size() - e.size());
      break;
    }
  }
  return data.parent_path() / (name + ".json");
}

nlohmann::json sidecar_json(const std::string& what, const Params& p, const std::string& command,
                            const nlohmann::json& fields) {
  nlohmann::json j;
  j["what"] = what;
  j["microbed_version"] = MICROBED_VERSION;
  j["command"] = command;
  j["seed"] = p.seed;
  j["params"] = params_to_json(p);
  j["fields"] = fields;
  return j;
}

// ---- StagedFile ----------------------------------------------------------------------------------

StagedFile::StagedFile(const fs::path& path, bool gzip) : path_(path) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  tmp_ = dir / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(counter++));
  if (gzip) {
    gz_ = gzopen(tmp_.c_str(), "wb6");
    if (!gz_)
      throw std::runtime_error("cannot write '" + path.string() + "': " + std::strerror(errno) +
                               " (the folder must exist and be writable)");
  } else {
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (!f_)
      throw std::runtime_error("cannot write '" + path.string() + "': " + std::strerror(errno) +
                               " (the folder must exist and be writable)");
  }
}

StagedFile::~StagedFile() {
  if (done_) return;
  if (f_) std::fclose(f_);
  if (gz_) gzclose(static_cast<gzFile>(gz_));
  ::unlink(tmp_.c_str());
}

void StagedFile::write(const void* data, std::size_t n) {
  if (n == 0) return;
  bool ok;
  if (gz_)
    ok = gzwrite(static_cast<gzFile>(gz_), data, static_cast<unsigned>(n)) == static_cast<int>(n);
  else
    ok = std::fwrite(data, 1, n, f_) == n;
  if (!ok) throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
}

void StagedFile::overwrite(std::uint64_t offset, const void* data, std::size_t n) {
  if (!f_) throw std::logic_error("StagedFile::overwrite on a gzip stream");
  const long here = std::ftell(f_);
  if (std::fseek(f_, static_cast<long>(offset), SEEK_SET) != 0 || std::fwrite(data, 1, n, f_) != n ||
      std::fseek(f_, here, SEEK_SET) != 0)
    throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
}

void StagedFile::commit() {
  if (done_) return;
  bool ok = true;
  int err = 0;
  if (gz_) {
    ok = gzclose(static_cast<gzFile>(gz_)) == Z_OK;
    gz_ = nullptr;
    err = errno;
    // gzclose does not fsync: reopen the finished file to make it durable before the rename.
    const int fd = ok ? ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC) : -1;
    if (fd >= 0) {
      ok = ::fsync(fd) == 0;
      err = errno;
      ::close(fd);
    }
  } else {
    ok = std::fflush(f_) == 0 && ::fsync(::fileno(f_)) == 0;
    err = errno;
    ok = std::fclose(f_) == 0 && ok;
    f_ = nullptr;
  }
  if (!ok || ::rename(tmp_.c_str(), path_.c_str()) != 0) {
    if (ok) err = errno;
    ::unlink(tmp_.c_str());
    done_ = true;
    throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(err));
  }
  done_ = true;
}

// ---- TrajectoryWriter -----------------------------------------------------------------------------

namespace {
bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}
}  // namespace

TrajectoryWriter::TrajectoryWriter(const fs::path& path, const Params& p)
    : file_(path, ends_with(path.filename().string(), ".gz")) {
  fixed_ = fmt::format(
      " pbc=\"F F F\" n={} law={} gamma={:.17g} g_scale={:.17g} tc={:.17g} seed={} microbed_version={}", p.n,
      law_name(p.law), p.gamma, p.g_scale, p.tc_s(), p.seed, MICROBED_VERSION);
}

void TrajectoryWriter::frame(const Engine& e) {
  e.state(z_, v_);
  frame(e.time_s(), e.time_cycles(), e.plate_z(), e.plate_v(), z_, v_);
}

void TrajectoryWriter::frame(double time_s, double t_cycles, double plate_z, double plate_v,
                             const std::vector<double>& z, const std::vector<double>& v) {
  for (double x : z) top_ = std::max(top_, x);
  const double box = top_ + kD;
  buf_.clear();
  fmt::format_to(std::back_inserter(buf_),
                 "{}\nLattice=\"{:.17g} 0 0 0 {:.17g} 0 0 0 {:.17g}\" "
                 "Properties=species:S:1:pos:R:3:velocities:R:3:masses:R:1:momenta:R:3:id:I:1 "
                 "Time={:.17g} cycle={:.17g} plate_z={:.17g} plate_v={:.17g}{}\n",
                 z.size(), kD, kD, box, time_s, t_cycles, plate_z, plate_v, fixed_);
  for (std::size_t i = 0; i < z.size(); ++i) {
    // Unit masses (the model's rods are of unit mass): the momenta equal the velocities, which ASE's
    // extxyz reader gives back through Atoms.get_velocities() (momenta / masses); `velocities` stays as a
    // plain column (atoms.arrays["velocities"]).
    const double vi = i < v.size() ? v[i] : 0.0;
    fmt::format_to(std::back_inserter(buf_), "Fe 0 0 {:.17g} 0 0 {:.17g} 1 0 0 {:.17g} {}\n", z[i], vi, vi,
                   i);
  }
  file_.write(buf_.data(), buf_.size());
  ++frames_;
}

void TrajectoryWriter::finish() {
  file_.commit();
}

// ---- EventLog ---------------------------------------------------------------------------------------

namespace {
const char* kEventDescr =
    "[('t', '<f8'), ('kind', 'u1'), ('i', '<i4'), ('v_below', '<f8'), ('v_above', '<f8'), ('r', '<f8'), "
    "('flags', 'u1')]";
constexpr std::size_t kReserveDigits = 20;
constexpr std::size_t kChunkRecords = 1 << 15;  // ~1.2 MB per write
}  // namespace

EventLog::EventLog(const fs::path& path, const Params& p, std::uint64_t max_records)
    : file_(path, false), period_(p.period()), max_(max_records) {
  const std::string h = io::npy_header(kEventDescr, 0, kReserveDigits);
  file_.write(h.data(), h.size());
  chunk_.reserve(kChunkRecords * kRecordBytes);
}

void EventLog::on_collision(const Collision& c) {
  if (written_ >= max_) {
    ++dropped_;
    return;
  }
  unsigned char rec[kRecordBytes];
  const double t = c.t_cycles * period_;
  const std::uint8_t kind = c.kind == EventKind::Pair ? 0 : c.kind == EventKind::Plate ? 1 : 2;
  const std::int32_t i = c.kind == EventKind::Pair ? c.i + 1 : c.i;
  const std::uint8_t flags = static_cast<std::uint8_t>((c.tc_elastic ? 1 : 0) | (c.rested ? 2 : 0));
  std::memcpy(rec + 0, &t, 8);
  rec[8] = kind;
  std::memcpy(rec + 9, &i, 4);
  std::memcpy(rec + 13, &c.v_below, 8);
  std::memcpy(rec + 21, &c.v_above, 8);
  std::memcpy(rec + 29, &c.r, 8);
  rec[37] = flags;
  chunk_.insert(chunk_.end(), rec, rec + kRecordBytes);
  ++written_;
  if (chunk_.size() >= kChunkRecords * kRecordBytes) flush_chunk();
}

void EventLog::flush_chunk() {
  file_.write(chunk_.data(), chunk_.size());
  chunk_.clear();
}

void EventLog::finish() {
  flush_chunk();
  const std::string h = io::npy_header(kEventDescr, written_, kReserveDigits);
  file_.overwrite(0, h.data(), h.size());
  file_.commit();
}

nlohmann::json EventLog::fields() {
  return {
      {"t", "f8: time of the collision, s since the start of the run"},
      {"kind", "u1: 0 rod-rod, 1 rod-plate, 2 rod on the resting stack"},
      {"i", "i4: 0-based index of the upper rod (counted from the bottom; 0 for a plate collision)"},
      {"v_below",
       "f8: velocity of the lower body (plate, resting stack or rod i-1) just before the impact, m/s"},
      {"v_above", "f8: velocity of the upper rod i just before the impact, m/s"},
      {"r", "f8: the restitution applied (1 when the TC guard made it elastic, 0 for a rest or a merge)"},
      {"flags", "u1: bit 0 the TC guard flagged it, bit 1 it ended in rest or a merge"},
  };
}

}  // namespace microbed
