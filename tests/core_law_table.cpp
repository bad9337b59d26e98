// The law table (law_table.hpp) and the measured law (--law table: PchipTable in laws.hpp): every law has
// one entry, found by its name, with both colours; docs/PHYSICS.md's table is the law table's; a table
// interpolates monotonically, is constant outside its rows, and a table sampled from VDRC's formula gives
// VDRC's observables; the table travels through a checkpoint and runs beside another law in lock-step.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core_helpers.hpp"
#include "microbed/checkpoint.hpp"
#include "microbed/compare.hpp"
#include "microbed/law_table.hpp"
#include "microbed/laws.hpp"
#include "microbed/run.hpp"
#include "microbed/session.hpp"

using namespace microbed;

namespace {

// docs/PHYSICS.md §2's row of a law, as the law table makes it.
std::string docs_row(const LawEntry& e) {
  std::string uses = e.uses.empty() ? "" : "`" + std::string(e.uses) + "`";
  return "| `" + std::string(e.name) + "` | " + std::string(e.description) + " | " + std::string(e.formula) +
         " | " + uses + " |";
}

// r of a PCHIP in the Hermite basis at v inside the rows, from the table's slopes: an evaluation that
// shares nothing with PchipTable's bucket lookup and Horner coefficients.
double hermite(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& m,
               double v) {
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), v) - x.begin()) - 1;
  const double h = x[i + 1] - x[i], t = (v - x[i]) / h;
  const double h00 = (1 + 2 * t) * (1 - t) * (1 - t), h10 = t * (1 - t) * (1 - t);
  const double h01 = t * t * (3 - 2 * t), h11 = t * t * (t - 1);
  return h00 * y[i] + h10 * h * m[i] + h01 * y[i + 1] + h11 * h * m[i + 1];
}

double vdrc_formula(const Params& p, double v) {
  return v < p.vc() ? 1 - (1 - p.eps) * std::pow(v / p.vc(), 0.2) : p.eps;
}

}  // namespace

TEST_CASE("law table: one entry per law, found by its name, with a description and both colours") {
  REQUIRE(law_table().size() == std::size(kAllLaws));
  std::set<std::string_view> names;
  std::set<std::uint32_t> rgbs;
  std::set<int> terms;
  for (std::size_t i = 0; i < law_table().size(); ++i) {
    const LawEntry& e = law_table()[i];
    CAPTURE(e.name);
    // The checkpoint stores a law as its enum value and bounds it by the table's size.
    CHECK(static_cast<std::size_t>(e.law) == i);
    CHECK(kAllLaws[i] == e.law);
    CHECK(&law_entry(e.law) == &e);
    CHECK(find_law(e.name) == &e);
    CHECK(parse_law(e.name) == e.law);
    CHECK(law_name(e.law) == e.name);
    CHECK(!e.description.empty());
    CHECK(!e.formula.empty());
    CHECK(e.term_colour != TermColour::Default);
    names.insert(e.name);
    rgbs.insert(e.rgb);
    terms.insert(static_cast<int>(e.term_colour));
    // A law that needs a file names it among the options it uses.
    if (!e.needs.empty()) CHECK(e.uses.find(e.needs) != std::string_view::npos);
  }
  // Names and both colours tell every law apart.
  CHECK(names.size() == law_table().size());
  CHECK(rgbs.size() == law_table().size());
  CHECK(terms.size() == law_table().size());
  CHECK(find_law("no-such-law") == nullptr);
  CHECK(!parse_law(""));
  // The lists made from it: every name once, and the map's and the sweep's `all` subsets.
  const std::string all = law_names();
  for (const LawEntry& e : law_table()) {
    CHECK(all.find(std::string(e.name)) != std::string::npos);
    CHECK((law_names(",", LawSet::Map).find(std::string(e.name)) != std::string::npos) == e.in_map);
  }
  CHECK(law_names(",", LawSet::NoFile).find(std::string(law_name(Law::Table))) == std::string::npos);
}

TEST_CASE("law table: docs/PHYSICS.md's table of laws is the law table, row for row") {
  std::ifstream in(std::string(MICROBED_TEST_DIR) + "/../docs/PHYSICS.md");
  REQUIRE(in);
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string table = "| `--law` | what | r(v) | uses |\n|---|---|---|---|\n";
  for (const LawEntry& e : law_table()) table += docs_row(e) + "\n";
  INFO("docs/PHYSICS.md §2 should hold this table:\n" << table);
  CHECK(doc.find(table) != std::string::npos);
}

