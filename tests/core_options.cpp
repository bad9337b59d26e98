// Documented options used successfully, not only refused: every preset loads and gives the parameters its
// file states; --r-pdf reads both documented formats to the same edges and densities; --contact and --tc
// change what they should (merges, TC-elastic collisions); --preset and --config together, the command
// line winning over both.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "microbed/options.hpp"
#include "microbed/run.hpp"

using namespace microbed;
namespace fs = std::filesystem;

namespace {

struct TempFile {
  std::string path;
  TempFile(const std::string& text, const char* ext) {
    static int counter = 0;
    path = (fs::temp_directory_path() /
            ("microbed-options-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext))
               .string();
    std::ofstream(path, std::ios::binary) << text;
  }
  ~TempFile() { std::remove(path.c_str()); }
};

Params resolve_with(const std::string& preset, const std::string& config,
                    const std::map<std::string, std::string>& given) {
  cli::RunArgs a;
  a.preset = preset;
  a.preset_given = !preset.empty();
  a.config = config;
  a.config_given = !config.empty();
  a.given = given;
  return cli::resolve(a);
}

// The key = value lines of a preset file, read here independently of the program's TOML reader (strings
// unquoted), description left out.
std::map<std::string, std::string> preset_lines(const fs::path& f) {
  std::map<std::string, std::string> kv;
  std::ifstream in(f);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (line.empty() || line[0] == '#' || eq == std::string::npos) continue;
    auto trim = [](std::string s) {
      const auto b = s.find_first_not_of(" \t\""), e = s.find_last_not_of(" \t\"\r");
      return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
    };
    const std::string k = trim(line.substr(0, eq));
    if (k != "description") kv[k] = trim(line.substr(eq + 1));
  }
  return kv;
}

}  // namespace

TEST_CASE("options: every preset in assets/presets loads and gives the parameters its file states") {
  // The presets the README documents, exactly: a missing, renamed or undocumented one fails.
  const std::set<std::string> documented{"paper-default", "paper-crc", "paper-g",
                                         "paper-bizon",   "paper-n30", "hard-regime"};
  std::set<std::string> found;
  for (const auto& ent : fs::directory_iterator(fs::path(MICROBED_TEST_DIR) / ".." / "assets" / "presets")) {
    if (ent.path().extension() != ".toml") continue;
    const std::string name = ent.path().stem().string();
    found.insert(name);
    CAPTURE(name);
    const Params p = resolve_with(name, "", {});
    const nlohmann::json j = params_to_json(p);
    const auto kv = preset_lines(ent.path());
    CHECK(kv.size() >= 4);  // every preset states at least N, the law, Γ and g
    for (const auto& [k, v] : kv) {
      CAPTURE(k);
      std::string key = k;
      for (auto& ch : key)
        if (ch == '-') ch = '_';
      REQUIRE(j.contains(key));
      if (j[key].is_string())
        CHECK(j[key].get<std::string>() == v);
      else
        CHECK(j[key].get<double>() == std::stod(v));  // decimal literals: parsed to the same double
    }
    // What a preset does not state is the default.
    const Params def;
    if (!kv.count("seed")) CHECK(p.seed == def.seed);
    if (!kv.count("samples-per-cycle")) CHECK(p.samples_per_cycle == def.samples_per_cycle);
  }
  CHECK(found == documented);
}

TEST_CASE("options: --r-pdf reads r_lo,r_hi,density and r,density to the same bins") {
  // Three bins of width 0.05 on [0.85, 1.0], densities 2, 4, 14 / 3 (normalised: 0.05 (2 + 4 + 14/3) ≠ 1 on
  // purpose; the law normalises), once as edges and once as centres.
  const TempFile edges("r_lo,r_hi,density\n0.85,0.9,2\n0.9,0.95,4\n0.95,1.0,4.6666666666666667\n", ".csv");
  const TempFile centres("# centres\nr,density\n0.875,2\n0.925,4\n0.975,4.6666666666666667\n", ".csv");
  const std::vector<double> want_edges{0.85, 0.9, 0.95, 1.0}, want_dens{2, 4, 14.0 / 3};
  for (const std::string& f : {edges.path, centres.path}) {
    CAPTURE(f);
    const Params p = resolve_with("", "", {{"law", "random"}, {"r-pdf", f}});
    REQUIRE(p.r_pdf_edges.size() == want_edges.size());
    REQUIRE(p.r_pdf_density.size() == want_dens.size());
    // Centres ± half the spacing: the spacing 0.05 is computed from decimal centres, so 1 ulp-scale
    // round-off (1e-15) is allowed; the densities are read as written.
    for (std::size_t i = 0; i < want_edges.size(); ++i)
      CHECK(std::fabs(p.r_pdf_edges[i] - want_edges[i]) < 1e-15);
    for (std::size_t i = 0; i < want_dens.size(); ++i) CHECK(p.r_pdf_density[i] == want_dens[i]);
  }
  // And the law draws from it: with this PDF no r falls below 0.85 (a short run, every collision's r).
  Params p =
      resolve_with("", "", {{"law", "random"}, {"r-pdf", centres.path}, {"cycles", "20"}, {"warmup", "50"}});
  const RunResult r = run_protocol(p);
  REQUIRE(r.measurement);
  const Histogram& h = r.measurement->r_all;
  CHECK(h.total > 100);
  double below = 0;
  for (int b = 0; b < h.bins(); ++b)
    if (h.center(b) < 0.85 - (h.hi - h.lo) / h.bins()) below += h.counts[static_cast<std::size_t>(b)];
  CHECK(below == 0);
}

TEST_CASE("options: --preset, --config and the command line together, the command line wins over both") {
  // paper-crc states n = 10, law crc, r 0.92, gamma 10, g-scale 1e-4; the config overrides n and gamma
  // and adds cycles; the command line overrides gamma again and the seed.
  const TempFile cfg("n = 4\ngamma = 12.5\ncycles = 77\n", ".toml");
  const Params p = resolve_with("paper-crc", cfg.path, {{"gamma", "11"}, {"seed", "9"}});
  CHECK(p.law == Law::Crc);      // preset
  CHECK(p.r_c == 0.92);          // preset
  CHECK(p.g_scale == 1e-4);      // preset
  CHECK(p.n == 4);               // config over preset
  CHECK(p.cycles == 77);         // config over the default
  CHECK(p.gamma == 11);          // command line over config and preset
  CHECK(p.seed == 9);            // command line over the default
  CHECK(p.eps == Params{}.eps);  // nobody: the default
}

TEST_CASE(
    "options: --contact merge merges, --contact elastic and --tc 0 never do, a longer --tc flags more") {
  // A dense, weakly driven column (N = 30, Γ = 2, 1e-4 g; 10 cycles) where some contacts last: ~100
  // merges with merge, ~5 TC-elastic collisions with elastic at t_c = 1e-5 s and ~220 at 1e-3 s (seeds
  // 1-3). The contact model is always named: the default may change.
  const std::map<std::string, std::string> base{{"n", "30"},      {"gamma", "2"},   {"g-scale", "1e-4"},
                                                {"cycles", "10"}, {"warmup", "20"}, {"tc", "1e-5"}};
  auto run = [&](const std::map<std::string, std::string>& extra) {
    std::map<std::string, std::string> all = extra;
    all.insert(base.begin(), base.end());  // extra wins
    return run_protocol(resolve_with("", "", all));
  };
  const RunResult merge = run({{"contact", "merge"}});
  const RunResult elastic = run({{"contact", "elastic"}});
  const RunResult off = run({{"contact", "merge"}, {"tc", "0"}});
  const RunResult longer = run({{"contact", "elastic"}, {"tc", "1e-3"}});
  MESSAGE("merge: merges " << merge.merges << ", tc_elastic " << merge.tc_elastic << "; elastic: merges "
                           << elastic.merges << ", tc_elastic " << elastic.tc_elastic << "; tc 0: merges "
                           << off.merges << ", tc_elastic " << off.tc_elastic
                           << "; elastic, tc 1e-3: " << longer.tc_elastic);
  CHECK(merge.merges > 0);
  CHECK(elastic.merges == 0);  // pure TC: flagged collisions are made elastic, never merged
  CHECK(off.merges == 0);      // no guard: nothing is flagged
  CHECK(off.tc_elastic == 0);
  CHECK(longer.merges == 0);
  // 100 times the t_c flags more collisions: beyond 4 Poisson standard errors of the two counts.
  CHECK(static_cast<double>(longer.tc_elastic) >
        elastic.tc_elastic + 4 * std::sqrt(static_cast<double>(elastic.tc_elastic + longer.tc_elastic)));
  CHECK(merge.to_json()["params"]["contact"] == "merge");
  CHECK(elastic.to_json()["params"]["contact"] == "elastic");
  CHECK(off.to_json()["params"]["tc"].get<double>() == 0);
  CHECK(longer.to_json()["params"]["tc"].get<double>() == 1e-3);
  CHECK(merge.to_json()["merges"].get<std::uint64_t>() == merge.merges);
}
