#pragma once
// Exact checkpoints of a Session (run --save-state, --checkpoint-every, --resume; docs/EXPORTS.md,
// "Checkpoints").
//
// A checkpoint is everything a Session holds in memory that the rest of a run can depend on: the engine
// (rods with their TC memories and bonds, the resting stack, clocks and epoch, the scheduler's arrays as
// they are, the RNG, the lasting model's rate window, counters), the measurement (histograms, batch means,
// sums, the r sequence and the series when kept, the open dissipation interval), the protocol position
// (warm-up done, measuring, t0, grid index, sample limit, the statistics' origin) and the parameters.
// Doubles are stored as their raw bits, so a restored Session continues exactly as the saved one would
// have: the same events in the same order, the same samples, to the last bit. What is derived from the
// parameters (the laws' tables, the plate's constants) is rebuilt by the same code from the same
// parameters; pointers (observers, the scheduler's prefetch hint) are re-attached, not stored; the
// dashboard's wall-clock rate meter restarts.
//
// File layout (little-endian, x86-64):
//   "MBCKPT\0\0"      8 bytes, magic
//   u32 format         kCheckpointFormat
//   u64 payload bytes  P
//   payload            P bytes (program version, then the Session, see checkpoint.cpp)
//   u32 CRC-32         zlib's crc32 of everything before it (magic, format, size and payload)
// A file that is not one, is of another format or program version, is truncated or fails its checksum is
// refused with a CheckpointError of one line naming the file.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "microbed/params.hpp"

namespace microbed {

class Session;

inline constexpr std::uint32_t kCheckpointFormat = 2;
inline constexpr char kCheckpointMagic[8] = {'M', 'B', 'C', 'K', 'P', 'T', '\0', '\0'};

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The checkpoint file of s (its bytes), and the same written atomically (io::write_atomic: temporary
// name, fsync, rename). The Session is not changed.
std::string save_checkpoint(const Session& s);
void write_checkpoint(const std::filesystem::path& file, const Session& s);
// A Session restored from checkpoint bytes (`name` names them in errors). `adjust` may change the
// parameters before the Session is built; only what the engine and the measurement do not read may change
// (run --resume sets cycles, the planned length of the measurement). Throws CheckpointError.
std::unique_ptr<Session> load_checkpoint(std::string_view bytes, const std::string& name,
                                         const std::function<void(Params&)>& adjust = {});
std::unique_ptr<Session> read_checkpoint(const std::filesystem::path& file,
                                         const std::function<void(Params&)>& adjust = {});

namespace ckpt {

// The payload's byte stream: fixed-size values as their bytes, vectors and strings with a u64 length.
class Writer {
 public:
  template <class T>
  void put(const T& x) {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>);
    const auto* p = reinterpret_cast<const char*>(&x);
    buf_.append(p, sizeof(T));
  }
  void put_bool(bool b) { put<std::uint8_t>(b ? 1 : 0); }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf_.append(s);
  }
  template <class V>
  void put_vec(const V& v) {
    using T = typename V::value_type;
    static_assert(std::is_arithmetic_v<T>);
    put<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_params(const Params& p);
  std::string& bytes() { return buf_; }

 private:
  std::string buf_;
};

// Reads what Writer wrote; every read is bounds-checked (CheckpointError "malformed ...").
class Reader {
 public:
  explicit Reader(std::string_view b) : b_(b) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>);
    need(sizeof(T), "a value");
    T x;
    std::memcpy(&x, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return x;
  }
  bool get_bool();
  std::string get_string();
  template <class V>
  void get_vec(V& v) {
    using T = typename V::value_type;
    static_assert(std::is_arithmetic_v<T>);
    const auto n = get<std::uint64_t>();
    if (n > (b_.size() - pos_) / sizeof(T)) fail("a vector longer than the file");
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  // A vector of exactly n elements (an array whose size the parameters fix).
  template <class V>
  void get_vec_n(V& v, std::size_t n, const char* what) {
    get_vec(v);
    if (v.size() != n) fail(what);
  }
  // An enum stored as a u8, checked against its number of values.
  template <class E>
  E get_enum(int count, const char* what) {
    const auto x = get<std::uint8_t>();
    if (x >= count) fail(what);
    return static_cast<E>(x);
  }
  Params get_params();
  bool at_end() const { return pos_ == b_.size(); }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void need(std::size_t n, const char* what) const {
    if (n > b_.size() - pos_) fail(std::string("ends inside ") + what);
  }
  std::string_view b_;
  std::size_t pos_ = 0;
};

}  // namespace ckpt
}  // namespace microbed
