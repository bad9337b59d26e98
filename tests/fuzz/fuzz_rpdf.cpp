// libFuzzer target: the --r-pdf CSV reader, microbed::cli::load_r_pdf. The input is written to a scratch
// file. When the reader accepts it and Params::validate_all() accepts the PDF, the PDF must also be
// usable: the law random draws r in [0, 1] (finite) from it, for u across [0, 1).
#include <cmath>
#include <stdexcept>

#include "fuzz_common.hpp"
#include "microbed/laws.hpp"
#include "microbed/options.hpp"

using namespace microbed;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Params p;
  p.law = Law::Random;
  p.r_pdf = fuzz::write_scratch(data, size, ".csv");
  try {
    cli::load_r_pdf(p);
  } catch (const cli::UsageError&) {
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;
  }
  if (!p.validate_all().empty()) return 0;
  RestitutionLaw law(p);
  Rng rng(1);
  const double us[] = {0.0, 1e-300, 1e-12, 0.25, 0.5, 0.75, 1 - 1e-12, 0x1.fffffffffffffp-1};
  for (double u : us) {
    const double r = law.pdf().sample(u);
    if (!std::isfinite(r) || r < 0 || r > 1)
      fuzz::finding("law random drew r outside [0,1]",
                    "u = " + std::to_string(u) + " r = " + std::to_string(r));
  }
  for (int k = 0; k < 64; ++k) {
    const double r = law(0.1, rng);
    if (!std::isfinite(r) || r < 0 || r > 1)
      fuzz::finding("law random drew r outside [0,1]", std::to_string(r));
  }
  return 0;
}
