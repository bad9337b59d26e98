#include "microbed/render/colormap.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "microbed/render/assets.hpp"

namespace microbed::render {

Colormap::Colormap(std::string name, std::string_view text) : name_(std::move(name)) {
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line)) {
    if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    float r, g, b;
    if (!(ls >> r)) continue;
    if (!(ls >> g >> b) || r < 0 || r > 1 || g < 0 || g > 1 || b < 0 || b > 1)
      throw std::runtime_error("colour map " + name_ + ": bad row '" + line + "'");
    c_.push_back({r, g, b, 1});
  }
  if (c_.size() < 2) throw std::runtime_error("colour map " + name_ + ": fewer than two colours");
}

Rgba Colormap::at(double t) const {
  if (std::isnan(t)) t = 0.5;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  const double x = t * static_cast<double>(c_.size() - 1);
  const auto i = static_cast<std::size_t>(x);
  if (i + 1 >= c_.size()) return c_.back();
  const float f = static_cast<float>(x - static_cast<double>(i));
  const Rgba& a = c_[i];
  const Rgba& b = c_[i + 1];
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f, 1};
}

const Colormap& Colormap::coolwarm() {
  static const Colormap m("coolwarm", embedded_asset("colormaps/coolwarm.txt"));
  return m;
}
const Colormap& Colormap::viridis() {
  static const Colormap m("viridis", embedded_asset("colormaps/viridis.txt"));
  return m;
}

const Colormap& Colormap::tab10() {
  static const Colormap m("tab10", embedded_asset("colormaps/tab10.txt"));
  return m;
}

}  // namespace microbed::render
