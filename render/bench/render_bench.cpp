// Benchmark: column frames of 1280x720 (or --size WxH) drawn with OSMesa and written as PNG, end to end
// (draw, read-out, encode, atomic write), encoding in parallel with drawing. Prints frames/s.
//   microbed_render_bench [--frames N] [--size WxH] [--out DIR] [--threads T] [--samples S] [--level L]
#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "microbed/engine.hpp"
#include "microbed/render/context.hpp"
#include "microbed/render/frame_writer.hpp"
#include "microbed/render/scene.hpp"

using namespace microbed;
using namespace microbed::render;

namespace {
// A synthetic column: N rods flying over the plate, deterministic.
Snapshot synthetic(int frame) {
  Snapshot s;
  s.params = scenario::paper_default();
  const double t = frame * 0.05;
  s.t_cycles = t;
  s.time_s = t * s.params.period();
  const double w = 2 * kPi * t;
  s.plate_z = s.params.a0_m() * std::sin(w);
  s.plate_v = s.params.a0_m() * s.params.omega() * std::cos(w);
  double z = s.plate_z + kD / 2;
  for (int i = 0; i < s.params.n; ++i) {
    z += kD + kD * 4 * (1 + std::sin(0.7 * i + 0.9 * t)) * (i % 3 == 0 ? 1.5 : 0.5);
    s.z.push_back(z);
    s.v.push_back(0.01 * std::sin(1.3 * i + 2.1 * t));
  }
  s.samples = 100 + frame;
  s.lambda = 3.2;
  s.lambda_err = 0.1;
  s.zbar = 1.1;
  s.zbar_err = 0.05;
  s.collisions = 12345 + 100ull * frame;
  s.v_hist = Histogram(-0.03, 0.03, 100);
  s.r_hist = Histogram(0.9, 1.0, 100);
  for (int b = 0; b < 100; ++b) {
    s.v_hist.counts[b] = std::exp(-std::pow((b - 50) / 15.0, 2)) * 1000;
    s.r_hist.counts[b] = std::exp(-std::pow((b - 70) / 12.0, 2)) * 1000;
  }
  s.v_hist.total = s.r_hist.total = 100000;
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 120, w = 1280, h = 720, samples = 0, level = 1;
  unsigned threads = 0;
  std::string out = (std::filesystem::temp_directory_path() / "microbed-render-bench").string();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    try {
      if (a == "--frames")
        frames = std::stoi(v);
      else if (a == "--size")
        parse_size(v, w, h);
      else if (a == "--out")
        out = v;
      else if (a == "--threads")
        threads = static_cast<unsigned>(std::stoi(v));
      else if (a == "--samples")
        samples = std::stoi(v);
      else if (a == "--level")
        level = std::stoi(v);
      else {
        std::fprintf(stderr, "microbed_render_bench: unknown option %s\n", a.c_str());
        return 2;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "microbed_render_bench: %s\n", e.what());
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  try {
    Renderer r(w, h);
    FrameOptions fo;
    fo.width = w;
    fo.height = h;
    fo.samples = samples;
    PngOptions po;
    po.compression = level;
    FrameWriter writer(threads, 8, po);
    Image img;
    r.column(synthetic(0), fo, img);  // warm-up: shader JIT, glyph atlas
    {
      // Thread CPU time of the pieces, on this thread (independent of other load on the machine).
      auto tcpu = [] {
        timespec ts{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return ts.tv_sec + 1e-9 * ts.tv_nsec;
      };
      const Snapshot s0 = synthetic(1);
      const int k = 10;
      double a = tcpu();
      for (int i = 0; i < k; ++i) r.column(s0, fo, img);
      const double draw_cpu = (tcpu() - a) / k;
      a = tcpu();
      std::size_t sz = 0;
      for (int i = 0; i < k; ++i) sz = encode_png(img, frame_chunks(s0, fo), PngOptions{level, true}).size();
      const double enc_cpu = (tcpu() - a) / k;
      std::printf(
          "pieces (CPU of the calling thread): draw+read-out %.1f ms (llvmpipe's own threads not counted), "
          "PNG encode %.1f ms (%zu kB)\n",
          1e3 * draw_cpu, 1e3 * enc_cpu, sz / 1024);
    }
    using clk = std::chrono::steady_clock;
    double draw_s = 0;
    std::size_t bytes = 0;
    auto cpu_s = [] {
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    };
    const double cpu0 = cpu_s();
    const auto t0 = clk::now();
    for (int f = 0; f < frames; ++f) {
      const Snapshot s = synthetic(f);
      const auto a = clk::now();
      r.column(s, fo, img);
      draw_s += std::chrono::duration<double>(clk::now() - a).count();
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06d.png", f);
      bytes += img.rgb.size();
      writer.submit(std::move(img), std::filesystem::path(out) / name, frame_chunks(s, fo));
      img = Image{};
    }
    writer.finish();
    const double total = std::chrono::duration<double>(clk::now() - t0).count();
    const double cpu = cpu_s() - cpu0;
    std::uintmax_t png_bytes = 0;
    for (int f = 0; f < frames; ++f) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06d.png", f);
      png_bytes += std::filesystem::file_size(std::filesystem::path(out) / name);
    }
    std::printf("render bench: %d frames %dx%d (MSAA %d, zlib %d), %s on %s\n", frames, w, h, samples, level,
                r.context().version().c_str(), r.context().renderer().c_str());
    std::printf(
        "  end to end %.2f frames/s (%.3f s); drawing+read-out %.1f ms/frame; PNG %.0f kB/frame; out %s\n",
        frames / total, total, 1e3 * draw_s / frames, png_bytes / 1024.0 / frames, out.c_str());
    std::printf(
        "  CPU %.1f ms/frame (all threads): %.0f frames per CPU-second (at most %.0f frames/s on 2 free "
        "cores)\n",
        1e3 * cpu / frames, frames / cpu, 2 * frames / cpu);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "microbed_render_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
