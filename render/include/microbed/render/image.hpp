#pragma once
// RGB images, PNG encoding (libpng, full API: compression level, filters, tEXt/iTXt chunks), decoding
// (for tests and reference comparisons) and atomic file writes.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace microbed::render {

struct Image {
  int width = 0, height = 0;
  bool bottom_up = false;         // rows stored bottom row first (as glReadPixels gives them)
  std::vector<std::uint8_t> rgb;  // width*height*3, tightly packed
  struct Px {
    std::uint8_t r, g, b;
  };
  // Pixel at column x, row y counted from the TOP of the picture.
  Px at(int x, int y) const {
    const int row = bottom_up ? height - 1 - y : y;
    const auto* p = &rgb[(static_cast<std::size_t>(row) * width + x) * 3];
    return {p[0], p[1], p[2]};
  }
};

struct PngOptions {
  int compression = 1;  // zlib level 0..9 (1: fast, and these pictures are mostly flat)
  bool fast_filter =
      true;  // no row filter: fastest, and on these flat pictures also smaller than "sub"; false = adaptive
};

using TextChunks = std::map<std::string, std::string>;

// Encode to PNG bytes; text chunks are tEXt (Latin-1/ASCII values) or iTXt (UTF-8 values).
std::string encode_png(const Image& img, const TextChunks& text = {}, const PngOptions& opt = {});
// encode_png + io::write_atomic (a temporary name in the same folder, fsync, rename): throws
// std::runtime_error naming the path; no partial file is left behind.
void write_png(const Image& img, const std::filesystem::path& path, const TextChunks& text = {},
               const PngOptions& opt = {});
// Decode a PNG file to RGB (top row first); throws std::runtime_error naming the file.
Image read_png(const std::filesystem::path& path, TextChunks* text = nullptr);

// Compare two images of equal size: fraction of pixels whose largest channel difference exceeds
// `tol`, and the mean absolute channel difference. Sizes differ -> {1, 255}.
struct ImageDiff {
  double bad_fraction = 0, mean_abs = 0;
};
ImageDiff compare(const Image& a, const Image& b, int tol);

}  // namespace microbed::render
