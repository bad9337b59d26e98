// PNG encoding/decoding and atomic writes: see image.hpp.
#include "microbed/render/image.hpp"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "microbed/io.hpp"

namespace microbed::render {
namespace {

struct PngWriteState {
  std::string* out;
  std::string error;
};

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* st = static_cast<PngWriteState*>(png_get_error_ptr(png));
  if (st) st->error = msg;
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

void png_write_fn(png_structp png, png_bytep data, png_size_t len) {
  auto* st = static_cast<PngWriteState*>(png_get_io_ptr(png));
  st->out->append(reinterpret_cast<const char*>(data), len);
}
void png_flush_fn(png_structp) {}

bool is_ascii(const std::string& s) {
  for (unsigned char c : s)
    if (c >= 0x80 || (c < 0x20 && c != '\n')) return false;
  return true;
}

}  // namespace

std::string encode_png(const Image& img, const TextChunks& text, const PngOptions& opt) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3)
    throw std::runtime_error("encode_png: image buffer does not match its size");
  std::string out;
  out.reserve(img.rgb.size() / 8);
  PngWriteState st{&out, {}};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, png_error_fn, png_warning_fn);
  if (!png) throw std::runtime_error("libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  // Everything that must survive the longjmp lives outside this frame's automatic storage rules:
  // vectors are constructed before setjmp and only read after it.
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.height));
  std::vector<png_text> chunks;
  std::vector<std::string> keep;  // storage for keys/values
  keep.reserve(text.size() * 2);
  for (const auto& [k, v] : text) {
    keep.push_back(k.substr(0, 79));
    keep.push_back(v);
  }
  chunks.resize(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    png_text& t = chunks[i];
    std::memset(&t, 0, sizeof t);
    t.key = keep[2 * i].data();
    t.text = keep[2 * i + 1].data();
    t.text_length = keep[2 * i + 1].size();
    t.compression = is_ascii(keep[2 * i + 1]) ? PNG_TEXT_COMPRESSION_NONE : PNG_ITXT_COMPRESSION_NONE;
    if (t.compression == PNG_ITXT_COMPRESSION_NONE) {
      t.itxt_length = t.text_length;
      t.text_length = 0;
    }
  }
  for (int y = 0; y < img.height; ++y) {
    const int row = img.bottom_up ? img.height - 1 - y : y;
    rows[static_cast<std::size_t>(y)] =
        const_cast<png_bytep>(&img.rgb[static_cast<std::size_t>(row) * img.width * 3]);
  }
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    throw std::runtime_error("libpng: " + (st.error.empty() ? std::string("encode failed") : st.error));
  }
  png_set_write_fn(png, &st, png_write_fn, png_flush_fn);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, opt.compression < 0 ? 0 : opt.compression > 9 ? 9 : opt.compression);
  if (opt.fast_filter) png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  if (!chunks.empty()) png_set_text(png, info, chunks.data(), static_cast<int>(chunks.size()));
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

void write_png(const Image& img, const std::filesystem::path& path, const TextChunks& text,
               const PngOptions& opt) {
  io::write_atomic(path, encode_png(img, text, opt));
}

Image read_png(const std::filesystem::path& path, TextChunks* text) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot read '" + path.string() + "': " + std::strerror(errno));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(f, &std::fclose);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) throw std::runtime_error("libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  Image img;
  std::vector<png_bytep> rows;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    throw std::runtime_error("'" + path.string() + "' is not a readable PNG");
  }
  png_init_io(png, f);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int ct = png_get_color_type(png, info);
  if (png_get_bit_depth(png, info) == 16) png_set_strip_16(png);
  if (ct == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (ct & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  png_read_update_info(png, info);
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = &img.rgb[static_cast<std::size_t>(y) * w * 3];
  png_read_image(png, rows.data());
  png_read_end(png, info);
  if (text) {
    png_textp t = nullptr;
    int n = 0;
    png_get_text(png, info, &t, &n);
    for (int i = 0; i < n; ++i)
      (*text)[t[i].key] = std::string(
          t[i].text, t[i].compression >= PNG_ITXT_COMPRESSION_NONE ? t[i].itxt_length : t[i].text_length);
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return img;
}

ImageDiff compare(const Image& a, const Image& b, int tol) {
  if (a.width != b.width || a.height != b.height) return {1.0, 255.0};
  std::size_t bad = 0;
  double sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const auto p = a.at(x, y), q = b.at(x, y);
      const int d0 = std::abs(p.r - q.r), d1 = std::abs(p.g - q.g), d2 = std::abs(p.b - q.b);
      sum += d0 + d1 + d2;
      if (std::max({d0, d1, d2}) > tol) ++bad;
    }
  const double n = static_cast<double>(a.width) * a.height;
  return {static_cast<double>(bad) / n, sum / (3 * n)};
}

}  // namespace microbed::render
