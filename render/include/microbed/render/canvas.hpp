#pragma once
// A 2-D drawing surface on the GL context: every primitive (rectangles, lines, shaded rods, discs,
// FreeType text) goes into one vertex batch in pixel coordinates (origin top-left, y down) and is drawn
// in painter's order by one shader program. Text glyphs are rasterised by FreeType on first use into an
// R8 atlas texture (lazy, any code point the font has).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "microbed/render/context.hpp"
#include "microbed/render/image.hpp"

namespace microbed::render {

struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
  constexpr Rgba with_alpha(float na) const { return {r, g, b, na}; }
};
constexpr Rgba rgb8(int r, int g, int b, float a = 1) {
  return {r / 255.f, g / 255.f, b / 255.f, a};
}

enum class HAlign { Left, Center, Right };
enum class VAlign { Baseline, Top, Middle, Bottom };

// The font: FreeType face plus the glyph atlas (CPU copy; the Canvas uploads it).
class Font {
 public:
  // Opens $MICROBED_FONT or DejaVu Sans; throws std::runtime_error naming the paths tried.
  Font();
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  struct Glyph {
    float u0, v0, u1, v1;  // atlas texel rectangle
    int w, h, left, top;   // bitmap size and bearing (pixels)
    float advance;         // pixels
  };
  // The glyph for a code point at a pixel size (rasterised on first use). A glyph that only advances
  // (space) has an empty bitmap (w = h = 0); unknown code points fall back to '?'.
  const Glyph& glyph(char32_t cp, int px);
  float ascender(int px);   // pixels above the baseline
  float descender(int px);  // pixels below the baseline (positive)
  float width(std::string_view utf8, int px);
  const std::string& path() const { return path_; }

  static constexpr int kAtlas = 2048;
  std::vector<std::uint8_t> atlas;      // kAtlas * kAtlas coverage
  int dirty_y0 = kAtlas, dirty_y1 = 0;  // rows changed since the last upload
  std::uint64_t generation = 0;         // bumped when the atlas is cleared (glyph cache invalid)

 private:
  void set_size(int px);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::map<std::pair<int, char32_t>, Glyph> cache_;
  int pen_x_ = 1, pen_y_ = 1, row_h_ = 0;
};

std::u32string utf8_decode(std::string_view s);

class Canvas {
 public:
  // Compiles the shaders and sets up buffers on `ctx` (which must stay alive and current).
  explicit Canvas(Context& ctx);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  // Start a picture of width x height (the context is resized if needed) cleared to `bg`.
  // samples: MSAA samples (0 or 1 = none, else 4).
  void begin(int width, int height, Rgba bg, int samples = 4);
  // Draw everything, resolve, glFinish and read the picture into `out` (bottom-up RGB).
  void finish(Image& out);

  int width() const { return w_; }
  int height() const { return h_; }

  void rect(float x0, float y0, float x1, float y1, Rgba c);
  void rect_vgradient(float x0, float y0, float x1, float y1, Rgba top, Rgba bottom);
  void frame(float x0, float y0, float x1, float y1, float width, Rgba c);  // outline
  void rod(float x0, float y0, float x1, float y1, Rgba c);                 // shaded body
  void disc(float cx, float cy, float r, Rgba c);
  void triangle(float x0, float y0, float x1, float y1, float x2, float y2, Rgba c);
  void line(float x0, float y0, float x1, float y1, float width, Rgba c);
  // Polyline with one colour per vertex (colours may be empty -> `c` everywhere).
  void polyline(const std::vector<std::pair<float, float>>& pts, float width, Rgba c,
                const std::vector<Rgba>& colours = {});
  // Text at (x, y); `angle_deg` rotates counter-clockwise about the anchor. Returns the advance width.
  float text(float x, float y, std::string_view utf8, int px, Rgba c, HAlign h = HAlign::Left,
             VAlign v = VAlign::Baseline, float angle_deg = 0);
  float text_width(std::string_view utf8, int px) { return font_.width(utf8, px); }
  Font& font() { return font_; }
  Context& context() { return ctx_; }

 private:
  // What a triangle is: the shader's MODE (assets/shaders/canvas.frag) for Flat..Disc. OpaqueFlat is a
  // flat fill of alpha 1, found at flush and drawn with the flat program and blending off.
  enum class Prim { Flat = 0, Glyph = 1, Rod = 2, Disc = 3, OpaqueFlat = 4 };
  struct Vertex {
    float x, y, u, v, r, g, b, a, mode;  // mode: the Prim as a float vertex attribute
    Prim prim() const { return static_cast<Prim>(static_cast<int>(mode)); }
  };
  void quad(float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1, Rgba c,
            Prim prim);
  void push(float x, float y, float u, float v, Rgba c, Prim prim) {
    verts_.push_back({x, y, u, v, c.r, c.g, c.b, c.a, static_cast<float>(static_cast<int>(prim))});
  }
  void flush();
  void ensure_targets(int samples);

  Context& ctx_;
  Font font_;
  std::vector<Vertex> verts_;
  static constexpr int kModes = 4;  // flat, glyph, rod, disc: one program each
  unsigned prog_[kModes] = {}, vao_ = 0, vbo_ = 0, atlas_tex_ = 0;
  int loc_size_[kModes] = {}, loc_atlas_[kModes] = {};
  unsigned fbo_ms_ = 0, rb_ms_ = 0, fbo_ = 0, rb_ = 0;
  int fb_w_ = 0, fb_h_ = 0, fb_samples_ = -1;
  int w_ = 0, h_ = 0, samples_ = 0;
  std::size_t vbo_capacity_ = 0;
};

}  // namespace microbed::render
