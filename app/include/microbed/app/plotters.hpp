#pragma once
// The plotters of `microbed figures` and `microbed map` for an executable built with the renderer: the
// study's plot and heat-map descriptions drawn by render/. Part of the executable, not of the core (the
// core does not depend on render); main.cpp passes render_plotters() to the commands.
#include "microbed/map.hpp"
#include "microbed/render/heatmap.hpp"
#include "microbed/render/render.hpp"
#include "microbed/sweep.hpp"

namespace microbed::study {

// The title and the axes, common to a plot and a heat map.
template <class Desc, class Spec>
void copy_axes(const Desc& d, Spec& s) {
  s.title = d.title;
  s.xlabel = d.xlabel;
  s.ylabel = d.ylabel;
  s.logx = d.logx;
  s.logy = d.logy;
}

inline render::PlotSpec to_plot_spec(const PlotDesc& d) {
  render::PlotSpec s;
  copy_axes(d, s);
  s.text = d.text;
  for (const auto& in : d.series) {
    render::Series o;
    o.name = in.name;
    o.x = in.x;
    o.y = in.y;
    o.yerr = in.yerr;
    o.style = in.style == "line"      ? render::Series::Style::Line
              : in.style == "markers" ? render::Series::Style::Markers
              : in.style == "steps"   ? render::Series::Style::Steps
                                      : render::Series::Style::LineMarkers;
    s.series.push_back(std::move(o));
  }
  return s;
}

inline render::HeatmapSpec to_heatmap_spec(const HeatmapDesc& d) {
  render::HeatmapSpec s;
  copy_axes(d, s);
  s.zlabel = d.zlabel;
  s.x = d.x;
  s.y = d.y;
  for (const auto& p : d.panels) s.panels.push_back({p.title, p.z, p.flagged});
  s.flag_label = d.flag_label;
  s.scale = d.scale == HeatmapDesc::Scale::Diverging     ? render::HeatmapSpec::Scale::Diverging
            : d.scale == HeatmapDesc::Scale::Categorical ? render::HeatmapSpec::Scale::Categorical
                                                         : render::HeatmapSpec::Scale::Sequential;
  s.log_z = d.log_z;
  s.centre = d.centre;
  s.contours = d.contours;
  s.categories = d.categories;
  s.text = d.text;
  return s;
}

inline Plotters render_plotters() {
  Plotters p;
  p.plot = [](const PlotDesc& d, const std::string& png) { render::write_plot_png(to_plot_spec(d), png); };
  p.heatmap = [](const HeatmapDesc& d, const std::string& png) {
    render::write_heatmap_png(to_heatmap_spec(d), png);
  };
  return p;
}

}  // namespace microbed::study
