#pragma once
// The run options: one table that every front end reads. Each option has one entry — its name, the type
// and unit shown in --help, what it means, how it parses into Params, how Params shows it (the default
// in --help is Params{} shown) and its key in the JSON params — and the command line (app/), TOML presets
// and config files, sweep axes, `run --json`'s params and --help are all made from the table, so a name,
// unit or default cannot drift between them. Adding a run option is one entry here plus its Params field.
//
// Errors: a bad value throws UsageError with one line naming the value and what is allowed; the
// command's main prints "microbed <command>: <message>" on stderr and exits with status 2.
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "microbed/params.hpp"

namespace microbed::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How an option's text is read where a list of values is allowed (a sweep axis).
enum class OptionKind {
  Integer,  // whole numbers: a list of numbers, each an integer
  Real,     // numbers: a list (n, a:b:k, log:a:b:k)
  Choice,   // one of a set of words (law, contact, ...): comma-separated words
  Text,     // free text (a file name)
  Flag,     // on the command line a flag without value (--validate); true/false in TOML
};

struct RunOption {
  std::string_view name;  // as on the command line without "--" ("g-scale"); TOML takes g-scale or g_scale
  std::string_view type;  // placeholder shown in --help ("INT", "M/S")
  std::string_view help;  // what it is, its unit and what is allowed (the default is appended)
  OptionKind kind;
  // Grid order when the option is a sweep axis (lower varies slower); -1: never an axis.
  int axis_rank;
  bool always_axis;  // a sweep axis whenever given, even with one value (its column is labelled)
  // Parses `value` into p; throws UsageError "--name 'value': ...".
  void (*set)(Params& p, std::string_view name, const std::string& value);
  // The value as one would type it (the default shown in --help is show(Params{})).
  std::string (*show)(const Params& p);
  // Its value in the JSON params (key: name with '-' as '_'); null when the option does not apply.
  nlohmann::json (*to_json)(const Params& p);
};

// Every run option in the order --help lists them.
std::span<const RunOption> run_options();
// The option called `name` (without dashes), or nullptr.
const RunOption* find_run_option(std::string_view name);
// The JSON key of an option: its name with '-' as '_'.
std::string json_key(std::string_view name);
// The --help text of an option: help + " (default <show(Params{})>)".
std::string help_text(const RunOption& o);

// The raw options as typed (strings where parsing must be strict), before presets/config merge.
struct RunArgs {
  std::string preset, config;
  bool preset_given = false, config_given = false;  // given, even if empty (an error then)
  // Each option keeps its text so a config file value can be overridden only when given.
  std::map<std::string, std::string> given;  // option name -> value text from the command line
  bool validate = false;
};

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
// Read a measured r(v) from --r-table's CSV (header v,r; rows of v in m/s strictly increasing and r in
// [0,1], at least two), with the FNV-1a 64 hash of its bytes; throws UsageError naming the row.
void load_r_table(Params& p);
// What the laws need from files: load_r_pdf for law random, load_r_table whenever --r-table is given.
void load_law_data(Params& p);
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
