// Sweep machinery: lists and ranges, grids, shards, hashes, the resumable runner (with a fake runner),
// tables; and the random law reproducing the PDF it draws from (a real run).
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <set>

#include "microbed/io.hpp"
#include "microbed/options.hpp"
#include "microbed/run.hpp"
#include "microbed/sweep.hpp"

using namespace microbed;
using namespace microbed::study;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const char* name) {
  fs::path d =
      fs::temp_directory_path() / (std::string("microbed_study_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
// A runner that does not simulate: a record whose "result" depends only on the parameters.
nlohmann::json fake_record(const SweepPoint& pt, std::atomic<int>& calls) {
  ++calls;
  nlohmann::json j;
  j["index"] = pt.index;
  j["hash"] = pt.hash;
  j["label"] = pt.label();
  j["grid"] = nlohmann::json::object();
  j["result"] = {{"lambda", pt.params.gamma * 0.5 + static_cast<double>(pt.params.seed)},
                 {"collisions", 10},
                 {"params", params_to_json(pt.params)}};
  return j;
}
}  // namespace

TEST_CASE("number lists: items, linear and log ranges") {
  CHECK(parse_number_list("1,2,5") == std::vector<double>{1, 2, 5});
  CHECK(parse_number_list("1:10:4") == std::vector<double>{1, 4, 7, 10});
  auto l = parse_number_list("log:1:100:5");
  REQUIRE(l.size() == 5);
  CHECK(l[0] == 1);
  CHECK(l[2] == doctest::Approx(10));
  CHECK(l[1] == 3.16228);  // interior values rounded to 6 significant digits
  CHECK(l[4] == 100);
  CHECK(parse_number_list("0.5,log:1:100:3").size() == 4);
  CHECK(parse_number_list("7:7:1") == std::vector<double>{7});
  for (const char* bad :
       {"", "1,,2", "a", "1:2", "1:2:0", "log:0:10:3", "log:1:10", "1:2:3:4", "1:2:2.5", "nan"})
    CHECK_THROWS_AS(parse_number_list(bad), cli::UsageError);
}

TEST_CASE("axis values: laws, integers, numbers") {
  CHECK(parse_axis_values("law", "crc,vdrc") == std::vector<std::string>{"crc", "vdrc"});
  CHECK(parse_axis_values("law", "all").size() == 4);
  CHECK_THROWS_AS(parse_axis_values("law", "crc,nope"), cli::UsageError);
  CHECK(parse_axis_values("seed", "1:3:3") == std::vector<std::string>{"1", "2", "3"});
  CHECK_THROWS_AS(parse_axis_values("n", "1.5"), cli::UsageError);
  CHECK(parse_axis_values("g-scale", "1,1e-4") == std::vector<std::string>{"1", "0.0001"});
  CHECK(format_number(0.1) == "0.1");
  CHECK(std::strtod(format_number(1.0 / 3).c_str(), nullptr) == 1.0 / 3);
}

TEST_CASE("grid expansion: order, coordinates, validation, hashes") {
  Params base;
  std::vector<GridAxis> axes{{"g-scale", {"1", "0.0001"}}, {"gamma", {"2", "5", "10"}}, {"seed", {"1", "2"}}};
  auto pts = expand_grid(base, axes);
  REQUIRE(pts.size() == 12);
  CHECK(pts[0].params.g_scale == 1);
  CHECK(pts[1].params.seed == 2);  // last axis fastest
  CHECK(pts[2].params.gamma == 5);
  CHECK(pts[11].params.g_scale == 1e-4);
  CHECK(pts[11].label() == "g-scale=0.0001 gamma=10 seed=2");
  std::set<std::string> hashes;
  for (const auto& p : pts) hashes.insert(p.hash);
  CHECK(hashes.size() == 12);
  // The hash depends on every parameter, and on the tag.
  Params q = base;
  CHECK(point_hash(q) == point_hash(base));
  q.cycles = 4999;
  CHECK(point_hash(q) != point_hash(base));
  CHECK(point_hash(base, "spectrum") != point_hash(base));
  Params rnd = base;
  rnd.law = Law::Random;
  rnd.r_pdf_edges = {0.9, 1.0};
  rnd.r_pdf_density = {10};
  Params rnd2 = rnd;
  rnd2.r_pdf_edges = {0.8, 1.0};
  rnd2.r_pdf_density = {5};
  CHECK(point_hash(rnd) != point_hash(rnd2));
  // Invalid points are all reported, before anything runs.
  CHECK_THROWS_AS(expand_grid(base, {{"gamma", {"5", "-1"}}}), cli::UsageError);
  CHECK_THROWS_AS(expand_grid(base, {{"n", {"0"}}}), cli::UsageError);
}

TEST_CASE("shards are disjoint and cover the grid") {
  CHECK(parse_shard("2/3").k == 2);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/2"})
    CHECK_THROWS_AS(parse_shard(bad), cli::UsageError);
  for (int m : {1, 2, 3, 7}) {
    std::vector<int> hits(50, 0);
    for (int k = 1; k <= m; ++k)
      for (std::size_t i = 0; i < hits.size(); ++i)
        if (in_shard(i, Shard{k, m})) ++hits[i];
    for (int h : hits) CHECK(h == 1);
  }
}

TEST_CASE("run_sweep keeps finished points and resumes, tables") {
  const fs::path dir = temp_dir("resume");
  Params base;
  auto pts = expand_grid(base, {{"gamma", {"2", "5", "10"}}, {"seed", {"1", "2"}}});
  std::atomic<int> calls{0};
  SweepOptions so;
  so.out = dir;
  so.jobs = 2;
  so.quiet = true;
  // First pass: the runner fails on two points (as a killed sweep would lose them).
  so.runner = [&](const SweepPoint& pt, const RunOptions&) {
    if (pt.index == 1 || pt.index == 4) throw std::runtime_error("boom");
    return fake_record(pt, calls);
  };
  auto r1 = run_sweep(pts, so);
  CHECK(r1.computed == 4);
  CHECK(r1.errors.size() == 2);
  CHECK(r1.records.size() == 4);
  CHECK(calls.load() == 4);
  // Second pass: only the two missing points run.
  so.runner = [&](const SweepPoint& pt, const RunOptions&) { return fake_record(pt, calls); };
  auto r2 = run_sweep(pts, so);
  CHECK(r2.reused == 4);
  CHECK(r2.computed == 2);
  CHECK(calls.load() == 6);
  REQUIRE(r2.records.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(r2.records[i]["index"].get<std::size_t>() == i);
  // A changed fixed option never reuses a stale point.
  Params base2 = base;
  base2.cycles = 100;
  auto pts2 = expand_grid(base2, {{"gamma", {"2", "5", "10"}}, {"seed", {"1", "2"}}});
  auto r3 = run_sweep(pts2, so);
  CHECK(r3.reused == 0);
  CHECK(r3.computed == 6);
  // Tables.
  std::vector<nlohmann::json> rows;
  for (const auto& r : r2.records) rows.push_back(flat_row(r));
  CHECK(rows[0].contains("params.gamma"));
  const std::string csv = rows_to_csv(rows);
  CHECK(csv.rfind("index,hash,", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 7);
  auto back = read_point_records(dir);
  CHECK(back.size() == 12);  // both sweeps' points are in the folder
  fs::remove_all(dir);
}

TEST_CASE("sweep: law random reproduces the PDF it draws from") {
  // A PDF with structure on [0.9, 1): four bins of width 0.025.
  Params p;
  p.law = Law::Random;
  p.n = 10;
  p.gamma = 10;
  p.g_scale = 1e-4;
  p.cycles = 10000;
  p.warmup = 1000;
  p.r_bins = 400;  // bins of 0.0025: ten per PDF bin
  p.r_pdf_edges = {0.9, 0.925, 0.95, 0.975, 1.0};
  const std::vector<double> prob{0.4, 0.3, 0.2, 0.1};
  for (double q : prob) p.r_pdf_density.push_back(q / 0.025);
  REQUIRE(p.validate_all().empty());
  const RunResult r = run_protocol(p);
  const Histogram& h = r.measurement->r_all;
  // Collisions the TC guard made elastic have r = 1 exactly: they are not draws of the law.
  const double draws = static_cast<double>(h.total) - static_cast<double>(r.tc_elastic);
  REQUIRE(draws > 5000);
  std::vector<double> counts(4, 0.0);
  for (int b = 0; b < h.bins(); ++b) {
    const double x = h.center(b);
    if (x < 0.9 || x >= 1.0) continue;
    counts[static_cast<std::size_t>((x - 0.9) / 0.025)] += h.counts[b];
  }
  counts[3] -= static_cast<double>(r.tc_elastic);  // the r = 1 bin holds the TC-elastic ones
  double chi2 = 0;
  for (int k = 0; k < 4; ++k) {
    const double e = draws * prob[k];
    chi2 += (counts[k] - e) * (counts[k] - e) / e;
  }
  // 3 degrees of freedom: P(chi2 > 16.3) = 0.001 for independent draws.
  CHECK(chi2 < 16.3);
  // Inside a bin the draws are uniform: the mean of the law is Σ p_k (bin centre).
  double mean = 0;
  for (int k = 0; k < 4; ++k) mean += prob[k] * (0.9125 + 0.025 * k);
  const double mean_draws = (r.mean_r * h.total - 1.0 * r.tc_elastic) / draws;
  const double sd = 0.025;  // conservative per-draw spread
  CHECK(std::abs(mean_draws - mean) < 5 * sd / std::sqrt(draws));
}

TEST_CASE("PDFs of different seeds on one grid: widen matches a histogram that grew") {
  Histogram a(-1.0, 1.0, 8), b(-1.0, 1.0, 8);
  b.set_growing(true);
  for (double x : {-0.8, -0.1, 0.2, 0.3, 0.7}) a.add(x), b.add(x);
  b.add(3.5);  // b grows twice, to [-4, 4]
  REQUIRE(b.growth == 2);
  HistView va, vb;
  for (auto* p : {&va, &vb}) {
    const Histogram& h = p == &va ? a : b;
    p->lo = h.lo, p->hi = h.hi, p->bins = h.bins(), p->total = h.total;
    for (int k = 0; k < h.bins(); ++k) p->density.push_back(h.density(k));
  }
  CHECK(doublings_between(va, vb) == 2);
  CHECK(doublings_between(vb, va) == -1);  // narrowing is not possible
  const HistView w = widen(va, 2);
  CHECK(w.lo == -4.0);
  CHECK(w.hi == 4.0);
  // Same counts per wide bin as b without its extra value: density · total · width.
  for (int k = 0; k < 8; ++k) {
    const double count_w = w.density[static_cast<std::size_t>(k)] * 5 * w.width();
    const double count_b = b.counts[static_cast<std::size_t>(k)] - (k == 7 ? 1 : 0);
    CHECK(count_w == doctest::Approx(count_b));
  }
  HistView shifted = va;
  shifted.lo += 0.5, shifted.hi += 0.5;  // another centre
  CHECK(doublings_between(shifted, vb) == -1);
}

TEST_CASE("CSV rows: a field with a comma, a double quote, CR or LF is quoted, quotes doubled (RFC 4180)") {
  CHECK(io::csv_row({}) == "\n");
  CHECK(io::csv_row({"a", "", "1.5e-3"}) == "a,,1.5e-3\n");
  CHECK(io::csv_row({"b,c", "say \"hi\"", "x\ny", "r\r"}) == "\"b,c\",\"say \"\"hi\"\"\",\"x\ny\",\"r\r\"\n");
  // The sweep's table quotes through the same writer: an array cell (dumped as text) holds commas.
  nlohmann::json row = nlohmann::json::object();
  row["index"] = 0;
  row["hash"] = "h";
  row["v"] = "[1,2]";
  row["w"] = nullptr;
  const std::string csv = rows_to_csv({row});
  CHECK(csv == "index,hash,v,w\n0,h,\"[1,2]\",\n");
}

TEST_CASE("split: the items between separators, an empty last item after a trailing one") {
  CHECK(split("", ',').empty());
  CHECK(split("a", ',') == std::vector<std::string>{"a"});
  CHECK(split("a,,b", ',') == std::vector<std::string>{"a", "", "b"});
  CHECK(split("a,", ',') == std::vector<std::string>{"a", ""});
  CHECK(split("log:1:2:3", ':').size() == 4);
}
