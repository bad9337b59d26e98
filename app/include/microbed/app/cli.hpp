#pragma once
// The command line of every command, on CLI11: the run options of the core's table (microbed/options.hpp)
// as CLI options, parsing with one-line errors, and the exit-status mapping of a command's body.
//
// Errors: a bad value throws UsageError with one line naming the value and what is allowed; the
// command's main prints "microbed <command>: <message>" on stderr and exits with status 2.
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "microbed/options.hpp"

namespace microbed::cli {

// Add every run option of the table (run_options(): --n --law ... --v-range, --validate) plus --preset and
// --config to `app`; their texts land in `args`. Call resolve(args) after app.parse().
void add_run_options(CLI::App& app, RunArgs& args);
// Parse argv into app. Returns an exit status when the command must stop (help printed: 0; a parse
// error printed as one line: 2), nothing when it should go on.
// Every CLI11 error becomes microbed's one line: "unknown option '--gama' (did you mean --gamma?)",
// "option --gamma given 2 times; give it once", "option --gamma needs a value (REAL)", "missing DIR...: …".
std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* cmd);
// The text of that line after "microbed <cmd>: ", for a parse error of `app` (after app.parse threw).
std::string parse_error_line(const CLI::App& app, const CLI::ParseError& e, const std::string& cmd);
// The option names of `app` a typo is matched against ("--gamma", "-j"), hidden options left out.
std::vector<std::string> option_names(const CLI::App& app);
// Run `body` and map exceptions to exit codes: UsageError and std::invalid_argument -> 2 with one line,
// ValidationError -> 3, anything else -> 1.
int guarded_main(const char* command, const std::function<int()>& body);
// A CLI11 check that refuses an empty value (`--out ''`), whose message names what is needed, e.g.
// non_empty("a folder name"). Through cli::parse it is one line, exit status 2.
CLI::Validator non_empty(const std::string& what);
// An option whose value lands in `value` and which sets `given` when it is on the command line (for a
// default that depends on whether the option was given).
template <class T>
CLI::Option* add_noted_option(CLI::App& app, const std::string& name, T& value, bool& given,
                              const std::string& help) {
  return app.add_option_function<T>(
      name,
      [&value, &given](const T& v) {
        value = v;
        given = true;
      },
      help);
}

}  // namespace microbed::cli
