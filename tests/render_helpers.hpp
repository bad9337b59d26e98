#pragma once
// Shared helpers of the render tests.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "microbed/render/image.hpp"
#include "microbed/render/render.hpp"
#include "microbed/render/testing.hpp"
#include "render_references.hpp"

namespace microbed::render::testing {

// The options of a w × h frame, the rest at their defaults.
inline FrameOptions frame_options(int w, int h) {
  FrameOptions o;
  o.width = w;
  o.height = h;
  return o;
}
// A w × h frame on the linear camera up to 40 d, velocities coloured up to ±v_max.
inline FrameOptions linear_frame_options(int w, int h, double v_max) {
  FrameOptions o = frame_options(w, h);
  o.scale = FrameOptions::Scale::Linear;
  o.view_top_d = 40;
  o.v_max = v_max;
  return o;
}

// img against the reference picture tests/data/render/NAME, with the tolerance of every reference image
// (docs/RENDER.md: FreeType/llvmpipe versions move edge pixels, so < 1 % of pixels off by > 48 levels and a
// mean |difference| < 2 levels). The tests only compare: scripts/regen-render-refs writes the references. A
// picture that fails is written to the temporary folder as microbed-got-NAME.
inline void check_against_reference(const Image& img, const std::string& name) {
  const auto ref = render_refs::source_dir() / name;
  INFO("reference " << ref.string() << " (regenerate with scripts/regen-render-refs, see docs/RENDER.md)");
  REQUIRE(std::filesystem::exists(ref));
  const Image want = read_png(ref);
  REQUIRE(want.width == img.width);
  REQUIRE(want.height == img.height);
  const ImageDiff d = compare(img, want, 48);
  INFO("pixels off by more than 48: " << 100 * d.bad_fraction << "%, mean |diff| " << d.mean_abs);
  CHECK(d.bad_fraction < 0.01);
  CHECK(d.mean_abs < 2.0);
  if (d.bad_fraction >= 0.01 || d.mean_abs >= 2.0) {
    const auto got = std::filesystem::temp_directory_path() / ("microbed-got-" + name);
    write_png(img, got);
    MESSAGE("the picture drawn now is in " << got.string());
  }
}

}  // namespace microbed::render::testing
