#pragma once
// Shaders and colour maps from assets/ (shaders/*, colormaps/*), compiled into the library at build
// time (render/CMakeLists.txt generates the table), so the binary never depends on finding the source
// tree at run time.
#include <string_view>

namespace microbed::render {
// The text of an embedded asset by its path under assets/, e.g. "shaders/canvas.frag";
// throws std::runtime_error when there is none.
std::string_view embedded_asset(std::string_view name);
}  // namespace microbed::render
