// Axes, ticks and number formatting: see scene.hpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "microbed/render/scene.hpp"

namespace microbed::render {

std::string superscript(long n) {
  static const char* digits[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string out;
  if (n < 0) out += "⁻";
  const std::string d = std::to_string(n < 0 ? -n : n);
  for (char c : d) out += digits[c - '0'];
  return out;
}

namespace {
std::string minus_fix(std::string s) {
  if (!s.empty() && s[0] == '-') s = "−" + s.substr(1);
  return s;
}
}  // namespace

std::string num_text(double x, int significant) {
  if (!std::isfinite(x)) return std::isnan(x) ? "—" : (x > 0 ? "∞" : "−∞");
  if (x == 0) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  std::string s = buf;
  if (s.find('e') != std::string::npos) return sci_text(x, significant);
  return minus_fix(s);
}

std::string sci_text(double x, int significant) {
  if (!std::isfinite(x)) return num_text(x);
  if (x == 0) return "0";
  const double ax = std::fabs(x);
  if (ax >= 1e-3 && ax < 1e4) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", significant, x);
    return minus_fix(buf);
  }
  int e = static_cast<int>(std::floor(std::log10(ax)));
  double m = x / std::pow(10.0, e);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::max(1, significant), m);
  std::string ms = buf;
  if (ms == "10" || ms == "-10") {  // rounding carried over
    ++e;
    ms = x < 0 ? "-1" : "1";
  }
  if (ms == "1") return "10" + superscript(e);
  if (ms == "-1") return "−10" + superscript(e);
  return minus_fix(ms) + "×10" + superscript(e);
}

double nice_ceil(double x) {
  if (!(x > 0) || !std::isfinite(x)) return 1;
  static const double steps[] = {1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10};
  const double e = std::floor(std::log10(x));
  const double p = std::pow(10.0, e);
  for (double s : steps)
    if (s * p >= x * (1 - 1e-12)) return s * p;
  return 10 * p;
}

Ticks linear_ticks(double lo, double hi, int target) {
  Ticks t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return t;
  const double raw = (hi - lo) / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * p;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  // Decimals needed to print multiples of step exactly.
  int dec = 0;
  while (dec < 10 && std::fabs(step * std::pow(10.0, dec) - std::round(step * std::pow(10.0, dec))) > 1e-6)
    ++dec;
  const double first = std::ceil(lo / step - 1e-9) * step;
  const bool sci = std::max(std::fabs(lo), std::fabs(hi)) >= 1e5 || (step < 1e-3);
  for (double v = first; v <= hi + step * 1e-9; v += step) {
    const double x = std::fabs(v) < step * 1e-9 ? 0.0 : v;
    t.major.push_back(x);
    char buf[64];
    if (sci) {
      t.labels.push_back(sci_text(x, 3));
    } else {
      std::snprintf(buf, sizeof buf, "%.*f", dec, x);
      t.labels.push_back(minus_fix(buf));
    }
  }
  const double minor = step / ((step / p == 2.0 || step / p == 2.5) ? 5 : 5);
  for (double v = std::ceil(lo / minor - 1e-9) * minor; v <= hi + minor * 1e-9; v += minor)
    t.minor.push_back(v);
  return t;
}

Ticks log_ticks(double lo, double hi) {
  Ticks t;
  if (!(lo > 0) || !(hi > lo)) return t;
  const int e0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  const int e1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  const int span = e1 - e0;
  const int every = span > 12 ? (span + 5) / 6 : 1;  // label every k-th decade on huge ranges
  for (int e = e0; e <= e1; ++e) {
    const double v = std::pow(10.0, e);
    if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9) && e % every == 0) {
      t.major.push_back(v);
      t.labels.push_back("10" + superscript(e));
    }
    if (span <= 12)
      for (int m = 2; m <= 9; ++m) {
        const double w = m * v;
        if (w >= lo && w <= hi) t.minor.push_back(w);
      }
  }
  if (t.major.size() < 3 && span <= 3) {  // two decades or less: label 1-2-5 values, all as plain numbers
    t.major.clear();
    t.labels.clear();
    for (int e = e0 - 1; e <= e1; ++e) {
      const double v = std::pow(10.0, e);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) {
        t.major.push_back(v);
        t.labels.push_back(num_text(v, 2));
      }
    }
    for (int e = e0 - 1; e <= e1; ++e)
      for (int m : {2, 5}) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo && v <= hi) {
          t.major.push_back(v);
          t.labels.push_back(num_text(v, 2));
        }
      }
    if (t.major.size() < 2) return linear_ticks(lo, hi, 4);
  }
  return t;
}

Ticks symlog_ticks(double lo, double hi) {
  Ticks t;
  if (!(hi > lo)) return t;
  if (lo <= 0 && hi >= 0) {
    t.major.push_back(0);
    t.labels.push_back("0");
  }
  for (int e = 0; e < 12; ++e) {
    const double v = std::pow(10.0, e);
    if (v > hi * (1 + 1e-9)) break;
    if (v >= lo) {
      t.major.push_back(v);
      t.labels.push_back(v < 1e4 ? num_text(v, 5) : "10" + superscript(e));
    }
    for (int m = 2; m <= 9; ++m)
      if (m * v >= lo && m * v <= hi) t.minor.push_back(m * v);
  }
  return t;
}

double Axis::coord(double v) const {
  switch (kind) {
    case Kind::Linear:
      return v;
    case Kind::Log:
      return std::log10(std::max(v, 1e-300));
    case Kind::Symlog:
      return std::log10(std::max(1.0 + v, 1e-3));
  }
  return v;
}

float Axis::map(double v) const {
  const double a = coord(lo), b = coord(hi);
  const double f = (coord(v) - a) / (b - a);
  return static_cast<float>(p0 + f * (p1 - p0));
}

Ticks Axis::ticks(int target) const {
  const double a = std::min(lo, hi), b = std::max(lo, hi);
  switch (kind) {
    case Kind::Linear:
      return linear_ticks(a, b, target);
    case Kind::Log:
      return log_ticks(a, b);
    case Kind::Symlog:
      return symlog_ticks(a, b);
  }
  return {};
}

}  // namespace microbed::render
