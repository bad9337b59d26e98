#pragma once
// Files: every write goes to a temporary name in the same folder and is renamed into place, so a
// reader (or a crash) never sees a half-written file.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace microbed::io {

// Write `data` atomically to `path` (temp file + fsync + rename). Throws std::runtime_error naming
// the path on failure.
void write_atomic(const std::filesystem::path& path, std::string_view data);
// Create `dir` (and parents) and check it is writable; throws std::runtime_error naming it.
void ensure_writable_dir(const std::filesystem::path& dir);
// The header of a 1-D .npy file (NumPy format 1.0) of `count` records of dtype `descr` (a Python literal:
// "'<f8'" or "[('t', '<f8'), ...]"). With reserve_digits, the header has the same length for every count
// of up to that many digits, so a streamed file can patch it in place at the end.
std::string npy_header(const std::string& descr, std::uint64_t count, std::size_t reserve_digits = 0);
// A 1-D little-endian float64 .npy file (NumPy format 1.0).
std::string npy_f64(const std::vector<double>& x);
std::string read_file(const std::filesystem::path& path);  // throws std::runtime_error
// One CSV record (RFC 4180, with "\n" line ends): the fields joined by commas, a field holding a comma, a
// double quote, CR or LF written in double quotes (its quotes doubled). The one CSV writer of the tables.
std::string csv_row(const std::vector<std::string>& fields);

}  // namespace microbed::io
