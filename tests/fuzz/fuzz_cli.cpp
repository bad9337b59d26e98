// libFuzzer target: the run options on the command line: microbed::cli::add_run_options, CLI11's parse
// and microbed::cli::resolve (presets, defaults, validation). The input is split into argv at NUL bytes
// and newlines. CLI::ParseError (help and version included), UsageError and std::invalid_argument are
// refusals; anything else escaping is a finding, and so is a resolved Params that validate_all() refuses.
//
// Options that read files are kept to the fuzzer's own scratch paths: --config and --r-pdf values are
// replaced by the scratch file (which holds the whole input), so the fuzzer never opens arbitrary paths
// on the machine (e.g. /dev/zero).
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "microbed/app/cli.hpp"

using namespace microbed;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> words{"run"};
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\0' || c == '\n') {
      words.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) words.push_back(cur);
  if (words.size() > 64) return 0;
  const std::string& scratch = fuzz::write_scratch(data, size, ".txt");
  for (std::size_t i = 1; i < words.size(); ++i) {
    const std::string& w = words[i];
    const bool file_opt = w == "--config" || w == "--r-pdf";
    if (file_opt && i + 1 < words.size())
      words[++i] = scratch;
    else if (w.rfind("--config=", 0) == 0)
      words[i] = "--config=" + scratch;
    else if (w.rfind("--r-pdf=", 0) == 0)
      words[i] = "--r-pdf=" + scratch;
  }
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  CLI::App app{"fuzz", "microbed run"};
  cli::RunArgs args;
  cli::add_run_options(app, args);
  bool json = false;
  std::string out;
  app.add_flag("--json", json, "");
  app.add_option("--out", out, "");
  try {
    app.parse(static_cast<int>(words.size()), argv.data());
    const Params p = cli::resolve(args);
    const auto errs = p.validate_all();
    if (!errs.empty()) fuzz::finding("resolve() returned Params that validate_all() refuses", errs.front());
  } catch (const CLI::ParseError&) {
  } catch (const cli::UsageError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
