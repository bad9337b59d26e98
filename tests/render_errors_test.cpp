// Errors: bad sizes, unwritable paths; nothing half-written is left behind.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "microbed/render/context.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/render.hpp"
#include "microbed/render/testing.hpp"

using namespace microbed;
using namespace microbed::render;

TEST_CASE("render: bad sizes are refused with the value and what is allowed") {
  int w = 0, h = 0;
  for (const char* bad :
       {"0x10", "foo", "10x", "x10", "1280x720x3", "-5x10", "99999x10", "12x12", "", "1280 x720"}) {
    INFO(bad);
    try {
      parse_size(bad, w, h);
      FAIL("accepted " << bad);
    } catch (const BadArgument& e) {
      const std::string m = e.what();
      CHECK(m.find(std::string("'") + bad + "'") != std::string::npos);
      CHECK(m.find("WxH") != std::string::npos);
      CHECK(m.find("[32, 8192]") != std::string::npos);
    }
  }
  parse_size("1280x720", w, h);
  CHECK(w == 1280);
  CHECK(h == 720);
  CHECK_THROWS_AS(Context(0, 10), BadArgument);
  // The API refuses bad sizes before touching the file system.
  const auto dir = render_test::temp_dir("size");
  FrameOptions o;
  o.width = 0;
  o.height = 10;
  CHECK_THROWS_AS(write_column_png(render_test::snapshot({0.005}, {0}), (dir / "f.png").string(), o),
                  BadArgument);
  PlotSpec ps;
  ps.width = 10;
  CHECK_THROWS_AS(write_plot_png(ps, (dir / "p.png").string()), std::runtime_error);
  CHECK(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

TEST_CASE("render: unwritable paths fail with the path named and leave no files") {
  const auto dir = render_test::temp_dir("unwritable");
  const auto file = dir / "plain-file";
  std::ofstream(file) << "x";
  const Snapshot s = render_test::snapshot({0.005, 0.015}, {0, 0});
  for (const auto& bad : {dir / "missing-folder" / "f.png", file / "f.png"}) {
    INFO(bad.string());
    try {
      write_column_png(s, bad.string());
      FAIL("wrote " << bad.string());
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find(bad.string()) != std::string::npos);
    }
  }
  // Renaming onto a folder fails: the temporary file must be gone afterwards.
  std::filesystem::create_directories(dir / "a-folder.png");
  CHECK_THROWS_AS(write_column_png(s, (dir / "a-folder.png").string()), std::runtime_error);
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++n;
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  }
  CHECK(n == 2);  // plain-file and a-folder.png only
  std::filesystem::remove_all(dir);
}
