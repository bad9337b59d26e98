#include "microbed/options.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "microbed/engine.hpp"
#include "microbed/law_table.hpp"

namespace microbed::cli {

namespace fs = std::filesystem;

namespace {

double parse_double(std::string_view name, const std::string& s) {
  const char* b = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(b, &end);
  if (s.empty() || end == b || *end != '\0')
    throw UsageError(fmt::format("--{} '{}': not a number", name, s));
  if (!std::isfinite(x) || errno == ERANGE)
    throw UsageError(fmt::format("--{} '{}': must be a finite number", name, s));
  return x;
}

long long parse_int(std::string_view name, const std::string& s, long long lo, long long hi) {
  long long x = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec == std::errc::invalid_argument || ptr != s.data() + s.size())
    throw UsageError(fmt::format("--{} '{}': not an integer", name, s));
  if (ec == std::errc::result_out_of_range || x < lo || x > hi)
    throw UsageError(fmt::format("--{} {}: must be an integer in {}..{}", name, s, lo, hi));
  return x;
}

// A number as one would type it: integers without a decimal point, others in the shortest %g form.
// Very small and very large numbers as m·10^e ("1e-4"), when that reads back as the same number.
std::string number_text(double x) {
  const double a = std::fabs(x);
  if (a != 0 && (a < 1e-3 || a >= 1e6)) {
    const int e = static_cast<int>(std::floor(std::log10(a)));
    const std::string m = fmt::format("{:g}", x / std::pow(10.0, e));
    const std::string t = m + "e" + std::to_string(e);
    if (std::strtod(t.c_str(), nullptr) == x) return t;
  }
  if (x == std::floor(x) && a < 1e15) return fmt::format("{:.0f}", x);
  return fmt::format("{:g}", x);
}

// The setters, shows and JSON values of plain fields, one template each.
template <double Params::*M>
void set_real(Params& p, std::string_view n, const std::string& v) {
  p.*M = parse_double(n, v);
}
template <int Params::*M, long long Lo, long long Hi>
void set_int(Params& p, std::string_view n, const std::string& v) {
  p.*M = static_cast<int>(parse_int(n, v, Lo, Hi));
}
template <double Params::*M>
std::string show_real(const Params& p) {
  return number_text(p.*M);
}
template <int Params::*M>
std::string show_int(const Params& p) {
  return std::to_string(p.*M);
}
template <auto M>
nlohmann::json json_of(const Params& p) {
  return p.*M;
}
// The lasting model's thresholds are in the JSON params only when that model is in force.
template <auto M>
nlohmann::json lasting_json(const Params& p) {
  return p.contact == Contact::Lasting ? nlohmann::json(p.*M) : nlohmann::json();
}
constexpr long long kIntMax = 1'000'000'000LL;

void set_law(Params& p, std::string_view, const std::string& v) {
  const auto l = parse_law(v);
  if (!l) throw UsageError(fmt::format("--law '{}': allowed: {}{}", v, law_names(), law_suggestion(v)));
  p.law = *l;
}
void set_contact(Params& p, std::string_view, const std::string& v) {
  const auto c = parse_contact(v);
  if (!c) throw UsageError(fmt::format("--contact '{}': allowed: lasting, merge, elastic", v));
  p.contact = *c;
}
void set_resting(Params& p, std::string_view, const std::string& v) {
  if (v == "tc")
    p.resting = Resting::Tc;
  else if (v == "off")
    p.resting = Resting::Off;
  else
    throw UsageError(fmt::format("--resting '{}': allowed: tc, off", v));
}
void set_fast_math(Params& p, std::string_view, const std::string& v) {
  if (v == "on" || v == "true" || v == "1")
    p.fast_math = true;
  else if (v == "off" || v == "false" || v == "0")
    p.fast_math = false;
  else
    throw UsageError(fmt::format("--fast-math '{}': allowed: on, off", v));
}
void set_tc(Params& p, std::string_view n, const std::string& v) {
  if (v == "scaled") {
    p.tc_rule = TcRule::Scaled;
    p.tc = 0;
    return;
  }
  const double x = parse_double(n, v);
  if (x < 0 || x > 1)
    throw UsageError(fmt::format("--tc {}: t_c must be in [0, 1] s (0 turns the guard off)", v));
  p.set_tc(x);
}
std::string show_tc(const Params& p) {
  return p.tc_rule == TcRule::Scaled ? "scaled" : number_text(p.tc);
}
void set_seed(Params& p, std::string_view, const std::string& v) {
  if (!v.empty() && v[0] == '-') throw UsageError(fmt::format("--seed {}: must be an integer >= 0", v));
  std::uint64_t x = 0;
  const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec != std::errc() || ptr != v.data() + v.size())
    throw UsageError(fmt::format("--seed '{}': must be an integer in 0..18446744073709551615", v));
  p.seed = x;
}
void set_r_pdf(Params& p, std::string_view, const std::string& v) {
  if (v.empty()) throw UsageError("--r-pdf '': needs a file name");
  p.r_pdf = v;
  p.r_pdf_edges.clear();
  p.r_pdf_density.clear();
}
void set_r_table(Params& p, std::string_view, const std::string& v) {
  if (v.empty()) throw UsageError("--r-table '': needs a file name");
  p.r_table = v;
  p.r_table_v.clear();
  p.r_table_r.clear();
  p.r_table_hash.clear();
}
// --help's text of --law: every law of the law table with its description and what it needs.
std::string law_help() {
  std::string s = "restitution law:";
  for (const LawEntry& e : law_table()) {
    s += fmt::format(" {} ({}{}{}),", e.name, e.description, e.needs.empty() ? "" : "; needs ", e.needs);
  }
  s.pop_back();
  return s;
}
const std::string kLawHelp = law_help();

