#include "ftimu/io/replay/prefetched_log.hpp"

namespace ftimu::io {

PrefetchedImuLog::PrefetchedImuLog(const std::string& path)
    : reader_(path), thread_([this] { read_ahead(); }) {}

PrefetchedImuLog::~PrefetchedImuLog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void PrefetchedImuLog::read_ahead() {
  Chunk chunk;
  std::exception_ptr error;
  bool more = true;
  while (more) {
    chunk.samples.clear();
    chunk.t.clear();
    try {
      ImuSample s;
      double t = 0.0;
      while (chunk.samples.size() < kChunkRows && (more = reader_.next(s, t))) {
        chunk.samples.push_back(s);
        chunk.t.push_back(t);
      }
    } catch (...) {
      error = std::current_exception();
      more = false;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return stop_ || ready_.size() < kChunksAhead; });
    if (stop_) return;
    if (!chunk.samples.empty()) ready_.push_back(std::move(chunk));
    chunk = Chunk{};
    if (!more) finished_ = true, error_ = error;
    lock.unlock();
    changed_.notify_all();
  }
}

bool PrefetchedImuLog::next(ImuSample& sample, double& t_seconds) {
  if (next_row_ == current_.samples.size()) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !ready_.empty() || finished_; });
    if (ready_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    current_ = std::move(ready_.front());
    ready_.pop_front();
    next_row_ = 0;
    lock.unlock();
    changed_.notify_all();
  }
  sample = current_.samples[next_row_];
  t_seconds = current_.t[next_row_];
  ++next_row_;
  return true;
}

}  // namespace ftimu::io
