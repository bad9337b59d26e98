#include "microbed/tui/record.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "microbed/io.hpp"
#include "microbed/run.hpp"
#ifdef MICROBED_TUI_HAVE_RENDER
#include "microbed/render/render.hpp"
#endif

namespace microbed::tui {

namespace fs = std::filesystem;

std::string next_recording_name(const std::string& dir) {
  int best = 0;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      if (n.size() >= 7 && n.rfind("rec-", 0) == 0 &&
          std::all_of(n.begin() + 4, n.end(), [](char c) { return c >= '0' && c <= '9'; }))
        best = std::max(best, std::stoi(n.substr(4)));
    }
  char buf[32];
  std::snprintf(buf, sizeof buf, "rec-%03d", best + 1);
  return buf;
}

#ifdef MICROBED_TUI_HAVE_RENDER

namespace {

constexpr std::size_t kQueue = 4;  // frames in flight (each a few snapshots)
constexpr int kFps = 30;

class PngSink : public FrameSink {
 public:
  explicit PngSink(std::string out) : out_(std::move(out)) {}
  ~PngSink() override {
    {
      std::lock_guard lk(mu_);
      ending_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  std::string begin(double every_cycles) override {
    if (worker_.joinable()) {
      std::unique_lock lk(mu_);
      if (!finished_)
        throw std::runtime_error("the previous recording is still being finished; try again in a moment");
      lk.unlock();
      worker_.join();
    }
    const std::string name = next_recording_name(out_);
    dir_ = fs::path(out_) / name;
    io::ensure_writable_dir(dir_);
    name_ = name;
    every_ = every_cycles;
    written_ = 0;
    error_.clear();
    ending_ = finished_ = false;
    q_.clear();
    worker_ = std::thread([this] { work(); });
    return dir_.string();
  }

  bool push(RecordFrame&& f) override {
    {
      std::lock_guard lk(mu_);
      if (q_.size() >= kQueue || ending_) return false;
      q_.push_back(std::move(f));
    }
    cv_.notify_all();
    return true;
  }

  std::string end() override {
    {
      std::lock_guard lk(mu_);
      ending_ = true;
    }
    cv_.notify_all();
    return "recording stopped: " + dir_.string() + " gets manifest.json" +
           (render::have_ffmpeg() ? " and " + name_ + ".mp4" : std::string(" (no ffmpeg on PATH: no mp4)"));
  }

  std::uint64_t written() const override { return written_.load(); }
  std::string error() const override {
    std::lock_guard lk(mu_);
    return error_;
  }

 private:
  void work() {
    nlohmann::json frames = nlohmann::json::array();
    std::vector<std::string> labels;
    nlohmann::json params;
    for (;;) {
      RecordFrame f;
      {
        std::unique_lock lk(mu_);
        cv_.wait(lk, [&] { return ending_ || !q_.empty(); });
        if (q_.empty()) break;  // ending and nothing left
        f = std::move(q_.front());
        q_.pop_front();
      }
      try {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(f.index));
        const fs::path path = dir_ / name;
        render::FrameOptions fo;
        nlohmann::json fr = {
            {"file", name}, {"t_cycles", f.snaps.front().t_cycles}, {"time_s", f.snaps.front().time_s}};
        if (f.labels.empty()) {
          render::write_column_png(f.snaps.front(), path.string(), fo);
          if (f.snaps.front().samples > 0 && std::isfinite(f.snaps.front().lambda))
            fr["lambda"] = f.snaps.front().lambda;
        } else {
          fo.width = 960 * static_cast<int>(f.snaps.size());
          render::write_compare_png(f.snaps, f.labels, path.string(), fo);
          nlohmann::json lam = nlohmann::json::object();
          for (std::size_t i = 0; i < f.snaps.size(); ++i)
            if (f.snaps[i].samples > 0 && std::isfinite(f.snaps[i].lambda))
              lam[f.labels[i]] = f.snaps[i].lambda;
          fr["lambda"] = lam;
        }
        labels = f.labels;
        params = nlohmann::json::object();
        for (std::size_t i = 0; i < f.snaps.size(); ++i)
          params[f.labels.empty() ? std::string("column") : f.labels[i]] = params_to_json(f.snaps[i].params);
        frames.push_back(fr);
        ++written_;
      } catch (const std::exception& ex) {
        std::lock_guard lk(mu_);
        error_ = ex.what();
        ending_ = true;
        q_.clear();
        break;
      }
    }
    // manifest.json and the video.
    nlohmann::json man = {{"kind", "microbed dashboard recording"},
                          {"frames", frames},
                          {"count", frames.size()},
                          {"every_cycles", every_},
                          {"params", params},
                          {"fps", kFps}};
    if (!labels.empty()) man["compare"] = labels;
    if (!frames.empty() && render::have_ffmpeg()) {
      const std::string err = render::mp4_from_frames(dir_, kFps, dir_ / (name_ + ".mp4"));
      man["mp4"] = err.empty() ? nlohmann::json(name_ + ".mp4") : nlohmann::json(nullptr);
      if (!err.empty()) man["mp4_error"] = err;
    } else {
      man["mp4"] = nullptr;
    }
    try {
      io::write_atomic(dir_ / "manifest.json", man.dump(2) + "\n");
    } catch (const std::exception& ex) {
      std::lock_guard lk(mu_);
      if (error_.empty()) error_ = ex.what();
    }
    std::lock_guard lk(mu_);
    finished_ = true;
  }

  std::string out_, name_;
  fs::path dir_;
  double every_ = 0.1;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<RecordFrame> q_;
  bool ending_ = false, finished_ = true;
  std::atomic<std::uint64_t> written_{0};
  std::string error_;
  std::thread worker_;
};

}  // namespace

std::unique_ptr<FrameSink> make_png_sink(const std::string& out_dir) {
  return std::make_unique<PngSink>(out_dir);
}

#else

std::unique_ptr<FrameSink> make_png_sink(const std::string&) {
  return nullptr;
}

#endif

}  // namespace microbed::tui
