// libFuzzer target: the TOML config/preset reader, microbed::cli::apply_toml_file, and what a config
// can make of the engine. The input is written to a scratch .toml file. A config that is accepted and
// passes Params::validate_all() (with N <= 200, so an input stays fast) then drives an Engine in
// validating mode for 200 events: a config the validator accepts must not make the engine
// violate an invariant, throw anything but ValidationError (a finding too) or hang.
#include <cmath>
#include <stdexcept>

#include "fuzz_common.hpp"
#include "microbed/engine.hpp"
#include "microbed/options.hpp"

using namespace microbed;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = fuzz::write_scratch(data, size, ".toml");
  Params p;
  try {
    cli::apply_toml_file(p, path);
  } catch (const cli::UsageError&) {
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;
  }
  if (!p.r_pdf.empty()) return 0;  // reading the PDF is fuzz_rpdf's job
  if (!p.validate_all().empty()) return 0;
  if (p.n > 200) return 0;
  p.validate = true;
  try {
    Engine e(p);
    for (int k = 0; k < 200; ++k)
      if (e.step() == EventKind::None) break;
    e.check_invariants();
    if (!std::isfinite(e.energy())) fuzz::finding("non-finite energy", "");
  } catch (const ValidationError& ex) {
    fuzz::finding("ValidationError for a config the validator accepted", ex.what());
  } catch (const std::invalid_argument& ex) {
    fuzz::finding("Engine refused a config validate_all accepted", ex.what());
  }
  return 0;
}
