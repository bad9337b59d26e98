#include "microbed/app/cli.hpp"

#include <cstdio>
#include <stdexcept>

#include "microbed/engine.hpp"

namespace microbed::cli {

void add_run_options(CLI::App& app, RunArgs& args) {
  for (const RunOption& o : run_options()) {
    const std::string name(o.name);
    if (o.kind == OptionKind::Flag) {
      // A flag on the command line; `name = true` in TOML.
      if (name == "validate") app.add_flag("--validate", args.validate, help_text(o));
      continue;
    }
    app.add_option_function<std::string>(
           "--" + name, [&args, name](const std::string& s) { args.given[name] = s; }, help_text(o))
        ->type_name(std::string(o.type));
  }
  add_noted_option(app, "--preset", args.preset, args.preset_given,
                   "a preset from assets/presets (e.g. paper-default, paper-crc, hard-regime)")
      ->type_name("NAME");
  add_noted_option(app, "--config", args.config, args.config_given,
                   "a TOML file setting any run option (command line wins)")
      ->type_name("FILE");
}

CLI::Validator non_empty(const std::string& what) {
  return CLI::Validator(
      [what](std::string& s) -> std::string {
        return s.empty() ? "'' is empty; needs " + what : std::string();
      },
      "");
}

std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* cmd) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::printf("microbed %s\n", MICROBED_VERSION);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (auto& ch : msg)
      if (ch == '\n') ch = ' ';
    std::fprintf(stderr, "microbed %s: %s (see microbed %s --help)\n", cmd, msg.c_str(), cmd);
    return 2;
  }
  return std::nullopt;
}

int guarded_main(const char* command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "microbed %s: %s\n", command, e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "microbed %s: %s\n", command, e.what());
    return 2;
  } catch (const ValidationError& e) {
    std::fprintf(stderr, "microbed %s: validation failed: %s\n", command, e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "microbed %s: %s\n", command, e.what());
    return 1;
  }
}

}  // namespace microbed::cli
