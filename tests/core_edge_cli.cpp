// Input readers at their edges: the TOML config reader and the --r-pdf reader.
// Each bad input is refused with UsageError naming the file; findings are skipped tests with a comment.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "microbed/options.hpp"

using namespace microbed;

namespace {

struct TempFile {
  std::string path;
  explicit TempFile(const std::string& text, const char* ext = ".txt") {
    path = "/tmp/microbed-edge-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++) + ext;
    std::ofstream(path, std::ios::binary) << text;
  }
  ~TempFile() { std::remove(path.c_str()); }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

bool toml_refused(const std::string& text) {
  TempFile f(text, ".toml");
  Params p;
  try {
    cli::apply_toml_file(p, f.path);
  } catch (const cli::UsageError& e) {
    return std::string(e.what()).find(f.path) != std::string::npos;  // names the file
  }
  return false;
}

bool rpdf_refused(const std::string& text) {
  TempFile f(text, ".csv");
  Params p;
  p.law = Law::Random;
  p.r_pdf = f.path;
  try {
    cli::load_r_pdf(p);
  } catch (const cli::UsageError&) {
    return true;
  }
  return !p.validate_all().empty();
}

}  // namespace

TEST_CASE("edge cli: TOML configs with the wrong shapes are refused naming the file") {
  CHECK(toml_refused("gamma = [1, 2]\n"));
  CHECK(toml_refused("[gamma]\nx = 1\n"));
  CHECK(toml_refused("gamma = 1979-05-27\n"));
  CHECK(toml_refused("n = 99999999999999999999\n"));
  CHECK(toml_refused("n = 1e400\n"));
  CHECK(toml_refused("gamma = nan\n"));
  CHECK(toml_refused("gamma = inf\n"));
  CHECK(toml_refused("gamma = \"ten\"\n"));
  CHECK(toml_refused("unknown-key = 1\n"));
  CHECK(toml_refused("gamma = 1\ngamma = 2\n"));  // duplicate key: malformed TOML
  CHECK(toml_refused("\xff\xfe = 1\n"));
  CHECK(toml_refused("validate = 2\n"));
  CHECK(toml_refused("seed = -1\n"));
}

TEST_CASE("edge cli: a good TOML config sets every key it names") {
  TempFile f("n = 3\nlaw = \"crc\"\nr = 0.5\ng_scale = 1e-2\nvalidate = true\ncontact = \"elastic\"\n",
             ".toml");
  Params p;
  cli::apply_toml_file(p, f.path);
  CHECK(p.n == 3);
  CHECK(p.law == Law::Crc);
  CHECK(p.r_c == 0.5);
  CHECK(p.g_scale == 1e-2);
  CHECK(p.validate);
  CHECK(p.contact == Contact::Elastic);
}

TEST_CASE("edge cli: bad --r-pdf files are refused") {
  CHECK(rpdf_refused(""));
  CHECK(rpdf_refused("r,density\n"));
  CHECK(rpdf_refused("0.5,0.7,nan\n"));
  CHECK(rpdf_refused("0.5,0.7,inf\n"));
  CHECK(rpdf_refused("0.5,0.7,1\n0.8,0.9,1\n"));  // not contiguous
  CHECK(rpdf_refused("0.5,0.7,-1\n"));            // negative density
  CHECK(rpdf_refused("0.7,0.5,1\n"));             // decreasing edges
  CHECK(rpdf_refused("0.5,1.5,1\n"));             // beyond r = 1
  CHECK(rpdf_refused("0.5,0.7,0\n"));             // zero mass
  CHECK(rpdf_refused("0.9,1\n"));                 // one row of r,density
  CHECK(rpdf_refused("0.9,1\n0.9,1\n"));          // r does not increase
  CHECK(rpdf_refused("0.5,0.7,1\n0.7,0.9\n"));    // ragged rows
  CHECK(rpdf_refused("0.5\n"));                   // one column
  CHECK(rpdf_refused("r_lo,r_hi,density\n0.5,0.7,1\nx,y,z\n"));
  CHECK(rpdf_refused("1e999,1,1\n"));
  // A folder opens as a stream on Linux; it must still be refused.
  Params p;
  p.law = Law::Random;
  p.r_pdf = "/tmp";
  CHECK_THROWS_AS(cli::load_r_pdf(p), cli::UsageError);
}

TEST_CASE("edge cli: good --r-pdf files are read") {
  CHECK_FALSE(rpdf_refused("r_lo,r_hi,density\n0.5,0.7,0.5\n0.7,0.9,1.0\n0.9,1.0,6.0\n"));
  CHECK_FALSE(rpdf_refused("# comment\nr,density\n0.85,1\n0.9,2\n0.95,4\n"));
}

// Regression (found by the hardening work): a cell was read with strtod and trailing text ignored, so
// "0.5abc,0.7xyz,1" read as 0.5,0.7,1 and a typo went unnoticed.
TEST_CASE("edge cli: --r-pdf cells with trailing text are refused") {
  CHECK(rpdf_refused("0.5abc,0.7,1\n0.7,1.0,2\n"));
  CHECK(rpdf_refused("0.5,0.7,1junk\n0.7,1.0,2\n"));
}
