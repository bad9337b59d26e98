#pragma once
// Colour maps from assets/colormaps (256 sRGB entries, linear interpolation between entries).
#include <string>
#include <string_view>
#include <vector>

#include "microbed/render/canvas.hpp"

namespace microbed::render {

class Colormap {
 public:
  // Parses "r g b" rows (values in [0,1]; '#' starts a comment); throws std::runtime_error.
  Colormap(std::string name, std::string_view text);
  // The colour at t in [0,1] (clamped; NaN -> 0.5).
  Rgba at(double t) const;
  const std::string& name() const { return name_; }
  int size() const { return static_cast<int>(c_.size()); }

  // The embedded maps (parsed once, immutable).
  static const Colormap& coolwarm();  // diverging: velocity
  static const Colormap& viridis();   // sequential: rod index
  static const Colormap& tab10();     // qualitative: series of line plots (use entry())
  // Entry i (wrapping), without interpolation.
  Rgba entry(int i) const { return c_[static_cast<std::size_t>(i) % c_.size()]; }

 private:
  std::string name_;
  std::vector<Rgba> c_;
};

// The velocity colour scale of frames and space-time plots: v in [-vmax, vmax] -> coolwarm.
inline Rgba velocity_colour(double v, double vmax) {
  return Colormap::coolwarm().at(0.5 + 0.5 * v / vmax);
}

}  // namespace microbed::render
