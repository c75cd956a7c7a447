// The bounded pipe between the replay's threads (chunk_pipe.hpp): chunks arrive whole
// and in order, the producer's error after them, and a consumer that stops releases
// a producer that waits on a full pipe.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <thread>
#include <vector>

#include "ftimu/io/replay/chunk_pipe.hpp"

using ftimu::io::ChunkPipe;

TEST_CASE("chunk pipe: chunks cross the pipe whole and in order, then the producer's error",
          "[chunk_pipe]") {
  ChunkPipe<int> pipe(2);
  std::thread producer([&] {
    for (int c = 0; c < 100; ++c) {
      std::vector<int> chunk = {3 * c, 3 * c + 1, 3 * c + 2};
      REQUIRE(pipe.put(chunk));
      CHECK(chunk.empty());
    }
    pipe.finish(std::make_exception_ptr(std::runtime_error("line 301: bad")));
  });
  std::vector<int> got, chunk;
  CHECK_THROWS_WITH(
      [&] {
        while (pipe.take(chunk)) got.insert(got.end(), chunk.begin(), chunk.end());
      }(),
      "line 301: bad");
  producer.join();
  REQUIRE(got.size() == 300);
  for (int i = 0; i < 300; ++i) CHECK(got[static_cast<std::size_t>(i)] == i);
}

TEST_CASE(
    "chunk pipe: a consumer that stops releases the producer waiting on a full pipe, with its "
    "error",
    "[chunk_pipe]") {
  ChunkPipe<int> pipe(1);
  std::vector<int> one = {1}, two = {2};
  REQUIRE(pipe.put(one));  // the pipe is full now
  bool put = true;
  std::thread producer([&] { put = pipe.put(two); });  // waits
  pipe.stop(std::make_exception_ptr(std::runtime_error("disk full")));
  producer.join();
  CHECK_FALSE(put);
  CHECK_THROWS_WITH(std::rethrow_exception(pipe.consumer_error()), "disk full");
}

TEST_CASE("chunk pipe: a finished pipe without an error ends the consumer's loop", "[chunk_pipe]") {
  ChunkPipe<int> pipe(4);
  std::vector<int> chunk = {7}, empty;
  REQUIRE(pipe.put(chunk));
  REQUIRE(pipe.put(empty));  // an empty chunk is not handed over
  pipe.finish();
  std::vector<int> out;
  REQUIRE(pipe.take(out));
  CHECK(out == std::vector<int>{7});
  CHECK_FALSE(pipe.take(out));
  CHECK_FALSE(pipe.consumer_error());
}
