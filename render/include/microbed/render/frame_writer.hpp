#pragma once
// Writes frame sequences fast: drawing happens on the caller's thread (which owns the GL context),
// PNG encoding and the atomic file writes on a small pool of worker threads, so the two overlap.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "microbed/render/image.hpp"

namespace microbed::render {

class FrameWriter {
 public:
  // threads = 0: hardware concurrency (at least 1). max_queue bounds the memory held in flight.
  explicit FrameWriter(unsigned threads = 0, std::size_t max_queue = 8, PngOptions png = {});
  ~FrameWriter();  // waits for every queued frame (errors are swallowed here: call finish())
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Queue an image (moved in) for encoding to `path`; blocks while the queue is full. Rethrows the
  // first error a worker met.
  void submit(Image&& img, std::filesystem::path path, TextChunks text);
  // Wait for everything queued; rethrows the first error.
  void finish();
  std::size_t written() const;

 private:
  struct Job {
    Image img;
    std::filesystem::path path;
    TextChunks text;
  };
  void work();
  void rethrow();

  PngOptions png_;
  std::size_t max_queue_;
  mutable std::mutex m_;
  std::condition_variable cv_work_, cv_space_, cv_done_;
  std::deque<Job> q_;
  std::size_t busy_ = 0, written_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

}  // namespace microbed::render
