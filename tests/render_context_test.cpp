// The OSMesa context, the canvas and the PNG round trip.
#include <doctest/doctest.h>

#include <filesystem>

#include "microbed/render/canvas.hpp"
#include "microbed/render/context.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/testing.hpp"

using namespace microbed::render;

TEST_CASE("render: OSMesa gives a core context of the requested size") {
  Context ctx(320, 200);
  CHECK(ctx.width() == 320);
  CHECK(ctx.height() == 200);
  const std::string v = ctx.version();
  INFO("GL_VERSION = " << v << ", renderer " << ctx.renderer());
  REQUIRE(v.size() >= 3);
  const int major = v[0] - '0', minor = v[2] - '0';
  CHECK((major > 3 || (major == 3 && minor >= 3)));
  CHECK(v.find("Core") != std::string::npos);
  ctx.resize(64, 48);
  CHECK(ctx.width() == 64);
  CHECK(ctx.height() == 48);
}

TEST_CASE("render: draw, read out and PNG round trip") {
  Context ctx(96, 64);
  Canvas c(ctx);
  c.begin(96, 64, rgb8(10, 20, 30), 0);
  c.rect(10, 5, 30, 15, rgb8(255, 0, 0));         // rows 5..14, columns 10..29
  c.rect(0, 60, 96, 64, rgb8(0, 255, 0));         // the bottom four rows
  c.rect(50, 30, 60, 40, rgb8(0, 0, 255, 0.5f));  // half-transparent over the background
  Image img;
  c.finish(img);
  REQUIRE(img.width == 96);
  REQUIRE(img.height == 64);
  REQUIRE(img.rgb.size() == 96u * 64 * 3);
  auto eq = [](Image::Px p, int r, int g, int b) {
    return std::abs(p.r - r) <= 1 && std::abs(p.g - g) <= 1 && std::abs(p.b - b) <= 1;
  };
  CHECK(eq(img.at(0, 0), 10, 20, 30));
  CHECK(eq(img.at(10, 5), 255, 0, 0));
  CHECK(eq(img.at(29, 14), 255, 0, 0));
  CHECK(eq(img.at(30, 14), 10, 20, 30));
  CHECK(eq(img.at(10, 15), 10, 20, 30));
  CHECK(eq(img.at(5, 63), 0, 255, 0));  // top-down rows: the bottom row is y = 63
  CHECK(eq(img.at(5, 59), 10, 20, 30));
  CHECK(eq(img.at(55, 35), 5, 10, 142));  // 0.5 blue + 0.5 background

  const auto dir = render_test::temp_dir("ctx");
  const auto path = dir / "round.png";
  write_png(img, path, {{"Title", "round trip"}, {"microbed.value", "Γ = 10"}});
  TextChunks text;
  const Image back = read_png(path, &text);
  REQUIRE(back.width == 96);
  REQUIRE(back.height == 64);
  const ImageDiff d = compare(img, back, 0);
  CHECK(d.bad_fraction == 0);
  CHECK(text["Title"] == "round trip");
  CHECK(text["microbed.value"] == "Γ = 10");  // non-ASCII goes into iTXt
  // Every compression setting decodes to the same pixels.
  for (int level : {0, 1, 9})
    for (bool fast : {true, false}) {
      write_png(img, path, {}, PngOptions{level, fast});
      CHECK(compare(img, read_png(path), 0).bad_fraction == 0);
    }
  std::filesystem::remove_all(dir);
}

TEST_CASE("render: text is drawn with FreeType glyphs, inside its box") {
  Context ctx(200, 60);
  Canvas c(ctx);
  c.begin(200, 60, rgb8(0, 0, 0), 0);
  const float w = c.text(10, 30, "Γ = 10, λ", 20, rgb8(255, 255, 255));
  CHECK(w > 60);
  CHECK(w < 150);
  Image img;
  c.finish(img);
  int lit = 0, outside = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 200; ++x)
      if (img.at(x, y).r > 128) {
        ++lit;
        if (x < 9 || x > 10 + w + 2 || y < 10 || y > 36) ++outside;
      }
  CHECK(lit > 80);
  CHECK(outside == 0);
}

TEST_CASE("render: MSAA and no MSAA agree away from edges") {
  Context ctx(64, 64);
  Canvas c(ctx);
  Image a, b;
  for (int samples : {0, 4}) {
    c.begin(64, 64, rgb8(255, 255, 255), samples);
    c.disc(32, 32, 20, rgb8(200, 30, 30));
    c.finish(samples ? b : a);
  }
  CHECK(a.at(32, 32).r == b.at(32, 32).r);
  CHECK(a.at(2, 2).g == 255);
  CHECK(b.at(2, 2).g == 255);
  CHECK(compare(a, b, 40).bad_fraction < 0.05);
}
