#include "microbed/app/cli.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "microbed/engine.hpp"
#include "microbed/suggest.hpp"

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

std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> v;
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_group().empty()) continue;  // hidden: refused with its own message, never suggested
    for (const std::string& l : o->get_lnames()) v.push_back("--" + l);
    for (const std::string& s : o->get_snames()) v.push_back("-" + s);
  }
  return v;
}

namespace {
bool is_number(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}
// "--gamma: At Most 1 required but received 2" -> "--gamma"
std::string subject(const std::string& msg) {
  const auto colon = msg.find(": ");
  return colon == std::string::npos ? std::string() : msg.substr(0, colon);
}
}  // namespace

std::string parse_error_line(const CLI::App& app, const CLI::ParseError& e, const std::string& cmd) {
  const std::string see = " (see microbed " + cmd + " --help)";
  std::string msg = e.what();
  for (auto& ch : msg)
    if (ch == '\n') ch = ' ';
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    const std::vector<std::string> rest = app.remaining();  // in command-line order
    for (const std::string& t : rest)
      if (t.size() > 1 && t[0] == '-' && !is_number(t)) {
        const std::string name = t.substr(0, t.find('='));
        const std::string near = did_you_mean(name, option_names(app));
        return "unknown option '" + name + "'" + (near.empty() ? see : near);
      }
    if (!rest.empty()) return "unexpected argument '" + rest.front() + "': options are --NAME VALUE" + see;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    const std::string name = subject(msg);
    const auto at = msg.find("received ");
    if (msg.find("At Most") != std::string::npos && at != std::string::npos)
      return "option " + name + " given " + msg.substr(at + 9) + " times; give it once";
    if (!name.empty()) {
      const CLI::Option* o = app.get_option_no_throw(name);
      return "option " + name + " needs a value" +
             (o && !o->get_type_name().empty() ? " (" + o->get_type_name() + ")" : std::string()) + see;
    }
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    const auto is = msg.find(" is required");
    if (is != std::string::npos) {
      const std::string name = msg.substr(0, is);
      const CLI::Option* o = app.get_option_no_throw(name);
      if (o && o->get_positional() && o->get_lnames().empty())
        return "missing " + o->get_type_name() + ": " + o->get_description() + see;
      if (o) return "option " + name + " is required: " + o->get_description() + see;
    }
  }
  return msg + see;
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
    std::fprintf(stderr, "microbed %s: %s\n", cmd, parse_error_line(app, e, cmd).c_str());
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
