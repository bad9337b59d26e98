// Canvas and Font: see canvas.hpp.
#include "microbed/render/canvas.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "microbed/render/assets.hpp"

#ifndef MICROBED_FONT_PATH
#define MICROBED_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

namespace microbed::render {

// ---------------------------------------------------------------- UTF-8
std::u32string utf8_decode(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    char32_t cp = 0xFFFD;
    int len = 1;
    if (c < 0x80) {
      cp = c;
    } else if ((c >> 5) == 0x6 && i + 1 < s.size()) {
      cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[i + 1]) & 0x3Fu);
      len = 2;
    } else if ((c >> 4) == 0xE && i + 2 < s.size()) {
      cp = ((c & 0x0Fu) << 12) | ((static_cast<unsigned char>(s[i + 1]) & 0x3Fu) << 6) |
           (static_cast<unsigned char>(s[i + 2]) & 0x3Fu);
      len = 3;
    } else if ((c >> 3) == 0x1E && i + 3 < s.size()) {
      cp = ((c & 0x07u) << 18) | ((static_cast<unsigned char>(s[i + 1]) & 0x3Fu) << 12) |
           ((static_cast<unsigned char>(s[i + 2]) & 0x3Fu) << 6) |
           (static_cast<unsigned char>(s[i + 3]) & 0x3Fu);
      len = 4;
    }
    out.push_back(cp);
    i += static_cast<std::size_t>(len);
  }
  return out;
}

// ---------------------------------------------------------------- Font
struct Font::Impl {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  int size = -1;
};

Font::Font() : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->lib)) throw std::runtime_error("FreeType could not be initialised");
  std::vector<std::string> tried;
  if (const char* env = std::getenv("MICROBED_FONT"); env && *env) tried.emplace_back(env);
  tried.emplace_back(MICROBED_FONT_PATH);
  tried.emplace_back("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf");
  for (const auto& p : tried) {
    if (FT_New_Face(impl_->lib, p.c_str(), 0, &impl_->face) == 0) {
      path_ = p;
      break;
    }
    impl_->face = nullptr;
  }
  if (!impl_->face) {
    FT_Done_FreeType(impl_->lib);
    std::string list;
    for (const auto& p : tried) list += (list.empty() ? "" : ", ") + p;
    throw std::runtime_error("no font found (tried " + list +
                             "); install fonts-dejavu-core (scripts/setup) or set MICROBED_FONT");
  }
  atlas.assign(static_cast<std::size_t>(kAtlas) * kAtlas, 0);
}

Font::~Font() {
  if (impl_->face) FT_Done_Face(impl_->face);
  if (impl_->lib) FT_Done_FreeType(impl_->lib);
}

void Font::set_size(int px) {
  if (impl_->size != px) {
    FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(px));
    impl_->size = px;
  }
}

float Font::ascender(int px) {
  set_size(px);
  return static_cast<float>(impl_->face->size->metrics.ascender) / 64.f;
}
float Font::descender(int px) {
  set_size(px);
  return -static_cast<float>(impl_->face->size->metrics.descender) / 64.f;
}

