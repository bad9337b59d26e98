#include "microbed/params.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>

#include "microbed/law_table.hpp"
#include "microbed/suggest.hpp"

namespace microbed {

std::string_view law_name(Law law) {
  return law_entry(law).name;
}

std::optional<Law> parse_law(std::string_view s) {
  if (const LawEntry* e = find_law(s)) return e->law;
  return std::nullopt;
}

std::string law_suggestion(std::string_view s) {
  std::vector<std::string> names;
  for (const LawEntry& e : law_table()) names.emplace_back(e.name);
  return did_you_mean(s, names);
}

std::string_view contact_name(Contact c) {
  switch (c) {
    case Contact::Lasting:
      return "lasting";
    case Contact::Merge:
      return "merge";
    case Contact::Elastic:
      return "elastic";
  }
  return "?";
}

std::optional<Contact> parse_contact(std::string_view s) {
  for (Contact c : kAllContacts)
    if (contact_name(c) == s) return c;
  return std::nullopt;
}

std::string_view tc_rule_name(TcRule r) {
  switch (r) {
    case TcRule::Scaled:
      return "scaled";
    case TcRule::Fixed:
      return "fixed";
    case TcRule::Off:
      return "off";
  }
  return "?";
}

double Params::tc_s() const {
  switch (tc_rule) {
    case TcRule::Scaled:
      return kTcRef * std::sqrt(1e-4 / g_scale);  // kTcRef · sqrt(1e-4 g0 / g)
    case TcRule::Fixed:
      return tc;
    case TcRule::Off:
      return 0;
  }
  return 0;
}

double Params::omega() const {
  // A0 = 0 is a still plate: Γ then only sets the cycle length, as if A0 were d.
  const double a = a0 > 0 ? a0_m() : kD;
  return std::sqrt(gamma * g() / a);
}

double Params::vc() const {
  return v_c > 0 ? v_c : std::sqrt(kG0 * kD);
}

std::vector<std::string> Params::validate_all() const {
  std::vector<std::string> e;
  auto fin = [](double x) { return std::isfinite(x); };
  if (n < 1 || n > 10'000'000)
    e.push_back(fmt::format("--n {}: the number of rods must be an integer in 1..10000000", n));
  if (!fin(r_c) || r_c < 0 || r_c > 1)
    e.push_back(fmt::format("--r {}: the CRC restitution must be in [0, 1]", r_c));
  if (!fin(eps) || eps <= 0 || eps > 1) e.push_back(fmt::format("--eps {}: ε must be in (0, 1]", eps));
  if (!fin(v_c) || v_c < 0 || v_c > 1e3)
    e.push_back(fmt::format("--vc {}: v_c must be in (0, 1000] m/s (0 = default sqrt(g0 d))", v_c));
  if (!fin(gamma) || gamma <= 0 || gamma > 1e6)
    e.push_back(fmt::format("--gamma {}: Γ must be a finite number in (0, 1e6]", gamma));
  if (!fin(g_scale) || g_scale <= 0 || g_scale > 1e3)
    e.push_back(fmt::format("--g-scale {}: g/g0 must be a finite number in (0, 1000]", g_scale));
  if (!fin(a0) || a0 < 0 || a0 > 1e4)
    e.push_back(fmt::format("--a0 {}: the amplitude (units of d) must be in [0, 1e4]", a0));
  if (!fin(cycles) || cycles <= 0 || cycles > 1e9)
    e.push_back(fmt::format("--cycles {}: the measurement length must be in (0, 1e9] cycles", cycles));
  if (!fin(warmup) || warmup < 0 || warmup > 1e9)
    e.push_back(fmt::format("--warmup {}: the warm-up must be in [0, 1e9] collisions per rod", warmup));
  if (samples_per_cycle < 1 || samples_per_cycle > 100000)
    e.push_back(fmt::format("--samples-per-cycle {}: must be an integer in 1..100000", samples_per_cycle));
  if (tc_rule != TcRule::Fixed && tc != 0)
    e.push_back(fmt::format("t_c = {} s is set but the rule is '{}': fix t_c with set_tc() (--tc)", tc,
                            tc_rule_name(tc_rule)));
  if (tc_rule == TcRule::Fixed && (!fin(tc) || tc <= 0 || tc > 1))
    e.push_back(fmt::format("--tc {}: t_c must be in [0, 1] s (0 turns the guard off)", tc));
  if (!fin(lasting_span) || lasting_span <= 0 || lasting_span > 1e6)
    e.push_back(fmt::format("--lasting-span {}: must be in (0, 1e6] (units of t_c)", lasting_span));
  if (!fin(lasting_rate) || lasting_rate < 0 || lasting_rate > 1e12)
    e.push_back(
        fmt::format("--lasting-rate {}: must be in [0, 1e12] collisions per rod per cycle", lasting_rate));
  if (!fin(lasting_off_rate) || lasting_off_rate < 0 || lasting_off_rate > lasting_rate)
    e.push_back(fmt::format("--lasting-off-rate {}: must be in [0, --lasting-rate]", lasting_off_rate));
  if (lasting_count < 1 || lasting_count > 256)
    e.push_back(fmt::format("--lasting-count {}: must be an integer in 1..256", lasting_count));
  if (r_bins < 1 || r_bins > 1000000) e.push_back(fmt::format("--r-bins {}: must be in 1..1000000", r_bins));
  if (v_bins < 1 || v_bins > 1000000) e.push_back(fmt::format("--v-bins {}: must be in 1..1000000", v_bins));
  if (!fin(v_range) || v_range < 0 || v_range > 1e3)
    e.push_back(fmt::format("--v-range {}: must be in [0, 1000] m/s (0 = automatic)", v_range));
  if (!fin(max_wall_s) || max_wall_s < 0) e.push_back(fmt::format("max_wall_s {}: must be >= 0", max_wall_s));
  if (law == Law::Random) {
    if (r_pdf_density.empty())
      e.push_back(r_pdf.empty() ? std::string("--law random needs --r-pdf FILE (a PDF of r to draw from)")
                                : fmt::format("--r-pdf {}: no PDF was read", r_pdf));
    else if (r_pdf_edges.size() != r_pdf_density.size() + 1)
      e.push_back("the PDF of r needs k+1 bin edges for k densities");
    else {
      double mass = 0;
      for (size_t i = 0; i < r_pdf_density.size(); ++i) {
        const double w = r_pdf_edges[i + 1] - r_pdf_edges[i];
        if (!(w > 0) || !fin(r_pdf_density[i]) || r_pdf_density[i] < 0) {
          e.push_back("the PDF of r needs increasing bin edges and finite densities >= 0");
          mass = -1;
          break;
        }
        mass += w * r_pdf_density[i];
      }
      if (mass == 0) e.push_back("the PDF of r has zero total mass");
      if (!r_pdf_edges.empty() && (r_pdf_edges.front() < 0 || r_pdf_edges.back() > 1))
        e.push_back(fmt::format("the PDF of r spans [{}, {}]: r must lie in [0, 1]", r_pdf_edges.front(),
                                r_pdf_edges.back()));
    }
  }
  if (law == Law::Table) {
    if (r_table_v.empty())
      e.push_back(r_table.empty() ? std::string("--law table needs --r-table FILE (a CSV of v,r)")
                                  : fmt::format("--r-table {}: no table was read", r_table));
    else if (r_table_v.size() != r_table_r.size() || r_table_v.size() < 2)
      e.push_back("the table of r(v) needs at least two rows, each a v and an r");
    else
      for (std::size_t i = 0; i < r_table_v.size(); ++i) {
        const double v = r_table_v[i], r = r_table_r[i];
        if (!fin(v) || v < 0 || !fin(r) || r < 0 || r > 1 || (i > 0 && !(v > r_table_v[i - 1]))) {
          e.push_back(
              fmt::format("the table of r(v), row {} (v = {}, r = {}): v must increase strictly, "
                          "r lie in [0, 1]",
                          i + 1, v, r));
          break;
        }
      }
  }
  return e;
}

}  // namespace microbed