TEST_CASE("measured law: a two-point table is monotone between its rows and constant outside them") {
  Params p;
  p.law = Law::Table;
  p.r_table_v = {0.1, 0.5};
  p.r_table_r = {0.9, 0.6};
  const RestitutionLaw law(p);
  Rng rng(1);
  // Below the first row: the first row's r; above the last: the last's (exactly: no arithmetic there).
  for (double v : {0.0, 1e-300, 1e-6, 0.05, 0.0999999}) CHECK(law(v, rng) == 0.9);
  for (double v : {0.5, 0.5000001, 0.7, 10.0, 1e300}) CHECK(law(v, rng) == 0.6);
  // At the rows exactly, and between: falling, strictly inside (0.6, 0.9), a straight line for two rows
  // (both slopes are the secant's), to round-off: a few flops on O(1) values, 1e-15.
  CHECK(law(0.1, rng) == 0.9);
  double prev = 0.9;
  for (int k = 1; k < 400; ++k) {
    const double v = 0.1 + 0.4 * k / 400.0;
    const double r = law(v, rng);
    CAPTURE(v);
    CHECK(r <= prev);
    CHECK(r > 0.6);
    CHECK(r < 0.9);
    CHECK(std::fabs(r - (0.9 - 0.75 * (v - 0.1))) < 1e-15);
    prev = r;
  }
  // Rising the other way round, and from v = 0.
  p.r_table_v = {0, 1e-3};
  p.r_table_r = {0.2, 0.7};
  const RestitutionLaw up(p);
  CHECK(up(0.0, rng) == 0.2);
  CHECK(up(5e-4, rng) == doctest::Approx(0.45).epsilon(1e-12));
  CHECK(up(2e-3, rng) == 0.7);
}

TEST_CASE("measured law: no overshoot at flats and turns, and the bucket lookup equals the Hermite form") {
  // Rows with a flat part, a turn and uneven spacing over six decades.
  const std::vector<double> v = {1e-6, 2e-6, 1e-4, 3e-4, 1e-3, 0.01, 0.02, 0.5, 1.0};
  const std::vector<double> r = {1.0, 0.99, 0.95, 0.95, 0.8, 0.85, 0.7, 0.7, 0.3};
  const PchipTable t(v, r);
  const std::vector<double>& m = t.slopes();
  REQUIRE(m.size() == v.size());
  CHECK(m[2] == 0);  // a flat neighbour: zero slope (Fritsch–Carlson)
  CHECK(m[3] == 0);
  CHECK(m[4] == 0);  // a turn: zero slope
  CHECK(m[5] == 0);
  for (std::size_t i = 0; i + 1 < v.size(); ++i) {
    const double lo = std::min(r[i], r[i + 1]), hi = std::max(r[i], r[i + 1]);
    CHECK(t(v[i]) == doctest::Approx(r[i]).epsilon(1e-15));
    for (int k = 1; k < 200; ++k) {
      const double x = v[i] + (v[i + 1] - v[i]) * k / 200.0;
      const double y = t(x);
      CAPTURE(x);
      // Monotone between the rows: inside their range, up to round-off (1e-15 on O(1) values).
      CHECK(y >= lo - 1e-15);
      CHECK(y <= hi + 1e-15);
      // Two evaluations of one cubic (Horner in v - v_i against the Hermite basis in (v - v_i)/h): they
      // differ by round-off only, a few ulp of the O(1) terms: 1e-13 absolute.
      CHECK(std::fabs(y - hermite(v, r, m, x)) < 1e-13);
    }
  }
}

TEST_CASE("measured law: a table sampled from VDRC's formula follows it, to O(h^3) and at the kink") {
  Params p;
  testing::vdrc_r_table(p);
  REQUIRE(p.r_table_v.size() == 201);
  REQUIRE(p.r_table_v[175] == p.vc());  // the kink is a row
  const RestitutionLaw law(p);
  Rng rng(1);
  const double below_kink = p.r_table_v[174];
  double smooth = 0, kink = 0;
  for (int k = 0; k <= 80000; ++k) {
    const double v = p.vc() * std::pow(10.0, -7.0 + k / 10000.0);
    const double err = std::fabs(law(v, rng) - vdrc_formula(p, v));
    if (v < below_kink)
      smooth = std::max(smooth, err / ((1 - p.eps) * std::pow(v / p.vc(), 0.2)));
    else if (v <= p.vc())
      kink = std::max(kink, err);
    else
      CHECK(err == 0);  // above v_c: the rows are all ε, and so is r
  }
  // Smooth part: PCHIP's slopes are second-order, so its error is ~ h^3 f'''/27 with h = 9.6 % of v at 25
  // rows a decade; for x^(1/5), x^3 f'''/f = 0.2 · 0.8 · 1.8 = 0.29, so 0.29 · 0.096^3 / 27 ≈ 1e-5 relative
  // to (1-ε)(v/v_c)^(1/5). Bound: 3e-5.
  CHECK(smooth < 3e-5);
  CHECK(smooth > 0);  // an interpolation, not the formula
  // The interval below the kink: PCHIP takes slope 0 at v_c (the flat side's secant is 0) where eq. 1's
  // is (1-ε)/(5 v_c); a slope error Δm at one end moves the Hermite cubic by at most Δm h · 4/27, with
  // h = (1 - 10^(-1/25)) v_c: (1-ε) 0.2 · 0.088 · 4/27 = 2.1e-4 for ε = 0.92. Bound: that plus 5 %.
  CHECK(kink < 1.05 * (1 - p.eps) * 0.2 * (1 - std::pow(10.0, -1.0 / 25)) * 4.0 / 27.0);
}

