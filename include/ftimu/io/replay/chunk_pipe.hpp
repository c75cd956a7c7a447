// A bounded pipe of chunks between two threads of the offline replay: the log
// read ahead (prefetched_log.hpp) and the output written behind (row_writer.hpp).
// Rows go across a chunk at a time, so the lock is taken once per chunk, not per
// row; at most `ahead` chunks wait, so memory stays bounded whichever side is slower.
// What ends a side early goes across too: the producer's error reaches the consumer
// after every chunk before it, the consumer's reaches the producer at its next put().
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <utility>
#include <vector>

namespace ftimu::io {

template <class Row>
class ChunkPipe {
 public:
  explicit ChunkPipe(std::size_t ahead) : ahead_(ahead) {}

  // Producer: hands `chunk` over (it is left empty), waiting while `ahead` chunks wait.
  // False when the consumer has stopped: `consumer_error()` says why.
  bool put(std::vector<Row>& chunk) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return stopped_ || ready_.size() < ahead_; });
    if (stopped_) return false;
    if (!chunk.empty()) ready_.push_back(std::move(chunk));
    chunk = {};
    lock.unlock();
    changed_.notify_all();
    return true;
  }
  // Producer: no chunk follows; `error`, when set, is what take() throws after the last.
  void finish(std::exception_ptr error = nullptr) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = true;
      producer_error_ = std::move(error);
    }
    changed_.notify_all();
  }
  // Consumer: the next chunk into `chunk`; false once the producer finished and every
  // chunk was taken (the producer's error, if any, is thrown instead).
  bool take(std::vector<Row>& chunk) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !ready_.empty() || finished_; });
    if (ready_.empty()) {
      if (producer_error_) std::rethrow_exception(producer_error_);
      return false;
    }
    chunk = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    changed_.notify_all();
    return true;
  }
  // Consumer: takes no more; the producer's put() returns false from now on.
  void stop(std::exception_ptr error = nullptr) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopped_ = true;
      consumer_error_ = std::move(error);
    }
    changed_.notify_all();
  }
  // What the consumer stopped with (null: it stopped without an error, or has not).
  std::exception_ptr consumer_error() {
    std::lock_guard<std::mutex> lock(mutex_);
    return consumer_error_;
  }

 private:
  const std::size_t ahead_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::vector<Row>> ready_;  // guarded by mutex_, as every member below
  bool finished_ = false;
  bool stopped_ = false;
  std::exception_ptr producer_error_;
  std::exception_ptr consumer_error_;
};

}  // namespace ftimu::io