void set_validate(Params& p, std::string_view, const std::string& v) {
  if (v == "true" || v == "1")
    p.validate = true;
  else if (v == "false" || v == "0")
    p.validate = false;
  else
    throw UsageError(fmt::format("validate '{}': must be true or false", v));
}

using K = OptionKind;
// Every run option, in the order of --help. axis_rank is the sweep grid's order (seed varies fastest).
const RunOption kRunOptions[] = {
    {"n", "INT", "number of rods N", K::Integer, 1, true, set_int<&Params::n, -kIntMax, kIntMax>,
     show_int<&Params::n>, json_of<&Params::n>},
    {"law", "LAW", kLawHelp, K::Choice, 0, true, set_law,
     [](const Params& p) { return std::string(law_name(p.law)); },
     [](const Params& p) { return nlohmann::json(std::string(law_name(p.law))); }},
    {"r", "R", "constant restitution r_c (the constant law), in [0,1]", K::Real, 3, true,
     set_real<&Params::r_c>, show_real<&Params::r_c>, json_of<&Params::r_c>},
    {"eps", "EPS", "ε, restitution at and above v_c, in (0,1]", K::Real, 4, false, set_real<&Params::eps>,
     show_real<&Params::eps>, json_of<&Params::eps>},
    {"vc", "M/S", "v_c, material velocity scale in m/s; 0 = sqrt(g0 d) = 0.313 m/s (independent of g)",
     K::Real, 5, false, set_real<&Params::v_c>, show_real<&Params::v_c>,
     [](const Params& p) { return nlohmann::json(p.vc()); }},
    {"gamma", "GAMMA", "Γ = A0 ω² / g, dimensionless", K::Real, 18, true, set_real<&Params::gamma>,
     show_real<&Params::gamma>, json_of<&Params::gamma>},
    {"g-scale", "G", "g / g0 with g0 = 9.8 m/s²", K::Real, 2, true, set_real<&Params::g_scale>,
     show_real<&Params::g_scale>, json_of<&Params::g_scale>},
    {"a0", "D", "plate amplitude A0 in units of d = 0.01 m (0 = still plate)", K::Real, 6, false,
     set_real<&Params::a0>, show_real<&Params::a0>, json_of<&Params::a0>},
    {"cycles", "CYCLES", "measurement length T in plate cycles", K::Real, 12, false,
     set_real<&Params::cycles>, show_real<&Params::cycles>, json_of<&Params::cycles>},
    {"warmup", "COLL", "warm-up in collisions per rod", K::Real, 13, false, set_real<&Params::warmup>,
     show_real<&Params::warmup>, json_of<&Params::warmup>},
    {"samples-per-cycle", "INT", "samples per plate cycle", K::Integer, 14, false,
     set_int<&Params::samples_per_cycle, -kIntMax, kIntMax>, show_int<&Params::samples_per_cycle>,
     json_of<&Params::samples_per_cycle>},
    {"tc", "S",
     "TC-model contact duration t_c in s, fixed; 0 disables the guard; scaled = in the column's time unit, "
     "1e-5 s · sqrt(1e-4 g0 / g): 1e-5 s at 1e-4 g, 1e-7 s at g",
     K::Real, 7, false, set_tc, show_tc, [](const Params& p) { return nlohmann::json(p.tc_s()); }},
    {"contact", "MODEL",
     "contact model for TC-flagged collisions: lasting (elastic as pure TC; a lasting contact, a chain of "
     "flagged "
     "collisions spanning --lasting-span t_c, merges or rests), merge (every flagged collision merges or "
     "rests), "
     "elastic (pure TC)",
     K::Choice, -1, false, set_contact, [](const Params& p) { return std::string(contact_name(p.contact)); },
     [](const Params& p) { return nlohmann::json(std::string(contact_name(p.contact))); }},
    {"lasting-span", "K",
     "contact model lasting: a rod's chain of collisions, each within t_c of the previous, is a lasting "
     "contact "
     "once it spans K t_c",
     K::Real, 8, false, set_real<&Params::lasting_span>, show_real<&Params::lasting_span>,
     lasting_json<&Params::lasting_span>},
    {"lasting-rate", "R",
     "contact model lasting: engaged only while the column collides more than R times per rod per plate "
     "cycle "
     "(pure TC below; a window closes as soon as it holds R collisions per rod)",
     K::Real, 10, false, set_real<&Params::lasting_rate>, show_real<&Params::lasting_rate>,
     lasting_json<&Params::lasting_rate>},
    {"lasting-off-rate", "R",
     "contact model lasting: disengaged again once the rate falls below R collisions per rod per cycle",
     K::Real, 11, false, set_real<&Params::lasting_off_rate>, show_real<&Params::lasting_off_rate>,
     lasting_json<&Params::lasting_off_rate>},
    {"lasting-count", "INT", "contact model lasting: ... or once it holds INT collisions (256 = never)",
     K::Integer, 9, false, set_int<&Params::lasting_count, 1, 256>, show_int<&Params::lasting_count>,
     lasting_json<&Params::lasting_count>},
    {"resting", "RULE",
     "resting rule on the plate: tc (a landing whose rebound would return within t_c rests) or off (only "
     "zero-speed landings rest)",
     K::Choice, -1, false, set_resting,
     [](const Params& p) { return std::string(p.resting == Resting::Tc ? "tc" : "off"); },
     [](const Params& p) { return nlohmann::json(p.resting == Resting::Tc ? "tc" : "off"); }},
    {"fast-math", "on|off",
     "fast sin/cos of the plate and fifth root of the laws; off = libm (an ablation switch)", K::Choice, -1,
     false, set_fast_math, [](const Params& p) { return std::string(p.fast_math ? "on" : "off"); },
     json_of<&Params::fast_math>},
    {"seed", "INT", "random seed: initial state and law random", K::Integer, 19, true, set_seed,
     [](const Params& p) { return std::to_string(p.seed); }, json_of<&Params::seed>},
    {"r-pdf", "FILE", "CSV PDF of r for law random (columns r_lo,r_hi,density or r,density)", K::Text, -1,
     false, set_r_pdf, [](const Params& p) { return p.r_pdf.empty() ? std::string("none") : p.r_pdf; },
     [](const Params& p) { return p.r_pdf.empty() ? nlohmann::json() : nlohmann::json(p.r_pdf); }},
    {"r-table", "FILE",
     "CSV of a measured r(v) for law table: header v,r; v in m/s strictly increasing, r in [0,1], >= 2 rows",
     K::Text, -1, false, set_r_table,
     [](const Params& p) { return p.r_table.empty() ? std::string("none") : p.r_table; },
     [](const Params& p) { return p.r_table.empty() ? nlohmann::json() : nlohmann::json(p.r_table); }},
    {"r-bins", "INT", "bins of the PDFs of r over [0,1]", K::Integer, 15, false,
     set_int<&Params::r_bins, 1, 1'000'000>, show_int<&Params::r_bins>, json_of<&Params::r_bins>},
    {"v-bins", "INT",
     "bins of the PDF of v (0.04 A0ω each over the automatic range by default; the automatic range grows "
     "only "
     "for a multiple of 4)",
     K::Integer, 16, false, set_int<&Params::v_bins, 1, 1'000'000>, show_int<&Params::v_bins>,
     json_of<&Params::v_bins>},
    {"v-range", "M/S",
     "PDF of v over ±v-range m/s, fixed; 0 = automatic: ±10 A0ω (±10 sqrt(g d) if A0 = 0), doubled as often "
     "as "
     "the velocities need",
     K::Real, 17, false, set_real<&Params::v_range>, show_real<&Params::v_range>, json_of<&Params::v_range>},
    {"validate", "", "check every invariant after every event (slow)", K::Flag, -1, false, set_validate,
     [](const Params& p) { return std::string(p.validate ? "true" : "false"); }, json_of<&Params::validate>},
};

