// The public entry points of render.hpp, the Renderer, and the PNG text chunks.
#include "microbed/render/render.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "microbed/render/scene.hpp"
#include "microbed/run.hpp"
#include "scene_internal.hpp"

namespace microbed::render {

Renderer::Renderer(int width, int height) : ctx_(width, height), canvas_(ctx_) {}

void Renderer::plot(const PlotSpec& spec, Image& out) {
  check_size(spec.width, spec.height, "plot size");
  const detail::Theme th = detail::light_theme();
  const float s = std::min(spec.width / 1200.f, spec.height / 800.f);
  const int fs = std::max(9, static_cast<int>(std::lround(17 * s)));
  canvas_.begin(spec.width, spec.height, th.bg, 4);
  detail::draw_plot(canvas_, spec, 8 * s, 8 * s, spec.width - 8 * s, spec.height - 8 * s, th, fs, s);
  canvas_.finish(out);
}

Renderer& thread_renderer() {
  // One per thread (an OSMesa context is current on one thread); destroyed at thread exit.
  thread_local std::unique_ptr<Renderer> r;
  if (!r) r = std::make_unique<Renderer>(640, 480);
  r->context().make_current();
  return *r;
}

std::map<std::string, std::string> param_chunks(const Params& p) {
  std::map<std::string, std::string> t;
  t["Software"] = std::string("microbed ") + MICROBED_VERSION;
  t["microbed.params"] = params_to_json(p).dump();
  char buf[256];
  std::snprintf(buf, sizeof buf, "N=%d law=%s gamma=%g g_scale=%g a0=%g d eps=%g r_c=%g tc=%g s seed=%llu",
                p.n, std::string(law_name(p.law)).c_str(), p.gamma, p.g_scale, p.a0, p.eps, p.r_c, p.tc_s(),
                static_cast<unsigned long long>(p.seed));
  t["Description"] = buf;
  return t;
}

TextChunks frame_chunks(const Snapshot& s, const FrameOptions& opt) {
  TextChunks t = param_chunks(s.params);
  t["Title"] = "microbed column frame";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", s.t_cycles);
  t["microbed.t_cycles"] = buf;
  if (s.samples > 0 && std::isfinite(s.lambda)) {
    std::snprintf(buf, sizeof buf, "%.9g", s.lambda);
    t["microbed.lambda"] = buf;
  }
  t["microbed.camera"] = opt.scale == FrameOptions::Scale::Follow   ? "follow"
                         : opt.scale == FrameOptions::Scale::Linear ? "linear"
                                                                    : "log";
  for (const auto& [k, v] : opt.text) t[k] = v;
  return t;
}

void write_column_png(const Snapshot& s, const std::string& path, const FrameOptions& opt) {
  check_size(opt.width, opt.height, "frame size");
  Image img;
  thread_renderer().column(s, opt, img);
  PngOptions po;
  po.compression = opt.png_compression;
  write_png(img, path, frame_chunks(s, opt), po);
}

void write_spacetime_png(const SpaceTime& st, const std::string& path, const SpaceTimeOptions& opt) {
  check_size(opt.width, opt.height, "space-time size");
  Image img;
  thread_renderer().spacetime(st, opt, img);
  TextChunks t = param_chunks(st.params);
  t["Title"] = "microbed space-time plot";
  if (!st.t_cycles.empty()) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.9g %.9g", st.t_cycles.front(), st.t_cycles.back());
    t["microbed.t_range_cycles"] = buf;
  }
  for (const auto& [k, v] : opt.text) t[k] = v;
  write_png(img, path, t, PngOptions{6, false});
}

void write_plot_png(const PlotSpec& spec, const std::string& path) {
  check_size(spec.width, spec.height, "plot size");
  Image img;
  thread_renderer().plot(spec, img);
  TextChunks t = spec.text;
  t.emplace("Software", std::string("microbed ") + MICROBED_VERSION);
  if (!spec.title.empty()) t.emplace("Title", spec.title);
  write_png(img, path, t, PngOptions{6, false});
}

}  // namespace microbed::render