TEST_CASE(
    "measured law: a table sampled from VDRC's formula gives VDRC's lambda, Zbar and tau_D f within error") {
  // The paper's default column (N = 10, Γ = 10, 1e-4 g), a short run (as the t_c independence checks).
  Params vd;
  vd.warmup = 2000;
  vd.cycles = 800;
  Params tb = vd;
  testing::vdrc_r_table(tb);
  const RunResult a = run_protocol(vd);
  const RunResult b = run_protocol(tb);
  // The two runs share the seed but not the trajectory (r differs by ~1e-6 and the column is chaotic):
  // two independent estimates. Three checks at 4 standard errors (testing::k_sigma): by chance all pass but
  // with p = 3 · 6e-5 = 2e-4, well below a 1 % family failure.
  CHECK(std::fabs(a.lambda - b.lambda) < testing::k_sigma(a.lambda_err, b.lambda_err));
  CHECK(std::fabs(a.zbar - b.zbar) < testing::k_sigma(a.zbar_err, b.zbar_err));
  CHECK(std::fabs(a.tau_d_f - b.tau_d_f) < testing::k_sigma(a.tau_d_f_err, b.tau_d_f_err));
  // The test has resolving power: λ to better than 10 %.
  CHECK(a.lambda_err < 0.1 * a.lambda);
  CHECK(b.lambda_err < 0.1 * b.lambda);
  CHECK(a.collisions != b.collisions);  // another trajectory: the table is not the formula
}

TEST_CASE("measured law: the table is saved in a checkpoint and read back with its path and hash") {
  Params p;
  testing::vdrc_r_table(p, 5);
  p.r_table = "measured.csv";
  p.r_table_hash = "0123456789abcdef";
  p.warmup = 200;
  p.cycles = 10;
  Session s(p);
  while (!s.warm_up(1000)) {
  }
  s.begin_measurement();
  s.advance_to(s.measure_start() + 3);
  const auto back = load_checkpoint(save_checkpoint(s), "test");
  CHECK(back->params().law == Law::Table);
  CHECK(back->params().r_table == p.r_table);
  CHECK(back->params().r_table_hash == p.r_table_hash);
  CHECK(back->params().r_table_v == p.r_table_v);
  CHECK(back->params().r_table_r == p.r_table_r);
  // The law is rebuilt from the saved rows: both go on identically.
  s.advance_to(s.measure_start() + 6);
  back->advance_to(back->measure_start() + 6);
  CHECK(back->observables().collisions == s.observables().collisions);
  CHECK(back->observables().lambda == s.observables().lambda);
}

TEST_CASE("measured law: --compare with table runs it beside VDRC in lock-step, as it runs alone") {
  CHECK_THROWS_WITH_AS(parse_compare("vdrc,table", false), doctest::Contains("--r-table"),
                       std::invalid_argument);
  const auto laws = parse_compare("vdrc,table", false, true, /*has_r_table=*/true);
  REQUIRE(laws.size() == 2);
  Params base;
  testing::vdrc_r_table(base, 5);
  base.law = Law::Vdrc;
  const auto ps = compare_params(base, laws);
  REQUIRE(ps.size() == 2);
  CHECK(ps[1].law == Law::Table);
  SessionOptions so;
  so.warm_up = false;
  std::vector<std::unique_ptr<Session>> owned;
  std::vector<Session*> cols;
  for (const Params& q : ps) {
    owned.push_back(std::make_unique<Session>(q, so));
    owned.back()->begin_measurement();
    cols.push_back(owned.back().get());
  }
  Session lone(ps[1], so);
  lone.begin_measurement();
  LockStep lock(2);
  lock.advance_to(cols, 40.0);
  lone.advance_to(40.0);
  CHECK(cols[1]->observables().collisions > 100);
  CHECK(cols[1]->observables().collisions == lone.observables().collisions);
  CHECK(cols[1]->observables().lambda == lone.observables().lambda);
  CHECK(cols[0]->observables().lambda != cols[1]->observables().lambda);  // another law
}
