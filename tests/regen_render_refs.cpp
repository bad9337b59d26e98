// Writes the renderer's reference images (tests/render_references.hpp) — the one way to regenerate them;
// the tests only compare. Usage: microbed_regen_render_refs [--out DIR] [--list] [NAME...]
//   default DIR: the source tree's tests/data/render; NAMEs pick images (default: all of them).
// Run through scripts/regen-render-refs, then look at every image it wrote before committing it.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "render_references.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using microbed::render_refs::all;
  fs::path out = microbed::render_refs::source_dir();
  std::vector<std::string> names;
  bool list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--list") {
      list = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "microbed_regen_render_refs: unknown option '%s' (allowed: --out DIR, --list)\n",
                   a.c_str());
      return 2;
    } else {
      names.push_back(a);
    }
  }
  const auto refs = all();
  for (const auto& n : names) {
    bool known = false;
    for (const auto& r : refs) known |= r.name == n;
    if (!known) {
      std::string allowed;
      for (const auto& r : refs) allowed += (allowed.empty() ? "" : ", ") + r.name;
      std::fprintf(stderr, "microbed_regen_render_refs: no reference image '%s' (allowed: %s)\n", n.c_str(),
                   allowed.c_str());
      return 2;
    }
  }
  if (list) {
    for (const auto& r : refs) std::printf("%s\n", r.name.c_str());
    return 0;
  }
  if (!fs::is_directory(out)) {
    std::fprintf(stderr, "microbed_regen_render_refs: --out '%s': not a folder\n", out.string().c_str());
    return 2;
  }
  try {
    for (const auto& r : refs) {
      bool wanted = names.empty();
      for (const auto& n : names) wanted |= n == r.name;
      if (!wanted) continue;
      const fs::path path = out / r.name;
      microbed::render_refs::write_reference(r.draw(), path);
      std::printf("wrote %s\n", path.string().c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "microbed_regen_render_refs: %s\n", e.what());
    return 1;
  }
  return 0;
}
