#pragma once
// The law table: one entry per restitution law, the only place that names a law. The option parser and
// --help, the sweep/map/compare law lists, the dashboard's law cycling and colours, the renderer's colours,
// the checkpoint's bounds and docs/PHYSICS.md's law table (tests/core_law_table.cpp checks it) are made
// from it. The formulas themselves are RestitutionLaw's (laws.hpp); an entry names the two evaluations it
// uses (fast roots, or libm with --fast-math off).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "microbed/params.hpp"

namespace microbed {

// The evaluations of r(v) that RestitutionLaw::operator() switches on (laws.hpp).
enum class LawEval : std::uint8_t {
  Crc,
  Vdrc,
  Bizon,
  McNamaraFalcon,
  Random,
  Table,
  VdrcLibm,
  BizonLibm,
  McNamaraFalconLibm
};

// A terminal colour, numbered as tui::Color (tui/grid.hpp).
enum class TermColour : std::uint8_t { Default, Red, Green, Yellow, Blue, Magenta, Cyan, White };

struct LawEntry {
  Law law;
  std::string_view name;         // --law NAME, the JSON params' "law", every list of laws
  std::string_view description;  // one line: what the law is (--help, docs/PHYSICS.md)
  std::string_view formula;      // r(v) as docs/PHYSICS.md §2 writes it
  std::string_view uses;         // the run options it reads ("" for none), e.g. "--eps --vc"
  std::string_view needs;        // the option without which it cannot run ("" for none), e.g. "--r-pdf"
  TermColour term_colour;        // the dashboard's colour of the law
  std::uint32_t rgb;             // the renderer's colour, 0xRRGGBB
  LawEval fast, libm;            // r(v) with --fast-math on and off
  bool in_map;                   // a law of `map --laws`
};

// Every law, in the order of --help and of the dashboard's l/L.
std::span<const LawEntry> law_table();
// The entry of `law` (every Law has one).
const LawEntry& law_entry(Law law);
// The one lookup from a name to a law: the entry called `name`, or nullptr.
const LawEntry* find_law(std::string_view name);
// Which laws a list names: all, the map's (in_map), or those that need no file (the sweep's `--law all`).
enum class LawSet { All, Map, NoFile };
// The names of a set joined by `sep`, in the table's order.
std::string law_names(std::string_view sep = ", ", LawSet set = LawSet::All);

}  // namespace microbed
