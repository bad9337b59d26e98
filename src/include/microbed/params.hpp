#pragma once
// Run parameters: one plain "def" struct with defaults (the paper's default case) and one validate()
// that returns every problem in words. The CLI, presets, the TUI, the renderer and the tests all build
// this same struct. Units are in the names' doc comments. See ../shared/docs/PHYSICS.md §1–§2.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace microbed {

inline constexpr double kD = 0.01;   // rod length (diameter) d, m
inline constexpr double kG0 = 9.8;   // standard gravity g0, m/s^2
inline constexpr double kPi = 3.14159265358979323846;

enum class Law { Crc, Vdrc, Bizon, McNamaraFalcon, Random };
std::string_view law_name(Law law);
std::optional<Law> parse_law(std::string_view s);
// What a collision flagged by the TC guard (within t_c of the last one) does.
//  merge:   lasting contact: free bodies merge into a rigid cluster, a body on the pushing base rests on it
//  elastic: the pure TC model of Luding & McNamara (r = 1)
enum class Contact { Merge, Elastic };
inline constexpr Law kAllLaws[] = {Law::Crc, Law::Vdrc, Law::Bizon, Law::McNamaraFalcon, Law::Random};

struct Params {
  int n = 10;                    // number of rods N
  Law law = Law::Vdrc;           // restitution law
  double r_c = 0.92;             // CRC restitution (law crc), dimensionless, [0,1]
  double eps = 0.92;             // ε: restitution at and above v_c (vdrc, bizon, mcnamara-falcon), (0,1]
  double v_c = 0.0;              // m/s; 0 means the default sqrt(g0 d) ≈ 0.313 m/s (a material constant)
  double gamma = 10.0;           // Γ = A0 ω² / g, dimensionless, > 0
  double g_scale = 1e-4;         // g = g_scale · g0
  double a0 = 1.0;               // plate amplitude A0 in units of d
  double cycles = 5000;          // measurement length T, plate cycles
  double warmup = 30000;         // warm-up, collisions per particle
  int samples_per_cycle = 10;    // samples per plate cycle
  double tc = 1e-5;              // TC-model contact duration t_c, s (>= 0; 0 disables the guard)
  std::uint64_t seed = 1;        // RNG seed (initial state, law random)
  std::string r_pdf;             // CSV file with P(r) for law random
  std::vector<double> r_pdf_edges;    // alternatively, the PDF itself: bin edges (size k+1) ...
  std::vector<double> r_pdf_density;  // ... and densities (size k); filled from r_pdf when read
  Contact contact = Contact::Merge;  // contact model for TC-flagged collisions (see Contact)
  bool validate = false;         // check invariants after every event
  int r_bins = 200;              // bins of the r PDFs over [0,1]
  int v_bins = 500;              // bins of the velocity PDF (0.04 A0 ω each over the automatic range)
  double v_range = 0.0;          // velocity PDF range ±v_range in m/s; 0 = automatic (10 A0 ω, v_pdf_range)
  std::uint64_t max_r_sequence = 20'000'000;  // cap on the stored r sequence (values)
  double max_wall_s = 0.0;       // abort a run after this wall time, s (0 = no limit)

  // Derived quantities (pure functions of the above).
  double g() const { return g_scale * kG0; }                  // m/s^2
  double a0_m() const { return a0 * kD; }                      // m
  double omega() const;                                         // rad/s
  double freq() const { return omega() / (2 * kPi); }          // Hz
  double period() const { return 1.0 / freq(); }               // s
  double vc() const;                                            // m/s
  double a0_gamma() const { return a0_m() * gamma; }           // A0 Γ = (A0 ω)²/g, m

  // Every problem in words (empty when valid). Each message names the value and what is allowed.
  std::vector<std::string> validate_all() const;
};

}  // namespace microbed