const Font::Glyph& Font::glyph(char32_t cp, int px) {
  px = std::clamp(px, 4, 200);
  const auto key = std::make_pair(px, cp);
  if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  set_size(px);
  FT_UInt idx = FT_Get_Char_Index(impl_->face, cp);
  if (idx == 0 && cp != U'?') {
    const Glyph& q = glyph(U'?', px);
    return cache_[key] = q;
  }
  Glyph g{};
  if (FT_Load_Glyph(impl_->face, idx, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0) {
    const FT_GlyphSlot slot = impl_->face->glyph;
    const FT_Bitmap& bm = slot->bitmap;
    g.w = static_cast<int>(bm.width);
    g.h = static_cast<int>(bm.rows);
    g.left = slot->bitmap_left;
    g.top = slot->bitmap_top;
    g.advance = static_cast<float>(slot->advance.x) / 64.f;
    if (g.w > 0 && g.h > 0 && g.w < kAtlas - 2 && g.h < kAtlas - 2) {
      if (pen_x_ + g.w + 1 >= kAtlas) {
        pen_x_ = 1;
        pen_y_ += row_h_ + 1;
        row_h_ = 0;
      }
      if (pen_y_ + g.h + 1 >= kAtlas) {
        // Full (thousands of glyphs): start over. Glyphs already queued this frame may be garbled.
        std::fill(atlas.begin(), atlas.end(), 0);
        cache_.clear();
        pen_x_ = pen_y_ = 1;
        row_h_ = 0;
        ++generation;
        dirty_y0 = 0;
        dirty_y1 = kAtlas;
      }
      for (int y = 0; y < g.h; ++y)
        std::memcpy(&atlas[static_cast<std::size_t>(pen_y_ + y) * kAtlas + pen_x_],
                    bm.buffer + static_cast<std::ptrdiff_t>(y) * bm.pitch, static_cast<std::size_t>(g.w));
      g.u0 = static_cast<float>(pen_x_);
      g.v0 = static_cast<float>(pen_y_);
      g.u1 = static_cast<float>(pen_x_ + g.w);
      g.v1 = static_cast<float>(pen_y_ + g.h);
      dirty_y0 = std::min(dirty_y0, pen_y_);
      dirty_y1 = std::max(dirty_y1, pen_y_ + g.h);
      pen_x_ += g.w + 1;
      row_h_ = std::max(row_h_, g.h);
    } else {
      g.w = g.h = 0;
    }
  }
  return cache_[key] = g;
}

float Font::width(std::string_view utf8, int px) {
  float w = 0;
  for (char32_t cp : utf8_decode(utf8)) w += glyph(cp, px).advance;
  return w;
}

// ---------------------------------------------------------------- Canvas
namespace {
// When a shader or program's `status` (GL_COMPILE_STATUS, GL_LINK_STATUS) is false: its info log, the
// object deleted, thrown after `what`.
template <class Get, class GetLog, class Destroy>
void check_status(GLuint obj, GLenum status, Get get, GetLog get_log, Destroy destroy,
                  const std::string& what) {
  GLint ok = 0;
  get(obj, status, &ok);
  if (ok) return;
  char log[2048] = {};
  get_log(obj, sizeof log, nullptr, log);
  destroy(obj);
  throw std::runtime_error(what + log);
}
unsigned compile(const GlApi& gl, GLenum type, std::string_view src, const char* name) {
  const GLuint s = gl.CreateShader(type);
  const char* p = src.data();
  const GLint n = static_cast<GLint>(src.size());
  gl.ShaderSource(s, 1, &p, &n);
  gl.CompileShader(s);
  check_status(s, GL_COMPILE_STATUS, gl.GetShaderiv, gl.GetShaderInfoLog, gl.DeleteShader,
               std::string("shader ") + name + " does not compile: ");
  return s;
}
}  // namespace

Canvas::Canvas(Context& ctx) : ctx_(ctx) {
  const GlApi& gl = ctx_.gl();
  const std::string_view vsrc = embedded_asset("shaders/canvas.vert");
  const std::string_view fsrc = embedded_asset("shaders/canvas.frag");
  // Insert "#define MODE k" after the #version line of the fragment shader.
  const std::size_t eol = fsrc.find('\n') + 1;
  for (int m = 0; m < kModes; ++m) {
    const std::string src = std::string(fsrc.substr(0, eol)) + "#define MODE " + std::to_string(m) + "\n" +
                            std::string(fsrc.substr(eol));
    const unsigned vs = compile(gl, GL_VERTEX_SHADER, vsrc, "canvas.vert");
    const unsigned fs = compile(gl, GL_FRAGMENT_SHADER, src, "canvas.frag");
    const unsigned prog = gl.CreateProgram();
    gl.AttachShader(prog, vs);
    gl.AttachShader(prog, fs);
    gl.LinkProgram(prog);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    check_status(prog, GL_LINK_STATUS, gl.GetProgramiv, gl.GetProgramInfoLog, gl.DeleteProgram,
                 "shader program does not link: ");
    prog_[m] = prog;
    loc_size_[m] = gl.GetUniformLocation(prog, "u_size");
    loc_atlas_[m] = gl.GetUniformLocation(prog, "u_atlas");
  }

  gl.GenVertexArrays(1, &vao_);
  gl.BindVertexArray(vao_);
  gl.GenBuffers(1, &vbo_);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  const GLsizei stride = sizeof(Vertex);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, x)));
  gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, u)));
  gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, r)));
  gl.VertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, mode)));
  for (GLuint i = 0; i < 4; ++i) gl.EnableVertexAttribArray(i);

  gl.GenTextures(1, &atlas_tex_);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, atlas_tex_);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, Font::kAtlas, Font::kAtlas, 0, GL_RED, GL_UNSIGNED_BYTE,
                font_.atlas.data());
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  font_.dirty_y0 = Font::kAtlas;
  font_.dirty_y1 = 0;
  if (gl.GetError() != GL_NO_ERROR) throw std::runtime_error("GL set-up of the canvas failed");
}

