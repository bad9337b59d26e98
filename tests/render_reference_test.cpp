// Small reference images (tests/data/render/*.png) compared with a tolerance, not bit for bit: FreeType
// hinting and llvmpipe rasterisation may move a few edge pixels between versions. What each image draws is
// in tests/render_references.hpp; the test only compares (it has no mode that writes a reference).
//
// Regenerate them deliberately (after a change that is meant to alter the pictures), then LOOK at them:
//   scripts/regen-render-refs [build/<dir>]      (docs/RENDER.md, "Reference images")
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "microbed/render/image.hpp"
#include "render_helpers.hpp"
#include "render_references.hpp"

using namespace microbed;
using namespace microbed::render;

using testing::check_against_reference;

TEST_CASE("render: reference column frame (follow camera)") {
  check_against_reference(render_refs::frame_follow(), "frame_follow_480x270.png");
}

TEST_CASE("render: reference column frame (log camera)") {
  check_against_reference(render_refs::frame_log(), "frame_log_480x270.png");
}

TEST_CASE("render: reference space-time plot") {
  check_against_reference(render_refs::spacetime(false), "spacetime_480x270.png");
  check_against_reference(render_refs::spacetime(true), "spacetime_velocity_480x270.png");
}

TEST_CASE("render: reference line plot (log axes, error bars, legend, steps)") {
  check_against_reference(render_refs::plot_log(), "plot_log_480x320.png");
}

TEST_CASE("render: reference comparison frame (two laws side by side)") {
  check_against_reference(render_refs::compare_frame(), "compare_960x270.png");
}

TEST_CASE("render: a reference that differs from the picture fails the comparison") {
  // The comparison can fail: each reference against another reference of the same size is far outside the
  // tolerance (different pictures differ in far more than 1 % of their pixels).
  const Image follow = read_png(render_refs::source_dir() / "frame_follow_480x270.png");
  const Image log = read_png(render_refs::source_dir() / "frame_log_480x270.png");
  REQUIRE(follow.width == log.width);
  REQUIRE(follow.height == log.height);
  const ImageDiff d = compare(follow, log, 48);
  MESSAGE("follow against log camera: " << 100 * d.bad_fraction << "% of pixels off by more than 48");
  CHECK(d.bad_fraction >= 0.01);
}

TEST_CASE("render: every reference image is drawn by the list the regenerating command writes") {
  // tests/data/render holds exactly the images of render_refs::all(): none the command cannot rewrite, none
  // missing.
  std::vector<std::string> listed, on_disk;
  for (const auto& r : render_refs::all()) listed.push_back(r.name);
  for (const auto& f : std::filesystem::directory_iterator(render_refs::source_dir()))
    if (f.path().extension() == ".png") on_disk.push_back(f.path().filename().string());
  std::sort(listed.begin(), listed.end());
  std::sort(on_disk.begin(), on_disk.end());
  CHECK(listed == on_disk);
}
