// Output rows formatted and written behind the replay, on a thread of their own
// (issue 21, item 1: formatting the voted rows was a third of the filters' thread's
// time in `ftimu-replay`). The filters' thread hands over the numbers of each row; the
// writer formats them with `format` and writes the lines to `out` in order, so the
// file is the one the filters' thread would have written itself. An error of the
// writer (a full disk) is thrown by the next push() or by finish().
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/chunk_pipe.hpp"

namespace ftimu::io {

template <class Row>
class BackgroundRowWriter {
 public:
  // Appends one row's line, without its newline, to `line`.
  using Format = std::function<void(const Row&, std::string& line)>;

  // `out` must outlive the writer; commit it after finish().
  BackgroundRowWriter(CsvWriter& out, Format format)
      : out_(out), format_(std::move(format)), thread_([this] { write_behind(); }) {}
  // Without finish() (the replay failed): what was handed over is still written, to a
  // file that is never committed.
  ~BackgroundRowWriter() {
    if (thread_.joinable()) {
      pipe_.finish();
      thread_.join();
    }
  }
  BackgroundRowWriter(const BackgroundRowWriter&) = delete;
  BackgroundRowWriter& operator=(const BackgroundRowWriter&) = delete;

  void push(const Row& row) {
    chunk_.push_back(row);
    if (chunk_.size() == kChunkRows && !pipe_.put(chunk_))
      std::rethrow_exception(pipe_.consumer_error());
  }
  // Every row written, the thread gone; throws what the writer failed with.
  void finish() {
    const bool handed = pipe_.put(chunk_);
    pipe_.finish();
    thread_.join();
    if (!handed || pipe_.consumer_error()) std::rethrow_exception(pipe_.consumer_error());
  }

 private:
  static constexpr std::size_t kChunkRows = 1024;
  static constexpr std::size_t kChunksAhead = 8;

  void write_behind() {
    std::vector<Row> chunk;
    std::string line;
    try {
      while (pipe_.take(chunk))
        for (const Row& row : chunk) {
          line.clear();
          format_(row, line);
          out_.line(line);
        }
    } catch (...) {
      pipe_.stop(std::current_exception());
    }
  }

  CsvWriter& out_;
  Format format_;
  ChunkPipe<Row> pipe_{kChunksAhead};
  std::vector<Row> chunk_;  // the producer's, filling
  std::thread thread_;      // last: starts once the members above exist
};

}  // namespace ftimu::io