Canvas::~Canvas() {
  const GlApi& gl = ctx_.gl();
  if (fbo_ms_) gl.DeleteFramebuffers(1, &fbo_ms_);
  if (rb_ms_) gl.DeleteRenderbuffers(1, &rb_ms_);
  if (fbo_) gl.DeleteFramebuffers(1, &fbo_);
  if (rb_) gl.DeleteRenderbuffers(1, &rb_);
  if (atlas_tex_) gl.DeleteTextures(1, &atlas_tex_);
  if (vbo_) gl.DeleteBuffers(1, &vbo_);
  if (vao_) gl.DeleteVertexArrays(1, &vao_);
  for (unsigned p : prog_)
    if (p) gl.DeleteProgram(p);
}

void Canvas::ensure_targets(int samples) {
  const GlApi& gl = ctx_.gl();
  if (fb_w_ == w_ && fb_h_ == h_ && fb_samples_ == samples) return;
  if (fbo_ms_) gl.DeleteFramebuffers(1, &fbo_ms_);
  if (rb_ms_) gl.DeleteRenderbuffers(1, &rb_ms_);
  if (fbo_) gl.DeleteFramebuffers(1, &fbo_);
  if (rb_) gl.DeleteRenderbuffers(1, &rb_);
  fbo_ms_ = rb_ms_ = fbo_ = rb_ = 0;
  // The single-sample target we read from.
  gl.GenRenderbuffers(1, &rb_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w_, h_);
  gl.GenFramebuffers(1, &fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("GL framebuffer incomplete");
  if (samples > 1) {
    gl.GenRenderbuffers(1, &rb_ms_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb_ms_);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w_, h_);
    gl.GenFramebuffers(1, &fbo_ms_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_ms_);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_ms_);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("GL multisample framebuffer incomplete");
  }
  fb_w_ = w_;
  fb_h_ = h_;
  fb_samples_ = samples;
}

void Canvas::begin(int width, int height, Rgba bg, int samples) {
  check_size(width, height, "image size");
  w_ = width;
  h_ = height;
  samples_ = samples > 1 ? 4 : 0;
  if (ctx_.width() != w_ || ctx_.height() != h_) ctx_.resize(w_, h_);
  const GlApi& gl = ctx_.gl();
  ensure_targets(samples_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, samples_ ? fbo_ms_ : fbo_);
  gl.Viewport(0, 0, w_, h_);
  gl.ClearColor(bg.r, bg.g, bg.b, 1.f);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  verts_.clear();
}

void Canvas::flush() {
  const GlApi& gl = ctx_.gl();
  if (font_.dirty_y1 > font_.dirty_y0) {
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, atlas_tex_);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, font_.dirty_y0, Font::kAtlas, font_.dirty_y1 - font_.dirty_y0,
                     GL_RED, GL_UNSIGNED_BYTE,
                     &font_.atlas[static_cast<std::size_t>(font_.dirty_y0) * Font::kAtlas]);
    font_.dirty_y0 = Font::kAtlas;
    font_.dirty_y1 = 0;
  }
  if (verts_.empty()) return;
  static const bool no_opaque = std::getenv("MICROBED_NO_OPAQUE") != nullptr;
  for (std::size_t i = 0; !no_opaque && i + 2 < verts_.size(); i += 3) {
    Vertex* t = &verts_[i];
    if (t[0].prim() == Prim::Flat && t[1].prim() == Prim::Flat && t[2].prim() == Prim::Flat && t[0].a >= 1 &&
        t[1].a >= 1 && t[2].a >= 1)
      t[0].mode = t[1].mode = t[2].mode = static_cast<float>(static_cast<int>(Prim::OpaqueFlat));
  }
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, atlas_tex_);
  gl.BindVertexArray(vao_);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  const std::size_t bytes = verts_.size() * sizeof(Vertex);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), verts_.data(), GL_STREAM_DRAW);
  gl.Enable(GL_BLEND);
  gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  // Runs of triangles of one kind, in painter's order, each with its own program.
  // Opaque flat fills use the flat program without blending: on llvmpipe that halves the cost of
  // large rectangles.
  std::optional<Prim> current;
  for (std::size_t first = 0; first < verts_.size();) {
    const Prim kind = verts_[first].prim();
    std::size_t end = first + 3;
    while (end < verts_.size() && verts_[end].prim() == kind) end += 3;
    if (kind != current) {
      const int mode = static_cast<int>(kind == Prim::OpaqueFlat ? Prim::Flat : kind);
      if (kind == Prim::OpaqueFlat)
        gl.Disable(GL_BLEND);
      else if (current == Prim::OpaqueFlat || !current)
        gl.Enable(GL_BLEND);
      gl.UseProgram(prog_[mode]);
      gl.Uniform2f(loc_size_[mode], static_cast<float>(w_), static_cast<float>(h_));
      gl.Uniform1i(loc_atlas_[mode], 0);
      current = kind;
    }
    gl.DrawArrays(GL_TRIANGLES, static_cast<GLint>(first), static_cast<GLsizei>(end - first));
    first = end;
  }
  verts_.clear();
}

