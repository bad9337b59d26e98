#pragma once
// Shared helpers of the libFuzzer targets: a per-process scratch file the input is written to
// (the readers under test take a path), and the one rule of every target: UsageError, CLI::ParseError and
// std::invalid_argument are the documented ways to refuse input; any other exception escapes and
// libFuzzer reports it as a crash ("deadly signal" after std::terminate).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace microbed::fuzz {

inline const std::string& scratch_path(const char* ext) {
  static const std::string path = [ext] {
    const char* dir = std::getenv("TMPDIR");
    std::string d = (dir && *dir) ? dir : "/tmp";
    return d + "/microbed-fuzz-" + std::to_string(::getpid()) + ext;
  }();
  return path;
}

inline const std::string& write_scratch(const std::uint8_t* data, std::size_t size, const char* ext) {
  const std::string& path = scratch_path(ext);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

// Fail loudly (libFuzzer saves the input) with a message.
[[noreturn]] inline void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "FUZZ FINDING: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace microbed::fuzz
