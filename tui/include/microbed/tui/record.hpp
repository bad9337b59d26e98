#pragma once
// Recording a frame sequence from the dashboard (key R). The simulation thread takes the frames at exact
// simulated times (every SimOptions::record_every cycles) and hands them to a FrameSink; the sink draws
// and writes them on its own thread, so neither the dashboard nor the engine waits for the renderer
// (when the sink is full the engine waits at the next frame time; keys are still applied).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "microbed/snapshot.hpp"

namespace microbed::tui {

struct RecordFrame {
  std::uint64_t index = 0;          // 0, 1, 2, ... within the recording
  std::vector<Snapshot> snaps;      // one per column (law), all at the same t
  std::vector<std::string> labels;  // the laws (empty for a single column)
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // A new recording; returns its folder (e.g. OUT/rec-003). Throws std::runtime_error when it cannot.
  virtual std::string begin(double every_cycles) = 0;
  // Queue one frame; false when the queue is full (try again later), nothing taken.
  virtual bool push(RecordFrame&& f) = 0;
  // The recording ends: the sink finishes its queue, writes manifest.json and (ffmpeg present) the mp4
  // in the background. Returns a one-line description for the message line.
  virtual std::string end() = 0;
  // Frames written so far in the current (or last) recording; the last error ("" if none).
  virtual std::uint64_t written() const = 0;
  virtual std::string error() const = 0;
};

// The next free rec-NNN folder name under `dir` (rec-001 when there is none): NNN one past the highest.
std::string next_recording_name(const std::string& dir);

// The PNG sink: frames through the OSMesa renderer into OUT/rec-NNN/frame_000000.png ..., then
// manifest.json and rec-NNN.mp4 (H.264, when ffmpeg is on PATH). Null in a build without the renderer.
std::unique_ptr<FrameSink> make_png_sink(const std::string& out_dir);

}  // namespace microbed::tui