void Canvas::finish(Image& out) {
  static const bool prof = std::getenv("MICROBED_RENDER_PROFILE") != nullptr;
  using clk = std::chrono::steady_clock;
  const auto t0 = clk::now();
  const std::size_t nv = verts_.size();
  flush();
  if (prof) {
    ctx_.gl().Finish();
  }
  const auto t1 = clk::now();
  const GlApi& gl = ctx_.gl();
  if (samples_) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_ms_);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
    gl.BlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  out.width = w_;
  out.height = h_;
  out.bottom_up = true;
  ctx_.read_rgb(out.rgb);
  if (prof) {
    const auto t2 = clk::now();
    std::fprintf(stderr, "canvas: %zu vertices, draw %.2f ms, resolve+read %.2f ms\n", nv,
                 std::chrono::duration<double, std::milli>(t1 - t0).count(),
                 std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  if (const GLenum err = gl.GetError(); err != GL_NO_ERROR)
    throw std::runtime_error("GL error " + std::to_string(err) + " while drawing");
}

void Canvas::quad(float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1, Rgba c,
                  Prim prim) {
  push(x0, y0, u0, v0, c, prim);
  push(x1, y0, u1, v0, c, prim);
  push(x1, y1, u1, v1, c, prim);
  push(x0, y0, u0, v0, c, prim);
  push(x1, y1, u1, v1, c, prim);
  push(x0, y1, u0, v1, c, prim);
}

void Canvas::rect(float x0, float y0, float x1, float y1, Rgba c) {
  quad(x0, y0, x1, y1, 0, 0, 0, 0, c, Prim::Flat);
}

void Canvas::rect_vgradient(float x0, float y0, float x1, float y1, Rgba top, Rgba bottom) {
  push(x0, y0, 0, 0, top, Prim::Flat);
  push(x1, y0, 0, 0, top, Prim::Flat);
  push(x1, y1, 0, 0, bottom, Prim::Flat);
  push(x0, y0, 0, 0, top, Prim::Flat);
  push(x1, y1, 0, 0, bottom, Prim::Flat);
  push(x0, y1, 0, 0, bottom, Prim::Flat);
}

void Canvas::frame(float x0, float y0, float x1, float y1, float wd, Rgba c) {
  rect(x0, y0, x1, y0 + wd, c);
  rect(x0, y1 - wd, x1, y1, c);
  rect(x0, y0 + wd, x0 + wd, y1 - wd, c);
  rect(x1 - wd, y0 + wd, x1, y1 - wd, c);
}

void Canvas::rod(float x0, float y0, float x1, float y1, Rgba c) {
  quad(x0, y0, x1, y1, -1, -1, 1, 1, c, Prim::Rod);
}

void Canvas::disc(float cx, float cy, float r, Rgba c) {
  // One pixel of margin so the smooth edge is not cut by the quad.
  const float m = (r + 1.f) / r;
  quad(cx - r - 1, cy - r - 1, cx + r + 1, cy + r + 1, -m, -m, m, m, c, Prim::Disc);
}

void Canvas::triangle(float x0, float y0, float x1, float y1, float x2, float y2, Rgba c) {
  push(x0, y0, 0, 0, c, Prim::Flat);
  push(x1, y1, 0, 0, c, Prim::Flat);
  push(x2, y2, 0, 0, c, Prim::Flat);
}

void Canvas::line(float x0, float y0, float x1, float y1, float wd, Rgba c) {
  const float dx = x1 - x0, dy = y1 - y0;
  const float len = std::sqrt(dx * dx + dy * dy);
  if (len <= 0) return;
  const float nx = -dy / len * wd * 0.5f, ny = dx / len * wd * 0.5f;
  push(x0 + nx, y0 + ny, 0, 0, c, Prim::Flat);
  push(x1 + nx, y1 + ny, 0, 0, c, Prim::Flat);
  push(x1 - nx, y1 - ny, 0, 0, c, Prim::Flat);
  push(x0 + nx, y0 + ny, 0, 0, c, Prim::Flat);
  push(x1 - nx, y1 - ny, 0, 0, c, Prim::Flat);
  push(x0 - nx, y0 - ny, 0, 0, c, Prim::Flat);
}

void Canvas::polyline(const std::vector<std::pair<float, float>>& pts, float wd, Rgba c,
                      const std::vector<Rgba>& colours) {
  if (pts.size() < 2) return;
  const bool per = colours.size() == pts.size();
  const float h = wd * 0.5f;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const auto [x0, y0] = pts[i];
    const auto [x1, y1] = pts[i + 1];
    const float dx = x1 - x0, dy = y1 - y0;
    const float len = std::sqrt(dx * dx + dy * dy);
    if (!(len > 0)) continue;
    // Extend each segment by half the width along its direction so joints have no gaps.
    const float tx = dx / len * h * 0.5f, ty = dy / len * h * 0.5f;
    const float nx = -dy / len * h, ny = dx / len * h;
    const Rgba c0 = per ? colours[i] : c, c1 = per ? colours[i + 1] : c;
    push(x0 - tx + nx, y0 - ty + ny, 0, 0, c0, Prim::Flat);
    push(x1 + tx + nx, y1 + ty + ny, 0, 0, c1, Prim::Flat);
    push(x1 + tx - nx, y1 + ty - ny, 0, 0, c1, Prim::Flat);
    push(x0 - tx + nx, y0 - ty + ny, 0, 0, c0, Prim::Flat);
    push(x1 + tx - nx, y1 + ty - ny, 0, 0, c1, Prim::Flat);
    push(x0 - tx - nx, y0 - ty - ny, 0, 0, c0, Prim::Flat);
  }
}