std::string node_text(const toml::node& node, const std::string& file, const std::string& key) {
  if (auto v = node.as_integer()) return std::to_string(v->get());
  if (auto v = node.as_floating_point()) return fmt::format("{}", v->get());
  if (auto v = node.as_string()) return v->get();
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  throw UsageError(fmt::format("{}: key '{}' must be a number, a string or a boolean", file, key));
}

}  // namespace

std::span<const RunOption> run_options() {
  return kRunOptions;
}

const RunOption* find_run_option(std::string_view name) {
  for (const auto& o : kRunOptions)
    if (o.name == name) return &o;
  return nullptr;
}

std::string json_key(std::string_view name) {
  std::string k(name);
  for (auto& ch : k)
    if (ch == '-') ch = '_';
  return k;
}

std::string help_text(const RunOption& o) {
  if (o.kind == OptionKind::Flag) return std::string(o.help);
  return fmt::format("{} (default {})", o.help, o.show(Params{}));
}

void apply_option(Params& p, const std::string& name, const std::string& value) {
  const RunOption* o = find_run_option(name);
  if (!o) throw UsageError(fmt::format("unknown option '{}'", name));
  o->set(p, o->name, value);
}

void apply_toml_file(Params& p, const std::string& path) {
  if (!fs::is_regular_file(path)) throw UsageError(fmt::format("--config {}: no such file", path));
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw UsageError(fmt::format("{}:{}:{}: malformed TOML: {}", path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  const fs::path base = fs::path(path).parent_path();
  for (const auto& [k, node] : tbl) {
    std::string key(k.str());
    for (auto& ch : key)
      if (ch == '_') ch = '-';
    if (key == "description" || key == "name") continue;
    if (!find_run_option(key))
      throw UsageError(fmt::format(
          "{}: unknown key '{}' (keys are the run options, e.g. gamma, g-scale, law)", path, key));
    std::string val = node_text(node, path, key);
    if (key == "r-pdf" && fs::path(val).is_relative()) val = (base / val).string();
    try {
      apply_option(p, key, val);
    } catch (const UsageError& e) {
      throw UsageError(fmt::format("{}: {}", path, e.what()));
    }
  }
}

namespace {
// Prove `dir` writable by creating a file in it (root passes access(2) almost everywhere). "" when it is.
std::string probe_writable(const fs::path& dir) {
  const fs::path probe = dir / (".microbed-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) return std::string("folder is not writable: ") + std::strerror(errno);
  std::fclose(f);
  std::error_code ec;
  fs::remove(probe, ec);
  return {};
}
}  // namespace

void usable_out_dir(const std::string& option, const std::string& dir, bool keep) {
  if (dir.empty()) throw UsageError(fmt::format("{} '': needs a folder name", option));
  const fs::path d(dir);
  // The folders that do not exist yet, innermost first, so that what this call makes can be undone.
  std::vector<fs::path> made;
  std::error_code ec;
  for (fs::path p = d; !p.empty();) {
    if (!p.has_filename()) {  // "a/b/": the same folder as "a/b"
      if (p == p.root_path()) break;
      p = p.parent_path();
      continue;
    }
    if (fs::exists(fs::symlink_status(p, ec))) break;
    made.push_back(p);
    p = p.parent_path();
  }
  std::string why;
  fs::create_directories(d, ec);
  if (ec)
    why = "cannot create folder: " + ec.message();
  else if (!fs::is_directory(d, ec))
    why = "not a folder";
  else
    why = probe_writable(d);
  if (!why.empty() || !keep)
    for (const auto& p : made) fs::remove(p, ec);  // only empty folders, innermost first
  if (!why.empty()) throw UsageError(fmt::format("{} '{}': {}", option, dir, why));
}

void usable_out_file(const std::string& option, const std::string& file) {
  const fs::path f(file);
  if (file.empty() || !f.has_filename())
    throw UsageError(fmt::format("{} '{}': needs a file name", option, file));
  const fs::path dir = f.has_parent_path() ? f.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::is_directory(f, ec))
    throw UsageError(fmt::format("{} '{}': is a folder; needs a file name", option, file));
  if (!fs::is_directory(dir, ec))
    throw UsageError(fmt::format("{} '{}': folder '{}' does not exist", option, file, dir.string()));
  if (const std::string why = probe_writable(dir); !why.empty())
    throw UsageError(fmt::format("{} '{}': {}", option, file, why));
}

std::string assets_dir() {
  if (const char* e = std::getenv("MICROBED_ASSETS"); e && *e) return e;
  if (fs::is_directory(MICROBED_ASSETS_DIR)) return MICROBED_ASSETS_DIR;
  return "assets";
}

std::string preset_path(const std::string& name) {
  const fs::path dir = fs::path(assets_dir()) / "presets";
  const fs::path f = dir / (name + ".toml");
  if (fs::is_regular_file(f)) return f.string();
  std::string known;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".toml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
  throw UsageError(
      fmt::format("--preset '{}': unknown; known presets: {}", name, known.empty() ? "(none)" : known));
}

void load_r_pdf(Params& p) {
  if (p.r_pdf.empty() || !p.r_pdf_density.empty()) return;
  std::error_code ec;
  if (!fs::is_regular_file(p.r_pdf, ec))
    throw UsageError(
        fmt::format("--r-pdf {}: not a regular file (a CSV of r_lo,r_hi,density or r,density)", p.r_pdf));
  if (fs::file_size(p.r_pdf, ec) > (64u << 20))
    throw UsageError(
        fmt::format("--r-pdf {}: larger than 64 MiB; a PDF of r has a few thousand bins at most", p.r_pdf));
  std::ifstream in(p.r_pdf);
  if (!in) throw UsageError(fmt::format("--r-pdf {}: cannot read the file", p.r_pdf));
  std::string line;
  std::vector<std::vector<double>> rows;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    int text_cells = 0, cells = 0;
    while (std::getline(ss, cell, ',')) {
      ++cells;
      const char* b = cell.c_str();
      char* end = nullptr;
      const double x = std::strtod(b, &end);
      if (end == b) {  // no number at all: a header cell (allowed on the first data line only)
        ++text_cells;
        continue;
      }
      while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
      if (*end != '\0')
        throw UsageError(fmt::format("--r-pdf {}:{}: '{}' is not a number", p.r_pdf, lineno, cell));
      row.push_back(x);
    }
    if (text_cells > 0) {
      if (rows.empty() && text_cells == cells) continue;  // the header line
      throw UsageError(fmt::format("--r-pdf {}:{}: not a number in '{}'", p.r_pdf, lineno, line));
    }
    for (double x : row)
      if (!std::isfinite(x))
        throw UsageError(fmt::format("--r-pdf {}:{}: non-finite value", p.r_pdf, lineno));
    rows.push_back(row);
  }
  if (rows.empty()) throw UsageError(fmt::format("--r-pdf {}: no data rows", p.r_pdf));
  const size_t cols = rows[0].size();
  for (const auto& r : rows)
    if (r.size() != cols)
      throw UsageError(fmt::format("--r-pdf {}: rows have different numbers of columns", p.r_pdf));
  std::vector<double> edges, dens;
  if (cols >= 3) {  // r_lo, r_hi, density
    for (size_t i = 0; i < rows.size(); ++i) {
      if (i > 0 && std::fabs(rows[i][0] - rows[i - 1][1]) > 1e-12)
        throw UsageError(fmt::format(
            "--r-pdf {}: bins must be contiguous (r_lo of a row = r_hi of the previous)", p.r_pdf));
      if (i == 0) edges.push_back(rows[i][0]);
      edges.push_back(rows[i][1]);
      dens.push_back(rows[i][2]);
    }
  } else if (cols == 2) {  // r (bin centre, uniform spacing), density
    if (rows.size() < 2)
      throw UsageError(fmt::format("--r-pdf {}: need at least two rows of r,density", p.r_pdf));
    const double h = rows[1][0] - rows[0][0];
    if (!(h > 0)) throw UsageError(fmt::format("--r-pdf {}: r must increase", p.r_pdf));
    for (size_t i = 0; i < rows.size(); ++i) {
      if (i > 0 && std::fabs(rows[i][0] - rows[i - 1][0] - h) > 1e-9 * std::max(1.0, h) + 1e-12)
        throw UsageError(
            fmt::format("--r-pdf {}: r must be uniformly spaced in the r,density form", p.r_pdf));
      edges.push_back(rows[i][0] - 0.5 * h);
      dens.push_back(rows[i][1]);
    }
    edges.push_back(rows.back()[0] + 0.5 * h);
    if (edges.front() < 0 && edges.front() > -1e-9) edges.front() = 0;
    if (edges.back() > 1 && edges.back() < 1 + 1e-9) edges.back() = 1;
  } else {
    throw UsageError(fmt::format("--r-pdf {}: need columns r_lo,r_hi,density or r,density", p.r_pdf));
  }
  p.r_pdf_edges = edges;
  p.r_pdf_density = dens;
}

static std::string content_hash(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  return fmt::format("{:016x}", h);
}

void load_r_table(Params& p) {
  if (p.r_table.empty() || !p.r_table_v.empty()) return;
  const std::string& f = p.r_table;
  std::error_code ec;
  if (!fs::is_regular_file(f, ec)) throw UsageError(fmt::format("--r-table {}: not a readable file", f));
  if (fs::file_size(f, ec) > (64u << 20))
    throw UsageError(
        fmt::format("--r-table {}: larger than 64 MiB; a table of r(v) has a few thousand rows", f));
  std::ifstream in(f, std::ios::binary);
  std::stringstream all;
  if (!in || !(all << in.rdbuf())) throw UsageError(fmt::format("--r-table {}: cannot read the file", f));
  const std::string bytes = all.str();
  const auto trim = [](std::string t) {
    while (!t.empty() && (t.back() == '\r' || t.back() == ' ' || t.back() == '\t')) t.pop_back();
    std::size_t b = 0;
    while (b < t.size() && (t[b] == ' ' || t[b] == '\t')) ++b;
    return t.substr(b);
  };
  std::stringstream ss(bytes);
  std::string line;
  std::vector<double> vs, rs;
  int lineno = 0;
  bool header = false;
  while (std::getline(ss, line)) {
    ++lineno;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      std::string h;
      for (char c : line)
        if (c != ' ' && c != '\t') h += c;
      if (h != "v,r")
        throw UsageError(
            fmt::format("--r-table {}: line {}: '{}' is not the header v,r (a first line v,r, "
                        "then rows of speed in m/s, restitution)",
                        f, lineno, line));
      header = true;
      continue;
    }
    const std::size_t row = vs.size() + 1;
    const auto where = fmt::format("--r-table {}: row {} (line {})", f, row, lineno);
    const std::size_t comma = line.find(',');
    if (comma == std::string::npos || line.find(',', comma + 1) != std::string::npos)
      throw UsageError(fmt::format("{}: '{}' is not two values v,r", where, line));
    double x[2];
    const std::string cell[2] = {trim(line.substr(0, comma)), trim(line.substr(comma + 1))};
    for (int k = 0; k < 2; ++k) {
      const char* b = cell[k].c_str();
      char* end = nullptr;
      x[k] = std::strtod(b, &end);
      if (cell[k].empty() || end == b || *end != '\0')
        throw UsageError(fmt::format("{}: {} '{}' is not a number", where, k == 0 ? "v" : "r", cell[k]));
      if (!std::isfinite(x[k]))
        throw UsageError(
            fmt::format("{}: {} = {} is not a finite number", where, k == 0 ? "v" : "r", cell[k]));
    }
    if (x[0] < 0) throw UsageError(fmt::format("{}: v = {}: a speed must be >= 0 m/s", where, cell[0]));
    if (!vs.empty() && !(x[0] > vs.back()))
      throw UsageError(fmt::format("{}: v = {} is not above the previous row's {}: v must increase strictly",
                                   where, cell[0], number_text(vs.back())));
    if (x[1] < 0 || x[1] > 1) throw UsageError(fmt::format("{}: r = {} is outside [0, 1]", where, cell[1]));
    vs.push_back(x[0]);
    rs.push_back(x[1]);
  }
  if (!header) throw UsageError(fmt::format("--r-table {}: empty: no header v,r and no rows", f));
  if (vs.size() < 2)
    throw UsageError(fmt::format("--r-table {}: {} row{}; a table of r(v) needs at least two rows v,r", f,
                                 vs.size(), vs.size() == 1 ? "" : "s"));
  p.r_table_v = std::move(vs);
  p.r_table_r = std::move(rs);
  p.r_table_hash = content_hash(bytes);
}

void load_law_data(Params& p) {
  if (p.law == Law::Random) load_r_pdf(p);
  load_r_table(p);  // whenever given: a sweep's law axis or a comparison may name law table
}

Params resolve(const RunArgs& args) {
  Params p;
  if (args.preset_given && args.preset.empty()) throw UsageError("--preset '': needs a preset name");
  if (args.config_given && args.config.empty()) throw UsageError("--config '': needs a file name");
  if (!args.preset.empty()) apply_toml_file(p, preset_path(args.preset));
  if (!args.config.empty()) apply_toml_file(p, args.config);
  for (const auto& [k, v] : args.given) apply_option(p, k, v);
  if (args.validate) p.validate = true;
  load_law_data(p);
  const auto errs = p.validate_all();
  if (!errs.empty()) throw UsageError(errs.front());
  return p;
}

}  // namespace microbed::cli
