// The paper's comparison in pictures: a panel per law side by side (column frames) or stacked (space-time).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "microbed/law_table.hpp"
#include "microbed/render/scene.hpp"
#include "microbed/run.hpp"
#include "scene_internal.hpp"

namespace microbed::render {

std::uint32_t law_rgb(Law law) {
  return law_entry(law).rgb;
}

std::vector<int> split_extent(int total, int k) {
  if (k <= 0) throw std::invalid_argument("split_extent: need at least one panel");
  std::vector<int> out(static_cast<std::size_t>(k), total / k);
  out.back() += total - (total / k) * k;
  return out;
}

namespace {
const std::uint8_t* row_of(const Image& im, int y) {
  const int row = im.bottom_up ? im.height - 1 - y : y;
  return &im.rgb[static_cast<std::size_t>(row) * static_cast<std::size_t>(im.width) * 3];
}
}  // namespace

Image hstack(const std::vector<Image>& parts) {
  if (parts.empty()) throw std::invalid_argument("hstack: no images");
  Image out;
  out.height = parts.front().height;
  for (const Image& p : parts) {
    if (p.height != out.height) throw std::invalid_argument("hstack: images of different heights");
    out.width += p.width;
  }
  out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
  for (int y = 0; y < out.height; ++y) {
    std::uint8_t* dst = &out.rgb[static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) * 3];
    for (const Image& p : parts) {
      std::memcpy(dst, row_of(p, y), static_cast<std::size_t>(p.width) * 3);
      dst += static_cast<std::size_t>(p.width) * 3;
    }
  }
  return out;
}

Image vstack(const std::vector<Image>& parts) {
  if (parts.empty()) throw std::invalid_argument("vstack: no images");
  Image out;
  out.width = parts.front().width;
  for (const Image& p : parts) {
    if (p.width != out.width) throw std::invalid_argument("vstack: images of different widths");
    out.height += p.height;
  }
  out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
  std::uint8_t* dst = out.rgb.data();
  for (const Image& p : parts)
    for (int y = 0; y < p.height; ++y) {
      std::memcpy(dst, row_of(p, y), static_cast<std::size_t>(p.width) * 3);
      dst += static_cast<std::size_t>(p.width) * 3;
    }
  return out;
}

TextChunks compare_chunks(const std::vector<Params>& params, const std::vector<std::string>& labels) {
  if (params.empty() || params.size() != labels.size())
    throw std::invalid_argument("comparison: one label per law needed");
  TextChunks t = param_chunks(params.front());
  std::string names;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i) names += ',';
    names += labels[i];
    t["microbed.params." + labels[i]] = params_to_json(params[i]).dump();
  }
  t["microbed.compare"] = names;
  t["Description"] = "comparison of the laws " + names + "; " + t["Description"];
  t.erase("microbed.params");  // one per law instead
  return t;
}

void Renderer::compare_columns(const std::vector<Snapshot>& snaps, const std::vector<std::string>& labels,
                               const FrameOptions& opt, Image& out) {
  if (snaps.empty() || snaps.size() != labels.size())
    throw std::invalid_argument("comparison frame: one label per law needed");
  check_size(opt.width, opt.height, "frame size");
  const std::vector<int> widths = split_extent(opt.width, static_cast<int>(snaps.size()));
  std::vector<Image> parts(snaps.size());
  for (std::size_t i = 0; i < snaps.size(); ++i) {
    FrameOptions o = opt;
    o.width = widths[i];
    o.label = labels[i];
    o.label_rgb = law_rgb(snaps[i].params.law);
    column(snaps[i], o, parts[i]);
  }
  out = hstack(parts);
}

void Renderer::compare_spacetime(const std::vector<SpaceTime>& st, const std::vector<std::string>& labels,
                                 const SpaceTimeOptions& opt, Image& out) {
  if (st.empty() || st.size() != labels.size())
    throw std::invalid_argument("comparison space-time: one label per law needed");
  check_size(opt.width, opt.height, "space-time size");
  // One height scale for every panel: the top the highest of them would choose alone.
  double zmax = 1;
  for (const SpaceTime& s : st)
    for (const auto& row : s.z)
      for (double z : row)
        if (std::isfinite(z)) zmax = std::max(zmax, z / kD);
  const double a0_d = st.front().params.a0_m() / kD;
  const double lo = opt.log_height ? -0.5 : -a0_d - 1.0;
  const double top = opt.log_height ? nice_ceil(zmax + a0_d + 1.0) : lo + nice_ceil(zmax + 1.5 - lo);
  const std::vector<int> heights = split_extent(opt.height, static_cast<int>(st.size()));
  std::vector<Image> parts(st.size());
  for (std::size_t i = 0; i < st.size(); ++i) {
    SpaceTimeOptions o = opt;
    o.height = heights[i];
    o.label = labels[i];
    o.label_rgb = law_rgb(st[i].params.law);
    o.z_top_d = top;
    spacetime(st[i], o, parts[i]);
  }
  out = vstack(parts);
}

FrameOptions shared_height(const std::vector<Snapshot>& snaps, const FrameOptions& opt) {
  FrameOptions o = opt;
  if (o.view_top_d > 0 || snaps.empty()) return o;
  FrameOptions probe = opt;
  probe.width = std::max(1, opt.width / static_cast<int>(snaps.size()));
  for (const Snapshot& s : snaps) o.view_top_d = std::max(o.view_top_d, column_view(s, probe).y.hi);
  return o;
}

void write_compare_png(const std::vector<Snapshot>& snaps, const std::vector<std::string>& labels,
                       const std::string& path, const FrameOptions& opt) {
  Image img;
  thread_renderer().compare_columns(snaps, labels, shared_height(snaps, opt), img);
  std::vector<Params> ps;
  for (const Snapshot& s : snaps) ps.push_back(s.params);
  TextChunks t = compare_chunks(ps, labels);
  t["Title"] = "microbed comparison frame";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", snaps.front().t_cycles);
  t["microbed.t_cycles"] = buf;
  for (std::size_t i = 0; i < snaps.size(); ++i)
    if (snaps[i].samples > 0 && std::isfinite(snaps[i].lambda)) {
      std::snprintf(buf, sizeof buf, "%.9g", snaps[i].lambda);
      t["microbed.lambda." + labels[i]] = buf;
    }
  for (const auto& [k, v] : opt.text) t[k] = v;
  PngOptions po;
  po.compression = opt.png_compression;
  write_png(img, path, t, po);
}

void write_compare_spacetime_png(const std::vector<SpaceTime>& st, const std::vector<std::string>& labels,
                                 const std::string& path, const SpaceTimeOptions& opt) {
  Image img;
  thread_renderer().compare_spacetime(st, labels, opt, img);
  std::vector<Params> ps;
  for (const SpaceTime& s : st) ps.push_back(s.params);
  TextChunks t = compare_chunks(ps, labels);
  t["Title"] = "microbed comparison space-time plot";
  if (!st.front().t_cycles.empty()) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.9g %.9g", st.front().t_cycles.front(), st.front().t_cycles.back());
    t["microbed.t_range_cycles"] = buf;
  }
  for (const auto& [k, v] : opt.text) t[k] = v;
  write_png(img, path, t, PngOptions{6, false});
}

}  // namespace microbed::render
