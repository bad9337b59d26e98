// The law table through the command layer: every law parses from the command line, is listed by --help
// with its description, is taken (or refused, naming the map's laws) by map --laws and runs a map point,
// runs in --compare; a measured table read from a CSV carries its path and hash into the JSON params.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/compare.hpp"
#include "microbed/law_table.hpp"
#include "microbed/map.hpp"
#include "microbed/run.hpp"

using namespace microbed;

namespace {

struct Files {
  std::filesystem::path dir;
  std::string pdf, table;
  Files() {
    dir = std::filesystem::temp_directory_path() / ("microbed-law-table-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    pdf = (dir / "pdf.csv").string();
    table = (dir / "table.csv").string();
    std::ofstream(pdf) << "r_lo,r_hi,density\n0.6,1.0,2.5\n";
    std::ofstream(table) << "v,r\n0.0001,0.99\n0.01,0.95\n0.3,0.9\n3,0.85\n";
  }
  ~Files() { std::filesystem::remove_all(dir); }
  // The arguments a law needs besides --law.
  std::vector<std::string> for_law(const LawEntry& e) const {
    if (e.law == Law::Random) return {"--r-pdf", pdf};
    if (e.law == Law::Table) return {"--r-table", table};
    return {};
  }
};

Params parse_run(std::vector<std::string> args) {
  CLI::App app{"test", "run"};
  cli::RunArgs ra;
  cli::add_run_options(app, ra);
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return cli::resolve(ra);
}

study::MapArgs parse_map(std::vector<std::string> args) {
  CLI::App app{"test", "map"};
  study::MapArgs a;
  study::add_map_options(app, a);
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return a;
}

}  // namespace

TEST_CASE("law table through the command layer: each law parses, shows in --help, runs in map and compare") {
  const Files f;
  CLI::App help_app{"test", "run"};
  cli::RunArgs ra;
  cli::add_run_options(help_app, ra);
  const std::string help = help_app.help();
  for (const LawEntry& e : law_table()) {
    CAPTURE(e.name);
    // --help: the name with its description.
    CHECK(help.find(std::string(e.name) + " (" + std::string(e.description)) != std::string::npos);
    // The command line: --law NAME (with the file it needs) gives the law; without that file, exit 2.
    std::vector<std::string> args{"run", "--law", std::string(e.name)};
    for (const auto& a : f.for_law(e)) args.push_back(a);
    const Params p = parse_run(args);
    CHECK(p.law == e.law);
    if (!e.needs.empty())
      CHECK_THROWS_WITH_AS(parse_run({"run", "--law", std::string(e.name)}),
                           doctest::Contains(std::string(e.needs).c_str()), cli::UsageError);
    // --compare: beside another law, with the files given.
    const std::string other(law_name(e.law == Law::Crc ? Law::Vdrc : Law::Crc));
    const auto cmp = parse_compare(other + "," + std::string(e.name), !p.r_pdf_density.empty(), false,
                                   !p.r_table_v.empty());
    REQUIRE(cmp.size() == 2);
    CHECK(compare_params(p, cmp)[1].law == e.law);
    // map --laws: a law of the map gives points of that law, which run; another is refused naming the
    // map's laws.
    std::vector<std::string> margs{"map",      "--laws",  other + "," + std::string(e.name),
                                   "--gammas", "10",      "--g-scales",
                                   "1e-4",     "--seeds", "1"};
    for (const auto& a : f.for_law(e)) margs.push_back(a);
    if (e.in_map) {
      const study::MapPlan plan = study::plan_map(parse_map(margs));
      REQUIRE(plan.points.size() == 2);
      Params q = plan.points[1].params;
      CHECK(q.law == e.law);
      q.warmup = 300;
      q.cycles = 20;
      const RunResult r = run_protocol(q);
      CHECK(r.collisions > 0);
      CHECK(std::isfinite(r.lambda));
    } else {
      CHECK_THROWS_WITH_AS(study::plan_map(parse_map(margs)),
                           doctest::Contains(("allowed: " + law_names(", ", LawSet::Map)).c_str()),
                           cli::UsageError);
    }
  }
}

TEST_CASE("law table: a measured table's JSON params carry its path, its rows and the hash of its bytes") {
  const Files f;
  const Params p = parse_run({"run", "--law", "table", "--r-table", f.table});
  REQUIRE(p.r_table_v.size() == 4);
  CHECK(p.r_table_v[2] == 0.3);
  CHECK(p.r_table_r[3] == 0.85);
  const nlohmann::json j = params_to_json(p);
  CHECK(j["law"] == "table");
  CHECK(j["r_table"] == f.table);
  CHECK(j["r_table_rows"] == 4);
  CHECK(j["r_table_hash"].get<std::string>().size() == 16);
  // One byte more (a comment line) is another hash; the rows are the same.
  const std::string other = (f.dir / "other.csv").string();
  std::ofstream(other) << "# another file\nv,r\n0.0001,0.99\n0.01,0.95\n0.3,0.9\n3,0.85\n";
  const Params q = parse_run({"run", "--law", "table", "--r-table", other});
  CHECK(q.r_table_v == p.r_table_v);
  CHECK(params_to_json(q)["r_table_hash"] != j["r_table_hash"]);
  // Another law leaves the hash out of the JSON (and so out of the point hashes of sweeps and maps).
  CHECK(!params_to_json(Params{}).contains("r_table_hash"));
  CHECK(!params_to_json(Params{}).contains("r_table"));
}
