#pragma once
// Run parameters: one plain "def" struct with defaults (the paper's default case) and one validate()
// that returns every problem in words. The CLI, presets, the TUI, the renderer and the tests all build
// this same struct. Units are in the names' doc comments. The model and every definition: docs/PHYSICS.md.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace microbed {

inline constexpr double kD = 0.01;  // rod length (diameter) d, m
inline constexpr double kG0 = 9.8;  // standard gravity g0, m/s^2
inline constexpr double kPi = 3.14159265358979323846;

// The restitution laws; their names, descriptions and colours are the law table's (law_table.hpp).
enum class Law { Crc, Vdrc, Bizon, McNamaraFalcon, Random, Table };
std::string_view law_name(Law law);
// The law called `s`, in any case ("VDRC" is Law::Vdrc; find_law in law_table.hpp), or nullopt.
std::optional<Law> parse_law(std::string_view s);
// " (did you mean vdrc?)" for a name close to a law's, else "": for the messages that refuse a law name.
std::string law_suggestion(std::string_view s);
// What a collision flagged by the TC guard (within t_c of the last one) does (docs/MODEL.md).
//  lasting: elastic as in pure TC, unless the contact lasts: a chain of a rod's collisions, each within t_c
//  of
//           the previous, spanning Params::lasting_span · t_c, makes a flagged collision a rigid merge (free
//           bodies) or a rest (on a pushing base). The default.
//  merge:   every flagged collision is a lasting contact (merge or rest); kept for comparison
//  elastic: the pure TC model of Luding & McNamara (r = 1), no merging
enum class Contact { Lasting, Merge, Elastic };
std::string_view contact_name(Contact c);
std::optional<Contact> parse_contact(std::string_view s);
inline constexpr Law kAllLaws[] = {Law::Crc,    Law::Vdrc, Law::Bizon, Law::McNamaraFalcon,
                                   Law::Random, Law::Table};
inline constexpr Contact kAllContacts[] = {Contact::Lasting, Contact::Merge, Contact::Elastic};
// How t_c is chosen. scaled: kTcRef s at 1e-4 g, scaled like the column's time unit sqrt(d/g), so that CRC
// is exactly g-invariant at fixed Γ; fixed: Params::tc seconds; off: no guard.
enum class TcRule { Scaled, Fixed, Off };
std::string_view tc_rule_name(TcRule r);
inline constexpr double kTcRef = 1e-5;  // t_c at 1e-4 g under the scaled rule, s
// When a landing on the base comes to rest (docs/MODEL.md). tc: when the rebound would come back within t_c
// (or is slower than the round-off floor); off: only at the round-off floor (an ablation switch).
enum class Resting { Tc, Off };

struct Params {
  int n = 10;                       // number of rods N
  Law law = Law::Vdrc;              // restitution law
  double r_c = 0.92;                // CRC restitution (constant law), dimensionless, [0,1]
  double eps = 0.92;                // ε: restitution at and above v_c (the velocity-dependent laws), (0,1]
  double v_c = 0.0;                 // m/s; 0 means the default sqrt(g0 d) ≈ 0.313 m/s (a material constant)
  double gamma = 10.0;              // Γ = A0 ω² / g, dimensionless, > 0
  double g_scale = 1e-4;            // g = g_scale · g0
  double a0 = 1.0;                  // plate amplitude A0 in units of d
  double cycles = 5000;             // measurement length T, plate cycles
  double warmup = 30000;            // warm-up, collisions per particle
  int samples_per_cycle = 10;       // samples per plate cycle
  TcRule tc_rule = TcRule::Scaled;  // how t_c is chosen (tc_s() is the value in force)
  double tc = 0;                    // t_c in s when tc_rule is Fixed (set_tc() sets both)
  std::uint64_t seed = 1;           // RNG seed (initial state, law random)
  std::string r_pdf;                // CSV file with P(r) for law random
  std::vector<double> r_pdf_edges;  // alternatively, the PDF itself: bin edges (size k+1) ...
  std::vector<double> r_pdf_density;   // ... and densities (size k); filled from r_pdf when read
  std::string r_table;                 // CSV file with the rows v,r of a measured law (law table)
  std::vector<double> r_table_v;       // ... its speeds, m/s, strictly increasing ...
  std::vector<double> r_table_r;       // ... and restitutions in [0,1]; filled from r_table when read
  std::string r_table_hash;            // FNV-1a 64 of the file's bytes, hex (the JSON params)
  Contact contact = Contact::Lasting;  // contact model for TC-flagged collisions (see Contact)
  // Contact model lasting: the time, in units of t_c, that a rod's chain of collisions (each within t_c of
  // its previous one) must span before its flagged collisions are lasting contacts (docs/MODEL.md).
  double lasting_span = 8;
  int lasting_count = 32;  // ... or that holds this many collisions
  // ... and only while the column collides faster than this, per rod per plate cycle (pure TC below it):
  // above the dense N = 30 VDRC columns' bursts (<= ~2e5), below the hard regime's sustained 2-5e5.
  double lasting_rate = 3e5;
  double lasting_off_rate = 30;   // ... and disengages once the rate has fallen below this
  Resting resting = Resting::Tc;  // resting rule on the base (see Resting)
  bool fast_math = true;          // fast sin/cos and fifth root (false: libm; an ablation switch)
  bool validate = false;          // check invariants after every event
  int r_bins = 200;               // bins of the r PDFs over [0,1]
  int v_bins = 500;               // bins of the velocity PDF (0.04 A0 ω each over the automatic range)
  double v_range = 0.0;  // velocity PDF range ±v_range in m/s; 0 = automatic (10 A0 ω, v_pdf_range)
  std::uint64_t max_r_sequence = 20'000'000;  // cap on the stored r sequence (values)
  double max_wall_s = 0.0;                    // abort a run after this wall time, s (0 = no limit)

  // Derived quantities (pure functions of the above).
  double g() const { return g_scale * kG0; }           // m/s^2
  double a0_m() const { return a0 * kD; }              // m
  double omega() const;                                // rad/s
  double freq() const { return omega() / (2 * kPi); }  // Hz
  double period() const { return 1.0 / freq(); }       // s
  double vc() const;                                   // m/s
  double a0_gamma() const { return a0_m() * gamma; }   // A0 Γ = (A0 ω)²/g, m
  // The TC model's contact duration in force, s (0: no guard).
  double tc_s() const;
  // Fix t_c in seconds (0 turns the guard off).
  void set_tc(double seconds) {
    tc = seconds;
    tc_rule = seconds > 0 ? TcRule::Fixed : TcRule::Off;
  }

  // Every problem in words (empty when valid). Each message names the value and what is allowed.
  std::vector<std::string> validate_all() const;
};

}  // namespace microbed
