#include "ftimu/io/replay/prefetched_log.hpp"

namespace ftimu::io {

PrefetchedImuLog::PrefetchedImuLog(const std::string& path)
    : reader_(path), thread_([this] { read_ahead(); }) {}

PrefetchedImuLog::~PrefetchedImuLog() {
  pipe_.stop();
  thread_.join();
}

void PrefetchedImuLog::read_ahead() {
  std::vector<Row> chunk;
  for (;;) {
    try {
      Row row;
      bool more = true;
      while (chunk.size() < kChunkRows && (more = reader_.next(row.sample, row.t)))
        chunk.push_back(row);
      if (!pipe_.put(chunk)) return;  // the consumer is gone
      if (!more) return pipe_.finish();
    } catch (...) {
      // The rows before the bad one first, then its error.
      if (pipe_.put(chunk)) pipe_.finish(std::current_exception());
      return;
    }
  }
}

bool PrefetchedImuLog::next(ImuSample& sample, double& t_seconds) {
  if (next_row_ == current_.size()) {
    if (!pipe_.take(current_)) return false;
    next_row_ = 0;
  }
  sample = current_[next_row_].sample;
  t_seconds = current_[next_row_].t;
  ++next_row_;
  return true;
}

}  // namespace ftimu::io
