// The OSMesa context: see context.hpp.
// glcorearb.h (via context.hpp) must come before osmesa.h: osmesa.h pulls in the legacy gl.h, which
// would hide glcorearb's GL 1.x function-pointer types.
#include "microbed/render/context.hpp"

#include <GL/osmesa.h>

#include <charconv>
#include <stdexcept>
#include <string>

namespace microbed::render {

void check_size(int w, int h, const char* what) {
  if (w < kMinSide || h < kMinSide || w > kMaxSide || h > kMaxSide)
    throw BadArgument(std::string(what) + " " + std::to_string(w) + "x" + std::to_string(h) +
                      ": width and height must be integers in [" + std::to_string(kMinSide) + ", " +
                      std::to_string(kMaxSide) + "], e.g. 1280x720");
}

void parse_size(const std::string& text, int& w, int& h) {
  auto bad = [&] {
    return BadArgument("--size '" + text + "': expected WxH with integers in [" + std::to_string(kMinSide) +
                       ", " + std::to_string(kMaxSide) + "], e.g. 1280x720");
  };
  const auto x = text.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) throw bad();
  const char* b = text.data();
  const char* e = b + text.size();
  auto r1 = std::from_chars(b, b + x, w);
  auto r2 = std::from_chars(b + x + 1, e, h);
  if (r1.ec != std::errc() || r1.ptr != b + x || r2.ec != std::errc() || r2.ptr != e) throw bad();
  if (w < kMinSide || h < kMinSide || w > kMaxSide || h > kMaxSide) throw bad();
}

Context::Context(int width, int height) {
  check_size(width, height);
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_)
    throw NoContextError(
        "OSMesa could not create an OpenGL 3.3 core context (is libosmesa6 installed? see scripts/setup)");
  try {
    resize(width, height);
#define MICROBED_GL_LOAD(type, name)                                   \
  gl_.name = reinterpret_cast<type>(OSMesaGetProcAddress("gl" #name)); \
  if (!gl_.name) throw NoContextError("OSMesa has no entry point gl" #name);
    MICROBED_GL_FUNCS(MICROBED_GL_LOAD)
#undef MICROBED_GL_LOAD
  } catch (...) {
    OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
    throw;
  }
}

Context::~Context() {
  if (ctx_) {
    if (OSMesaGetCurrentContext() == static_cast<OSMesaContext>(ctx_))
      OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
  }
}

void Context::resize(int width, int height) {
  check_size(width, height);
  if (width == w_ && height == h_ && !buffer_.empty()) return;
  buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
  w_ = width;
  h_ = height;
  make_current();
}

void Context::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE, w_, h_))
    throw NoContextError("OSMesaMakeCurrent failed for a " + std::to_string(w_) + "x" + std::to_string(h_) +
                         " buffer");
}

std::string Context::version() const {
  const auto* s = gl_.GetString(GL_VERSION);
  return s ? reinterpret_cast<const char*>(s) : "";
}
std::string Context::renderer() const {
  const auto* s = gl_.GetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "";
}

void Context::read_rgb(std::vector<std::uint8_t>& out) {
  gl_.Finish();
  out.resize(static_cast<std::size_t>(w_) * h_ * 3);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.ReadPixels(0, 0, w_, h_, GL_RGB, GL_UNSIGNED_BYTE, out.data());
  if (const GLenum err = gl_.GetError(); err != GL_NO_ERROR)
    throw std::runtime_error("glReadPixels failed (GL error " + std::to_string(err) + ")");
}

}  // namespace microbed::render
