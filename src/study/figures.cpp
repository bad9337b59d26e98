// `microbed figures` (placeholder until the figure driver lands).
#include "microbed/study.hpp"
#include <cstdio>
namespace microbed::study {
int figures_main(int, char**) { std::fputs("microbed figures: not implemented yet\n", stderr); return 1; }
}  // namespace microbed::study
