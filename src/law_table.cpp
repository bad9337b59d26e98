// The law table (law_table.hpp): the one place that names each restitution law.
#include "microbed/law_table.hpp"

#include <algorithm>
#include <cctype>

namespace microbed {

namespace {

using C = TermColour;
using E = LawEval;
// clang-format off
constexpr LawEntry kLaws[] = {
    {Law::Crc, "crc", "constant restitution coefficient", "r = r_c", "--r", "",
     C::Blue, 0x4c9be8, E::Crc, E::Crc, true},
    {Law::Vdrc, "vdrc", "velocity-dependent restitution, the study's eq. 1",
     "1 − (1−ε)(v/v_c)^(1/5) for v < v_c; ε for v ≥ v_c", "--eps --vc", "",
     C::Yellow, 0xf28e2b, E::Vdrc, E::VdrcLibm, true},
    {Law::Bizon, "bizon", "the Bizon-type law, exponent 3/4",
     "1 − (1−ε)(v/v_c)^(3/4) for v < v_c; ε for v ≥ v_c", "--eps --vc", "",
     C::Green, 0x59c26a, E::Bizon, E::BizonLibm, true},
    {Law::McNamaraFalcon, "mcnamara-falcon", "eq. 1 below v_c, falling as v^(-1/4) above",
     "1 − (1−ε)(v/v_c)^(1/5) for v < v_c; ε (v/v_c)^(−1/4) above (continuous at v_c)", "--eps --vc", "",
     C::Magenta, 0xb07aa1, E::McNamaraFalcon, E::McNamaraFalconLibm, true},
    {Law::Random, "random", "r drawn at each collision from a PDF of r",
     "r drawn independently at each collision from P(r)", "--r-pdf", "--r-pdf",
     C::Cyan, 0xd4c34a, E::Random, E::Random, false},
    {Law::Table, "table", "a measured r(v): monotone cubic (PCHIP) through a CSV of v,r",
     "PCHIP through the rows (v, r); r of the first row below it, of the last above", "--r-table",
     "--r-table", C::Red, 0xe15759, E::Table, E::Table, true},
};
// clang-format on

}  // namespace

std::span<const LawEntry> law_table() {
  return kLaws;
}

const LawEntry& law_entry(Law law) {
  for (const LawEntry& e : kLaws)
    if (e.law == law) return e;
  return kLaws[0];  // unreachable: every Law has an entry (tests/core_law_table.cpp)
}

const LawEntry* find_law(std::string_view name) {
  for (const LawEntry& e : kLaws)
    if (e.name.size() == name.size() &&
        std::equal(e.name.begin(), e.name.end(), name.begin(), [](char a, char b) {  // VDRC is vdrc
          return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
        }))
      return &e;
  return nullptr;
}

std::string law_names(std::string_view sep, LawSet set) {
  std::string s;
  for (const LawEntry& e : kLaws) {
    if ((set == LawSet::Map && !e.in_map) || (set == LawSet::NoFile && !e.needs.empty())) continue;
    if (!s.empty()) s += sep;
    s += e.name;
  }
  return s;
}

}  // namespace microbed
