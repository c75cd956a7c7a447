// An IMU log read ahead on a thread of its own, for the offline replay (issue 21:
// reading and parsing were a third of `ftimu-replay`'s time, and the filters waited for
// it). The rows, the errors and their order are the reader's (ImuLogReader): a bad row
// throws its InputError from next() at that row, after every row before it.
#pragma once

#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/chunk_pipe.hpp"

namespace ftimu::io {

class PrefetchedImuLog {
 public:
  // Opens the log and reads its header here, on the caller's thread (a missing file or
  // a bad header throws from the constructor, as ImuLogReader's does).
  explicit PrefetchedImuLog(const std::string& path);
  ~PrefetchedImuLog();  // stops the reading thread, whatever it holds
  PrefetchedImuLog(const PrefetchedImuLog&) = delete;
  PrefetchedImuLog& operator=(const PrefetchedImuLog&) = delete;

  // As ImuLogReader::next.
  bool next(ImuSample& sample, double& t_seconds);

 private:
  struct Row {
    ImuSample sample;
    double t;
  };
  static constexpr std::size_t kChunkRows = 1024;
  static constexpr std::size_t kChunksAhead = 8;  // ≈ 8k rows, a few hundred kB

  void read_ahead();

  ImuLogReader reader_;
  ChunkPipe<Row> pipe_{kChunksAhead};
  std::vector<Row> current_;  // the consumer's
  std::size_t next_row_ = 0;  // the consumer's, in current_
  std::thread thread_;        // last: starts once the members above exist
};

}  // namespace ftimu::io
