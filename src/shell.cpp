// Command lines for /bin/sh. See shell.hpp.
#include "microbed/shell.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace microbed::shell {

namespace fs = std::filesystem;

std::string quote(const std::string& w) {
  const bool safe = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_./:=,+@%-", c) != nullptr;
  });
  if (safe) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string words(const std::vector<std::string>& ws) {
  std::string s;
  for (const auto& w : ws) s += (s.empty() ? "" : " ") + quote(w);
  return s;
}

std::string find_in_path(const std::string& prog) {
  const char* p = std::getenv("PATH");
  if (!p) return {};
  const std::string path = p;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t colon = path.find(':', start);
    const std::string dir =
        path.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    const fs::path f = fs::path(dir.empty() ? "." : dir) / prog;
    std::error_code ec;
    if (::access(f.c_str(), X_OK) == 0 && !fs::is_directory(f, ec)) return f.string();
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return {};
}

}  // namespace microbed::shell
