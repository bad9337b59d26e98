#include "microbed/render/frame_writer.hpp"

namespace microbed::render {

FrameWriter::FrameWriter(unsigned threads, std::size_t max_queue, PngOptions png)
    : png_(png), max_queue_(max_queue ? max_queue : 1) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  for (unsigned i = 0; i < threads; ++i) threads_.emplace_back([this] { work(); });
}

FrameWriter::~FrameWriter() {
  {
    std::unique_lock lk(m_);
    cv_done_.wait(lk, [&] { return q_.empty() && busy_ == 0; });
    stop_ = true;
  }
  cv_work_.notify_all();
  for (auto& t : threads_) t.join();
}

void FrameWriter::work() {
  for (;;) {
    Job job;
    {
      std::unique_lock lk(m_);
      cv_work_.wait(lk, [&] { return stop_ || !q_.empty(); });
      if (q_.empty()) return;
      job = std::move(q_.front());
      q_.pop_front();
      ++busy_;
    }
    cv_space_.notify_one();
    std::exception_ptr err;
    try {
      write_png(job.img, job.path, job.text, png_);
    } catch (...) {
      err = std::current_exception();
    }
    {
      std::lock_guard lk(m_);
      --busy_;
      if (err && !error_) error_ = err;
      if (!err) ++written_;
    }
    cv_done_.notify_all();
  }
}

void FrameWriter::rethrow() {
  if (error_) {
    auto e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void FrameWriter::submit(Image&& img, std::filesystem::path path, TextChunks text) {
  {
    std::unique_lock lk(m_);
    rethrow();
    cv_space_.wait(lk, [&] { return q_.size() < max_queue_ || error_; });
    rethrow();
    q_.push_back(Job{std::move(img), std::move(path), std::move(text)});
  }
  cv_work_.notify_one();
}

void FrameWriter::finish() {
  std::unique_lock lk(m_);
  cv_done_.wait(lk, [&] { return q_.empty() && busy_ == 0; });
  rethrow();
}

std::size_t FrameWriter::written() const {
  std::lock_guard lk(m_);
  return written_;
}

}  // namespace microbed::render
