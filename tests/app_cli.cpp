// The command line over the run-option table (app/cli.cpp, src/options.cpp): every option of the table
// reaches the CLI, TOML, sweep axes and the JSON params under one name, and --help shows Params{}.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "microbed/app/cli.hpp"
#include "microbed/run.hpp"
#include "microbed/sweep.hpp"

using namespace microbed;

namespace {
Params parse_run(std::vector<std::string> args) {
  CLI::App app{"test", "run"};
  cli::RunArgs ra;
  cli::add_run_options(app, ra);
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return cli::resolve(ra);
}
}  // namespace

// Regression (found by the hardening work): an empty --preset '' or --config '' was silently ignored, so
// a script whose variable is unset ran the defaults.
TEST_CASE("edge cli: an empty --config or --preset is refused") {
  CLI::App app;
  cli::RunArgs args;
  cli::add_run_options(app, args);
  const char* argv[] = {"run", "--config", ""};
  app.parse(3, const_cast<char**>(argv));
  CHECK_THROWS_AS(cli::resolve(args), cli::UsageError);
}

TEST_CASE("option table: --help lists every option with its default shown from Params{}") {
  CLI::App app{"test", "run"};
  cli::RunArgs ra;
  cli::add_run_options(app, ra);
  const std::string help = app.help();
  for (const cli::RunOption& o : cli::run_options()) {
    CAPTURE(o.name);
    CHECK(help.find("--" + std::string(o.name)) != std::string::npos);
    if (o.kind != cli::OptionKind::Flag)
      CHECK(help.find("(default " + o.show(Params{}) + ")") != std::string::npos);
  }
}

TEST_CASE(
    "option table: a default typed back changes nothing, and a value lands in one field from the line and "
    "from TOML") {
  const nlohmann::json defaults = params_to_json(Params{});
  for (const cli::RunOption& o : cli::run_options()) {
    if (o.kind == cli::OptionKind::Flag || o.kind == cli::OptionKind::Text) continue;
    CAPTURE(o.name);
    // What --help shows as the default, typed back, changes nothing.
    CHECK(params_to_json(parse_run({"run", "--" + std::string(o.name), o.show(Params{})})) == defaults);
  }
  // One value per kind, on the command line and in a TOML file (with '_' in the key): same Params.
  const std::vector<std::pair<std::string, std::string>> given = {
      {"n", "17"},    {"g-scale", "0.003"}, {"tc", "2e-06"},         {"resting", "off"},
      {"law", "crc"}, {"fast-math", "off"}, {"lasting-count", "40"}, {"seed", "12345678901"}};
  std::vector<std::string> args = {"run"};
  const std::string toml = "/tmp/microbed-app-cli-" + std::to_string(::getpid()) + ".toml";
  {
    std::ofstream f(toml);
    for (const auto& [k, v] : given) {
      args.push_back("--" + k);
      args.push_back(v);
      std::string key = cli::json_key(k);
      const bool text = !std::all_of(
          v.begin(), v.end(), [](char c) { return std::isdigit(c) || c == '.' || c == 'e' || c == '-'; });
      f << key << " = " << (text ? "\"" + v + "\"" : v) << "\n";
    }
  }
  const nlohmann::json from_line = params_to_json(parse_run(args));
  const nlohmann::json from_toml = params_to_json(parse_run({"run", "--config", toml}));
  std::remove(toml.c_str());
  CHECK(from_line == from_toml);
  CHECK(from_line != defaults);
  for (const auto& [k, v] : given) {
    CAPTURE(k);
    const cli::RunOption* o = cli::find_run_option(k);
    REQUIRE(o);
    Params p;
    cli::apply_option(p, k, v);
    CHECK(from_line[cli::json_key(k)] == o->to_json(p));
  }
}

TEST_CASE("option table: sweep axes in one strict order, integers parsed as integers") {
  std::set<int> ranks;
  for (const cli::RunOption& o : cli::run_options())
    if (o.axis_rank >= 0) CHECK(ranks.insert(o.axis_rank).second);
  CHECK(ranks.size() == 20);
  CHECK(*ranks.begin() == 0);
  CHECK(*ranks.rbegin() == 19);                          // no gaps: 0..19
  CHECK(cli::find_run_option("law")->axis_rank == 0);    // slowest
  CHECK(cli::find_run_option("seed")->axis_rank == 19);  // fastest
  CHECK(study::parse_axis_values("lasting-count", "16:32:3") == std::vector<std::string>{"16", "24", "32"});
  CHECK_THROWS_AS(study::parse_axis_values("lasting-count", "1.5"), cli::UsageError);
  CHECK(study::parse_axis_values("contact", "elastic,lasting") ==
        std::vector<std::string>{"elastic", "lasting"});
}