float Canvas::text(float x, float y, std::string_view utf8, int px, Rgba c, HAlign ha, VAlign va,
                   float angle_deg) {
  const std::u32string cps = utf8_decode(utf8);
  float total = 0;
  for (char32_t cp : cps) total += font_.glyph(cp, px).advance;
  float ox = 0, oy = 0;  // offset of the pen start from the anchor, in the text's own frame
  if (ha == HAlign::Center) ox = -total / 2;
  if (ha == HAlign::Right) ox = -total;
  const float asc = font_.ascender(px), desc = font_.descender(px);
  if (va == VAlign::Top) oy = asc;
  if (va == VAlign::Bottom) oy = -desc;
  if (va == VAlign::Middle) oy = (asc - desc) / 2 * 0.8f;
  const float a = angle_deg * 3.14159265f / 180.f;
  const float ca = std::cos(a), sa = std::sin(a);
  // Text frame (tx, ty) with ty down -> canvas: rotate counter-clockwise on screen.
  auto map = [&](float tx, float ty, float& X, float& Y) {
    X = x + tx * ca + ty * sa;
    Y = y - tx * sa + ty * ca;
  };
  const bool upright = angle_deg == 0;
  float pen = ox;
  if (upright) {  // snap to whole pixels so glyphs stay crisp
    pen = std::round(x + ox) - x;
    oy = std::round(y + oy) - y;
  }
  char32_t prev = 0;
  for (char32_t cp : cps) {
    const Font::Glyph& g = font_.glyph(cp, px);
    // Without a shaping engine, combining marks (U+0300..U+036F) sit at lower-case height: lift them
    // above capitals (Z̄, Ā) so they do not merge into the letter.
    const bool lift =
        cp >= 0x300 && cp <= 0x36F && ((prev >= U'A' && prev <= U'Z') || (prev >= 0x391 && prev <= 0x3A9));
    prev = cp;
    if (g.w > 0) {
      const float gx0 = pen + static_cast<float>(g.left);
      const float gy0 =
          oy - static_cast<float>(g.top) - (lift ? std::round(0.22f * static_cast<float>(px)) : 0.f);
      const float gx1 = gx0 + static_cast<float>(g.w), gy1 = gy0 + static_cast<float>(g.h);
      const float s = 1.f / Font::kAtlas;
      float X[4], Y[4];
      map(gx0, gy0, X[0], Y[0]);
      map(gx1, gy0, X[1], Y[1]);
      map(gx1, gy1, X[2], Y[2]);
      map(gx0, gy1, X[3], Y[3]);
      const float u0 = g.u0 * s, v0 = g.v0 * s, u1 = g.u1 * s, v1 = g.v1 * s;
      push(X[0], Y[0], u0, v0, c, Prim::Glyph);
      push(X[1], Y[1], u1, v0, c, Prim::Glyph);
      push(X[2], Y[2], u1, v1, c, Prim::Glyph);
      push(X[0], Y[0], u0, v0, c, Prim::Glyph);
      push(X[2], Y[2], u1, v1, c, Prim::Glyph);
      push(X[3], Y[3], u0, v1, c, Prim::Glyph);
    }
    pen += g.advance;
  }
  return total;
}

}  // namespace microbed::render
