#pragma once
// Shared command-line plumbing: every command that runs a column (run, sweep, render, explore)
// takes the same run options, from one place, so names, units and defaults never drift.
//
// Errors: a bad value throws UsageError with one line naming the value and what is allowed; the
// command's main prints "microbed: <message>" on stderr and exits with status 2.
#include <stdexcept>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "microbed/params.hpp"

namespace microbed::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The raw options as typed (strings where parsing must be strict), before presets/config merge.
struct RunArgs {
  std::string preset, config;
  bool preset_given = false, config_given = false;  // given, even if empty (an error then)
  // Each option keeps its text so a config file value can be overridden only when given.
  std::map<std::string, std::string> given;  // option name -> value text from the command line
  bool validate = false;
};

// Add every run option (--n --law --r --eps --vc --gamma --g-scale --a0 --cycles --warmup
// --samples-per-cycle --tc --seed --r-pdf --preset --config --validate, plus --r-bins --v-bins
// --v-range) to `app`. Call resolve() after app.parse().
void add_run_options(CLI::App& app, RunArgs& args);
// Merge: defaults <- preset <- config file <- command line. Validates; throws UsageError.
Params resolve(const RunArgs& args);
// Apply one option (name without dashes, e.g. "g-scale") from its text to p; throws UsageError.
void apply_option(Params& p, const std::string& name, const std::string& value);
// Read a TOML preset/config file into p; throws UsageError naming the file and the problem.
void apply_toml_file(Params& p, const std::string& path);
// Find a preset file by name in assets/presets; throws UsageError listing the known presets.
std::string preset_path(const std::string& name);
// Read a PDF of r from CSV (columns r_lo,r_hi,density or r,density); throws UsageError.
void load_r_pdf(Params& p);
// Parse argv into app. Returns an exit status when the command must stop (help printed: 0; a parse
// error printed as one line: 2), nothing when it should go on.
std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* cmd);
// Run `body` and map exceptions to exit codes: UsageError/CLI11 errors -> 2 with one line.
int guarded_main(const char* command, const std::function<int()>& body);
// A CLI11 check that refuses an empty value (`--out ''`), whose message names what is needed, e.g.
// non_empty("a folder name"). Through cli::parse it is one line, exit status 2.
CLI::Validator non_empty(const std::string& what);
// The output folder given with `option` (e.g. "--out"): created with its missing parents and proved
// writable by creating (and removing) a file in it. Bad: UsageError "<option> '<dir>': <reason>", and
// every folder this call created is removed again (bad input leaves nothing behind). keep = false
// removes the folders it created on success too (a check only; the command creates it when it writes).
void usable_out_dir(const std::string& option, const std::string& dir, bool keep = true);
// The output file given with `option`: a file name (not empty, not a folder) whose folder exists and is
// writable (the folder is not created: a typo would silently make folders); UsageError otherwise.
void usable_out_file(const std::string& option, const std::string& file);
// The assets folder (presets, colour maps, shaders).
std::string assets_dir();

}  // namespace microbed::cli
