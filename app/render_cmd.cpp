// `microbed render frames|spacetime` and the headless main job.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/compare.hpp"
#include "microbed/engine.hpp"
#include "microbed/io.hpp"
#include "microbed/measure.hpp"
#include "microbed/render/frame_writer.hpp"
#include "microbed/render/render.hpp"
#include "microbed/render/scene.hpp"
#include "microbed/run.hpp"
#include "microbed/session.hpp"
#include "microbed/snapshot.hpp"
#include "microbed/stop_signals.hpp"
#include "microbed/suggest.hpp"

namespace microbed::render {

namespace fs = std::filesystem;

namespace {

using cli::UsageError;

FrameOptions::Scale parse_scale(const std::string& s) {
  if (s == "follow") return FrameOptions::Scale::Follow;
  if (s == "linear") return FrameOptions::Scale::Linear;
  if (s == "log") return FrameOptions::Scale::Log;
  throw UsageError("--scale '" + s + "': allowed: follow, linear, log");
}

// An output folder that exists (created if needed) and is writable; UsageError otherwise.
void usable_dir(const fs::path& dir, const char* option) {
  try {
    io::ensure_writable_dir(dir);
  } catch (const std::exception& e) {
    throw UsageError(std::string(option) + " '" + dir.string() + "': " + e.what());
  }
  // Root passes access(2) everywhere: prove it by creating a file.
  const fs::path probe = dir / (".microbed-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) throw UsageError(std::string(option) + " '" + dir.string() + "': folder is not writable");
  std::fclose(f);
  std::remove(probe.c_str());
}

// The folder of an output file must exist and be writable (we do not create it: a typo would
// silently make folders).
void usable_file(const fs::path& file, const char* option) {
  if (file.empty() || file.filename().empty())
    throw UsageError(std::string(option) + " '" + file.string() + "': need a file name, e.g. spacetime.png");
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw UsageError(std::string(option) + " '" + file.string() + "': folder '" + dir.string() +
                     "' does not exist");
  if (fs::is_directory(file, ec))
    throw UsageError(std::string(option) + " '" + file.string() + "': is a folder, need a file name");
  const fs::path probe = dir / (".microbed-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f)
    throw UsageError(std::string(option) + " '" + file.string() + "': folder '" + dir.string() +
                     "' is not writable");
  std::fclose(f);
  std::remove(probe.c_str());
}

// The columns after the protocol's warm-up, on their first whole cycle, measuring (Session does the
// protocol). Several columns (a comparison) warm up each by its own count, then the earlier ones run on
// to the latest one's time, so that every column starts measuring on the same whole cycle: one clock.
std::vector<std::unique_ptr<Session>> warmed_sessions(const std::vector<Params>& ps) {
  std::vector<std::unique_ptr<Session>> cols;
  double latest = 0;
  for (const Params& p : ps) {
    auto s = std::make_unique<Session>(p);
    while (!s->warm_up(std::numeric_limits<std::uint64_t>::max())) {
    }
    latest = std::max(latest, s->engine().time_cycles());
    cols.push_back(std::move(s));
  }
  if (cols.size() > 1)
    for (auto& s : cols) s->advance_to(latest);  // before begin_measurement: the engine alone
  for (auto& s : cols) s->begin_measurement();
  return cols;
}

// The columns to render: one, or one per law of `--compare` (labels empty for one).
struct Columns {
  std::vector<Params> params;
  std::vector<std::string> labels;
  bool compare() const { return !labels.empty(); }
};

Columns columns_of(const Params& p, const std::string& compare) {
  Columns c;
  if (compare.empty()) {
    c.params.push_back(p);
    return c;
  }
  std::vector<CompareEntry> laws;
  try {
    laws = parse_compare(compare, !p.r_pdf_density.empty(), /*allow_auto=*/false, !p.r_table_v.empty());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  c.params = compare_params(p, laws);
  for (const CompareEntry& e : laws) c.labels.push_back(e.name());
  return c;
}

struct FramesArgs {
  int frames = 60;
  double every = 0.1;
  std::string size = "1280x720", out = "microbed-frames", mp4, scale = "follow";
  int samples = 0, fps = 30;
};

// Default picture sizes: 1280x720 for one column, a 960-pixel-wide panel per law for a comparison.
std::string default_size(const Columns& c) {
  return c.compare() ? std::to_string(960 * c.labels.size()) + "x720" : std::string("1280x720");
}

// Render a frame sequence into `dir`; returns the manifest.
// --mp4: the frames piped to ffmpeg (H.264, yuv420p, padded to even sizes), which writes a temporary name
// beside the video; finish() renames it into place when ffmpeg succeeds and removes it otherwise.
class Mp4Pipe {
 public:
  Mp4Pipe(const std::string& mp4, int w, int h, int fps) : target_(mp4), w_(w), h_(h) {
    if (mp4.empty()) return;
    tmp_ = video_temp_name(target_);
    const std::string cmd =
        ffmpeg_mp4_command("-f rawvideo -pix_fmt rgb24 -s " + std::to_string(w) + "x" + std::to_string(h) +
                               " -framerate " + std::to_string(fps) + " -i -",
                           tmp_);
    pipe_.reset(popen(cmd.c_str(), "w"));
    if (!pipe_) throw UsageError("--mp4 " + mp4 + ": could not start ffmpeg");
  }
  // One frame, top row first (the image's rows are bottom first).
  void write(const Image& img) {
    if (!pipe_) return;
    for (int y = h_ - 1; y >= 0; --y)
      std::fwrite(&img.rgb[static_cast<std::size_t>(y) * w_ * 3], 1, static_cast<std::size_t>(w_) * 3,
                  pipe_.get());
  }
  // True when the video is in place.
  bool finish() {
    if (!pipe_) return false;
    const int rc = pclose(pipe_.release());
    std::error_code ec;
    if (rc == 0) fs::rename(tmp_, target_, ec);
    if (rc == 0 && !ec) return true;
    fs::remove(tmp_, ec);
    std::fprintf(stderr, "microbed render: ffmpeg failed (status %d); %s not made\n", rc, target_.c_str());
    return false;
  }

 private:
  fs::path target_, tmp_;
  int w_, h_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> pipe_{nullptr, &pclose};
};

// The follow camera's top (d): rises at once to keep every rod in view, comes down slowly (no jitter
// between frames). A comparison's panels share one camera: the highest column sets it.
double follow_top(const std::vector<Snapshot>& snaps, const FrameOptions& fo, int w, bool first,
                  double cam_top) {
  FrameOptions probe = fo;
  probe.view_top_d = 0;
  probe.width = w / static_cast<int>(snaps.size());
  double need = 0;
  for (const Snapshot& sn : snaps) need = std::max(need, column_view(sn, probe).y.hi);
  return first ? need : std::max(need, cam_top + 0.08 * (need - cam_top));
}

// A frame's manifest entry and its PNG text chunks (one column, or every column of a comparison).
nlohmann::json frame_entry(const Columns& cs, const std::vector<Snapshot>& snaps, const FrameOptions& fo,
                           const char* name, TextChunks& chunks) {
  const Snapshot& s = snaps.front();
  nlohmann::json fr = {{"file", name},
                       {"t_cycles", s.t_cycles},
                       {"time_s", s.time_s},
                       {"plate_z_m", s.plate_z},
                       {"top_d", fo.view_top_d}};
  if (!cs.compare()) {
    if (s.samples > 0 && std::isfinite(s.lambda)) fr["lambda"] = s.lambda;
    chunks = frame_chunks(s, fo);
    return fr;
  }
  nlohmann::json lam = nlohmann::json::object();
  for (std::size_t i = 0; i < snaps.size(); ++i)
    if (snaps[i].samples > 0 && std::isfinite(snaps[i].lambda)) lam[cs.labels[i]] = snaps[i].lambda;
  fr["lambda"] = lam;
  std::vector<Params> ps;
  for (const Snapshot& sn : snaps) ps.push_back(sn.params);
  chunks = compare_chunks(ps, cs.labels);
  chunks["Title"] = "microbed comparison frame";
  chunks["microbed.t_cycles"] = std::to_string(s.t_cycles);
  return fr;
}

// The sequence's manifest.json content.
nlohmann::json frames_manifest(const Columns& cs, const FramesArgs& a, int w, int h, nlohmann::json frames,
                               int written, double wall, bool video) {
  nlohmann::json man = {{"kind", "microbed frame sequence"},
                        {"frames", std::move(frames)},
                        {"count", written},
                        {"interrupted", written < a.frames},
                        {"every_cycles", a.every},
                        {"size", {w, h}},
                        {"camera", a.scale},
                        {"params", params_to_json(cs.params.front())},
                        {"wall_s", wall}};
  if (cs.compare()) {
    man["compare"] = cs.labels;
    nlohmann::json per = nlohmann::json::object();
    for (std::size_t i = 0; i < cs.labels.size(); ++i) per[cs.labels[i]] = params_to_json(cs.params[i]);
    man["params_by_law"] = per;
  }
  if (!a.mp4.empty()) man["mp4"] = video ? nlohmann::json(a.mp4) : nlohmann::json(nullptr);
  return man;
}

// `last` (if given) receives every column's snapshot at the last frame.
nlohmann::json render_frames(const Columns& cs, const FramesArgs& a, int w, int h, const fs::path& dir,
                             bool quiet, std::vector<Snapshot>* last = nullptr) {
  Mp4Pipe mp4(a.mp4, w, h, a.fps);
  const auto cols = warmed_sessions(cs.params);
  std::vector<Session*> ptrs;
  for (auto& c : cols) ptrs.push_back(c.get());
  LockStep lock(static_cast<int>(cols.size()));
  Renderer r(w, h);
  FrameOptions fo;
  fo.width = w;
  fo.height = h;
  fo.scale = parse_scale(a.scale);
  fo.samples = a.samples;
  FrameWriter writer(0, 8, PngOptions{1, true});
  nlohmann::json frames = nlohmann::json::array();
  double cam_top = 0;  // the follow camera's smoothed top (d)
  const auto wall0 = std::chrono::steady_clock::now();
  // SIGINT/SIGTERM: stop after the current frame, let the encoders finish their (atomic) writes, write
  // the manifest of what was written; the command then exits 128 + the signal. No temporary file is left.
  StopSignals::clear();
  const StopSignals stop_signals;
  int written = 0;
  for (int f = 0; f < a.frames; ++f) {
    if (StopSignals::caught() != 0) break;
    written = f + 1;
    const double t = cols.front()->measure_start() + f * a.every;
    lock.advance_to(ptrs, t);  // every column to the same t, each on its own thread
    std::vector<Snapshot> snaps;
    for (auto& c : cols) snaps.push_back(c->snapshot());
    if (fo.scale == FrameOptions::Scale::Follow)
      fo.view_top_d = cam_top = follow_top(snaps, fo, w, f == 0, cam_top);
    Image img;
    if (cs.compare())
      r.compare_columns(snaps, cs.labels, fo, img);
    else
      r.column(snaps.front(), fo, img);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", f);
    mp4.write(img);
    TextChunks chunks;
    frames.push_back(frame_entry(cs, snaps, fo, name, chunks));
    writer.submit(std::move(img), dir / name, std::move(chunks));
    if (last) *last = std::move(snaps);
    if (!quiet && (f + 1) % 10 == 0) std::fprintf(stderr, "render frames: %d/%d\n", f + 1, a.frames);
  }
  writer.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const bool video = mp4.finish();
  nlohmann::json man = frames_manifest(cs, a, w, h, std::move(frames), written, wall, video);
  io::write_atomic(dir / "manifest.json", man.dump(2) + "\n");
  if (const int sig = StopSignals::caught()) {
    std::fprintf(stderr,
                 "microbed render frames: interrupted after %d of %d frames; those frames and manifest.json "
                 "are complete\n",
                 written, a.frames);
    man["signal"] = sig;
  }
  return man;
}

// The space-time record of every column over the same window (lock-stepped).
std::vector<SpaceTime> record_spacetime(const std::vector<Params>& ps, double cycles, int per_cycle) {
  const auto cols = warmed_sessions(ps);
  std::vector<SpaceTime> sts(cols.size());
  for (std::size_t i = 0; i < cols.size(); ++i) sts[i].params = ps[i];
  const long total = std::max(2L, static_cast<long>(std::llround(cycles * per_cycle)) + 1);
  LockStep lock(static_cast<int>(cols.size()));
  lock.run([&](int i) {
    Session& col = *cols[static_cast<std::size_t>(i)];
    SpaceTime& st = sts[static_cast<std::size_t>(i)];
    std::vector<double> z, v;
    for (long k = 0; k < total; ++k) {
      const double t = col.measure_start() + static_cast<double>(k) / per_cycle;
      col.advance_to(t);
      col.engine().state(z, v);
      st.t_cycles.push_back(t);
      st.plate_z.push_back(col.engine().plate_z());
      st.z.push_back(z);
      st.v.push_back(v);
    }
  });
  return sts;
}

// The comparison's numbers at its end, as the dashboard's table gives them: each law's λ, Z̄ and τ_D f
// (with an error bar only where the run's correlation check trusts it) and the first law's over the
// second's.
void print_comparison(const std::vector<Snapshot>& s, const std::vector<std::string>& labels) {
  const auto cell = [](double v, double err, bool trusted) {
    if (!std::isfinite(v)) return std::string("n/a");
    char b[64];
    if (trusted && std::isfinite(err))
      std::snprintf(b, sizeof b, "%.4g ± %.2g", v, err);
    else
      std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  const auto ratio = [](double a, double b) {
    char t[32];
    std::snprintf(t, sizeof t, "%.3g", a / b);
    return std::isfinite(a / b) ? std::string(t) : std::string("n/a");
  };
  const auto pad = [](std::string t, std::size_t w) {  // to w terminal cells (UTF-8, Z̄'s macron combines)
    std::size_t cells = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if ((static_cast<unsigned char>(t[k]) & 0xC0) != 0x80 &&
          !(static_cast<unsigned char>(t[k]) == 0xCC && k + 1 < t.size() &&
            static_cast<unsigned char>(t[k + 1]) == 0x84))
        ++cells;
    return t + std::string(w > cells ? w - cells : 0, ' ');
  };
  bool all_trusted = true;
  std::printf("%s against %s, one column each, measured over %llu samples to t = %.1f cycles:\n",
              labels[0].c_str(), labels[1].c_str(), static_cast<unsigned long long>(s[0].samples),
              s[0].t_cycles);
  std::printf("  %s%s%s%s\n", pad("law", 7).c_str(), pad("λ", 17).c_str(), pad("Z̄", 17).c_str(), "τ_D f");
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool trusted = s[i].err_factor > 0 && s[i].err_factor < kErrorCorrelationWarn;
    all_trusted = all_trusted && trusted;
    std::printf("  %s%s%s%s\n", pad(labels[i], 7).c_str(),
                pad(cell(s[i].lambda, s[i].lambda_err, trusted), 17).c_str(),
                pad(cell(s[i].zbar, s[i].zbar_err, trusted), 17).c_str(),
                cell(s[i].tau_d_f, s[i].tau_d_f_err, true).c_str());
  }
  std::printf("  %s/%s: λ %s, Z̄ %s, τ_D f %s\n", labels[0].c_str(), labels[1].c_str(),
              ratio(s[0].lambda, s[1].lambda).c_str(), ratio(s[0].zbar, s[1].zbar).c_str(),
              ratio(s[0].tau_d_f, s[1].tau_d_f).c_str());
  if (!all_trusted)
    std::printf(
        "  (a short run: λ's and Z̄'s errors are not yet reliable; microbed run --law vdrc and --law crc "
        "measure them)\n");
}

// Errors of the renderer (size, folders, OSMesa, writes) are usage-level: exit status 2.
template <class F>
int render_guard(const char* cmd, F&& body) {
  return cli::guarded_main(cmd, [&]() -> int {
    try {
      return body();
    } catch (const ValidationError&) {
      throw;
    } catch (const UsageError&) {
      throw;
    } catch (const CLI::Error&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
  });
}

int frames_main(int argc, char** argv) {
  CLI::App app{"Column frames of a run as PNG files (frame_000000.png ...) plus manifest.json",
               "render frames"};
  cli::RunArgs ra;
  cli::add_run_options(app, ra);
  app.get_option("--cycles")->group("");  // refused below with what to use instead: not listed in --help
  FramesArgs a;
  app.add_option("--frames", a.frames, "number of frames (default 60)")->check(CLI::Range(1, 1000000));
  app.add_option("--every", a.every, "plate cycles between frames (default 0.1)")->check(CLI::PositiveNumber);
  app.add_option("--size", a.size, "frame size WxH in pixels (default 1280x720)");
  app.add_option("--out", a.out, "output folder, created if needed (default microbed-frames)");
  app.add_option("--mp4", a.mp4,
                 "also pipe the frames to ffmpeg to make this H.264 video (ffmpeg must be on PATH)")
      ->check(cli::non_empty("a file name, e.g. column.mp4"));
  app.add_option("--fps", a.fps, "frame rate of the video (default 30)")->check(CLI::Range(1, 240));
  app.add_option("--scale", a.scale,
                 "height axis: follow (camera follows the column), linear, log (default follow)");
  app.add_option("--msaa", a.samples, "multisample anti-aliasing: 0 or 4 (default 0)")
      ->check(cli::non_empty("0 or 4"));
  std::string compare;
  app.add_option("--compare", compare,
                 "side-by-side frames of 2-4 laws, e.g. " + compare_example() +
                     " (one panel per law, same seed, one clock)")
      ->type_name("LAWS");
  return render_guard("render frames", [&]() -> int {
    if (auto rc = cli::parse(app, argc, argv, "render frames")) return *rc;
    if (app.count("--compare") > 0 && compare.empty())
      throw UsageError("--compare '': give 2 to 4 laws, e.g. " + compare_example());
    const Params p = cli::resolve(ra);
    const Columns cs = columns_of(p, compare);
    if (app.count("--size") == 0) a.size = default_size(cs);
    int w = 0, h = 0;
    try {
      parse_size(a.size, w, h);
    } catch (const BadArgument& e) {
      throw UsageError(e.what());
    }
    parse_scale(a.scale);
    if (!std::isfinite(a.every) || a.every <= 0 || a.every > 1e6)
      throw UsageError("--every " + std::to_string(a.every) +
                       ": must be a number of plate cycles in (0, 1e6]");
    if (a.samples != 0 && a.samples != 4)
      throw UsageError("--msaa " + std::to_string(a.samples) + ": allowed: 0, 4");
    if (ra.given.count("cycles"))
      throw UsageError("--cycles has no meaning for render frames: use --frames N and --every CYCLES");
    if (w < 64 * static_cast<int>(cs.params.size()))
      throw UsageError("--size " + a.size + ": too narrow for " + std::to_string(cs.params.size()) +
                       " panels (at least 64 pixels each)");
    if (!a.mp4.empty()) {
      if (!have_ffmpeg())
        throw UsageError("--mp4 " + a.mp4 +
                         ": ffmpeg is not on PATH (apt-get install ffmpeg; scripts/setup installs it)");
      usable_file(a.mp4, "--mp4");
    }
    usable_dir(a.out, "--out");
    const auto man = render_frames(cs, a, w, h, a.out, false);
    if (man.contains("signal")) return 128 + man["signal"].get<int>();
    std::printf("wrote %d frames (%dx%d) and manifest.json to %s\n", a.frames, w, h,
                fs::path(a.out).string().c_str());
    if (man.contains("mp4") && man["mp4"].is_string())
      std::printf("wrote %s (%d frames, %dx%d, %d fps, H.264)\n", a.mp4.c_str(), a.frames, w, h, a.fps);
    return 0;
  });
}

int spacetime_main(int argc, char** argv) {
  CLI::App app{"A space-time plot of a run (every rod's height and the plate against time) as PNG",
               "render spacetime"};
  cli::RunArgs ra;
  cli::add_run_options(app, ra);  // note: its --cycles is read here as the plot's window K
  std::string size = "1280x720", out = "spacetime.png", colour = "rod";
  int per_cycle = 0;
  bool log = false;
  app.add_option("--size", size, "image size WxH in pixels (default 1280x720)");
  app.add_option("--out", out, "output PNG file (its folder must exist; default spacetime.png)");
  app.add_option("--per-cycle", per_cycle, "samples per plate cycle (default: enough for 2 per pixel, >= 50)")
      ->check(CLI::Range(2, 100000));
  app.add_option("--colour", colour, "rod (one colour per rod) or velocity (default rod)");
  app.add_flag("--log", log, "log height axis: log10(1 + (z + A0)/d)");
  std::string compare;
  app.add_option("--compare", compare,
                 "2-4 laws, e.g. " + compare_example() +
                     ": their space-time panels stacked on one time axis and one height scale")
      ->type_name("LAWS");
  return render_guard("render spacetime", [&]() -> int {
    if (auto rc = cli::parse(app, argc, argv, "render spacetime")) return *rc;
    if (app.count("--compare") > 0 && compare.empty())
      throw UsageError("--compare '': give 2 to 4 laws, e.g. " + compare_example());
    if (app.count("--size") == 0 && !compare.empty())
      size = "1280x" + std::to_string(360 * std::max<std::size_t>(
                                                2, std::count(compare.begin(), compare.end(), ',') + 1));
    int w = 0, h = 0;
    try {
      parse_size(size, w, h);
    } catch (const BadArgument& e) {
      throw UsageError(e.what());
    }
    if (colour != "rod" && colour != "velocity")
      throw UsageError("--colour '" + colour + "': allowed: rod, velocity");
    // --cycles K is the window of the plot here, not the measurement length of `run`.
    double k = 20;
    if (auto it = ra.given.find("cycles"); it != ra.given.end()) {
      Params tmp;
      cli::apply_option(tmp, "cycles", it->second);
      k = tmp.cycles;
      if (!(k > 0) || k > 1e6)
        throw UsageError("--cycles " + it->second + ": the window must be in (0, 1e6] cycles");
      ra.given.erase(it);
    }
    const Params p = cli::resolve(ra);
    const Columns cs = columns_of(p, compare);
    if (h < 64 * static_cast<int>(cs.params.size()))
      throw UsageError("--size " + size + ": too short for " + std::to_string(cs.params.size()) +
                       " panels (at least 64 pixels each)");
    usable_file(out, "--out");
    if (per_cycle == 0) per_cycle = std::clamp(static_cast<int>(std::ceil(2.0 * w / k)), 50, 2000);
    const double samples = k * per_cycle * static_cast<double>(cs.params.size());
    if (samples > 2e6)
      throw UsageError("--cycles x --per-cycle = " + std::to_string(static_cast<long long>(samples)) +
                       " samples (all laws): at most 2000000");
    const std::vector<SpaceTime> sts = record_spacetime(cs.params, k, per_cycle);
    SpaceTimeOptions so;
    so.width = w;
    so.height = h;
    so.colour_by_velocity = colour == "velocity";
    so.log_height = log;
    if (cs.compare())
      write_compare_spacetime_png(sts, cs.labels, out, so);
    else
      write_spacetime_png(sts.front(), out, so);
    std::string laws;
    for (const std::string& l : cs.labels) laws += (laws.empty() ? ", laws " : ",") + l;
    std::printf("wrote %s (%dx%d, %g cycles from t = %g, %d samples per cycle%s)\n", out.c_str(), w, h, k,
                sts.front().t_cycles.front(), per_cycle, laws.c_str());
    return 0;
  });
}

}  // namespace

int cli_main(int argc, char** argv) {
  const std::string sub = argc >= 2 ? argv[1] : "";
  if (sub == "frames") return frames_main(argc - 1, argv + 1);
  if (sub == "spacetime") return spacetime_main(argc - 1, argv + 1);
  if (sub == "--help" || sub == "-h" || sub == "help") {
    std::printf(
        "usage: microbed render frames    [run options] --frames N --every CYCLES --size WxH --out DIR "
        "[--mp4 FILE]\n"
        "                                 [--compare LAWS]\n"
        "       microbed render spacetime [run options] --cycles K --size WxH --out FILE.png [--compare "
        "LAWS]\n"
        "Headless OSMesa rendering to PNG (see docs/RENDER.md); microbed render SUBCOMMAND --help for "
        "options.\n");
    return 0;
  }
  if (sub.empty())
    std::fputs(
        "microbed render: missing subcommand; allowed: frames, spacetime (see microbed render --help)\n",
        stderr);
  else
    std::fprintf(stderr,
                 "microbed render: unknown subcommand '%s'%s; allowed: frames, spacetime (see microbed "
                 "render --help)\n",
                 sub.c_str(), did_you_mean(sub, {"frames", "spacetime"}).c_str());
  return 2;
}

int headless_main_job() {
  return cli::guarded_main("(headless)", [&]() -> int {
    const char* env = std::getenv("MICROBED_OUT");
    const fs::path dir = env && *env ? fs::path(env) : fs::path("microbed-out");
    Params p = scenario::paper_default();
    // The paper's case, shortened so the whole job takes seconds: warm-up 3000 collisions per rod
    // (instead of 30000) and a 4-cycle frame sequence.
    p.warmup = 3000;
    std::vector<Snapshot> last;  // the comparison's columns at its last frame
    try {
      usable_dir(dir / "frames", "output folder (MICROBED_OUT)");
      std::printf(
          "microbed: no terminal, so the headless export of the paper's default case (N = %d, %s, Γ = %g, "
          "g = %g g0)\n",
          p.n, std::string(law_name(p.law)).c_str(), p.gamma, p.g_scale);
      std::fflush(stdout);
      FramesArgs a;
      a.frames = 40;
      a.every = 0.1;
      const Columns one = columns_of(p, "");
      if (const auto man = render_frames(one, a, 1280, 720, dir / "frames", true); man.contains("signal"))
        return 128 + man["signal"].get<int>();
      const SpaceTime st = record_spacetime(one.params, 20, 100).front();
      SpaceTimeOptions so;
      write_spacetime_png(st, (dir / "spacetime.png").string(), so);
      so.colour_by_velocity = true;
      write_spacetime_png(st, (dir / "spacetime-velocity.png").string(), so);
      // The paper's result: VDRC against CRC in the same column at 10⁻⁴ g, Γ = 10.
      usable_dir(dir / "compare" / "frames", "output folder (MICROBED_OUT)");
      const Columns both =
          columns_of(p, std::string(law_name(Law::Vdrc)) + "," + std::string(law_name(Law::Crc)));
      if (const auto man = render_frames(both, a, 1920, 720, dir / "compare" / "frames", true, &last);
          man.contains("signal"))
        return 128 + man["signal"].get<int>();
      SpaceTimeOptions sc;
      sc.height = 720;
      write_compare_spacetime_png(record_spacetime(both.params, 20, 100), both.labels,
                                  (dir / "compare" / "spacetime.png").string(), sc);
    } catch (const ValidationError&) {
      throw;
    } catch (const UsageError&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    std::printf(
        "wrote %s/frames/frame_000000.png … frame_000039.png (+ manifest.json), %s/spacetime.png and "
        "%s/spacetime-velocity.png;\nthe comparison VDRC | CRC: %s/compare/frames/ and "
        "%s/compare/spacetime.png\n"
        "(set MICROBED_OUT to choose the folder; microbed render --help for more)\n",
        dir.string().c_str(), dir.string().c_str(), dir.string().c_str(), dir.string().c_str(),
        dir.string().c_str());
    if (last.size() == 2)
      print_comparison(last, {std::string(law_name(Law::Vdrc)), std::string(law_name(Law::Crc))});
    return 0;
  });
}

}  // namespace microbed::render
