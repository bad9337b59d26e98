#include "microbed/render/cli.hpp"
namespace microbed::render {
int cli_main(int, char**) { return 2; }
int headless_main_job() { return 2; }
}
