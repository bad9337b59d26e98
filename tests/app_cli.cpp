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
#include "microbed/suggest.hpp"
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

namespace {
// The one line `cli::parse` prints for argv (after "microbed run: "), or "" when it parses.
std::string parse_line(std::vector<std::string> args) {
  CLI::App app{"test", "run"};
  cli::RunArgs ra;
  cli::add_run_options(app, ra);
  app.add_option("--out", ra.config, "an output folder")->type_name("DIR");
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_line(app, e, "run");
  }
  return {};
}
}  // namespace

TEST_CASE("suggestions: the nearest names by edit distance, case and leading dashes aside") {
  const std::vector<std::string> opts = {"--gamma", "--g-scale", "--n", "--r", "--seed", "--frames"};
  CHECK(closest_names("--gama", opts) == std::vector<std::string>{"--gamma"});
  CHECK(closest_names("--Gamma", opts) == std::vector<std::string>{"--gamma"});
  CHECK(closest_names("--gscale", opts) == std::vector<std::string>{"--g-scale"});
  CHECK(closest_names("-n", opts) == std::vector<std::string>{"--n"});
  CHECK(closest_names("--frame", opts) == std::vector<std::string>{"--frames"});
  CHECK(closest_names("--gmama", opts) == std::vector<std::string>{"--gamma"});  // two neighbours swapped
  CHECK(closest_names("--x", opts) == std::vector<std::string>{"--n", "--r"});   // ties: all of them
  CHECK(closest_names("--bogus", opts).empty());                                 // nothing near: no guess
  CHECK(did_you_mean("rnu", {"run", "sweep", "merge"}) == " (did you mean run?)");
  CHECK(did_you_mean("xyz", {"run", "sweep"}).empty());
  CHECK(edit_distance("kitten", "sitting") == 3);
}

TEST_CASE("suggestions: law names in any case, and a near miss named") {
  CHECK(parse_law("VDRC") == Law::Vdrc);
  CHECK(parse_law("McNamara-Falcon") == Law::McNamaraFalcon);
  CHECK(!parse_law("vdrcx"));
  CHECK(!parse_law("-crc"));
  CHECK(law_suggestion("bizzon") == " (did you mean bizon?)");
  CHECK(law_suggestion("mcnamara") == " (did you mean mcnamara-falcon?)");  // the start of a name
  CHECK(law_suggestion("foo").empty());
  CHECK(parse_run({"run", "--law", "CRC"}).law == Law::Crc);
  CHECK_THROWS_WITH_AS(parse_run({"run", "--law", "VDRX"}), doctest::Contains("(did you mean vdrc?)"),
                       cli::UsageError);
}

TEST_CASE("parse errors: CLI11's messages rewritten in one line naming the option") {
  CHECK(parse_line({"run", "--gamma", "5"}).empty());
  CHECK(parse_line({"run", "--gama", "5"}) == "unknown option '--gama' (did you mean --gamma?)");
  CHECK(parse_line({"run", "--gamma", "5", "--gscale", "1"}) ==
        "unknown option '--gscale' (did you mean --g-scale?)");
  CHECK(parse_line({"run", "-n", "5"}) == "unknown option '-n' (did you mean --n?)");
  CHECK(parse_line({"run", "--bogus", "5"}) == "unknown option '--bogus' (see microbed run --help)");
  CHECK(parse_line({"run", "7"}).rfind("unexpected argument '7'", 0) == 0);
  CHECK(parse_line({"run", "--gamma", "5", "--gamma", "6"}) == "option --gamma given 2 times; give it once");
  CHECK(parse_line({"run", "--gamma"}).rfind("option --gamma needs a value", 0) == 0);
  // The message names the option, in the order given, and is one line.
  const std::string l = parse_line({"run", "--gama", "5", "--seeed", "2"});
  CHECK(l.find("'--gama'") != std::string::npos);
  CHECK(l.find('\n') == std::string::npos);
}
