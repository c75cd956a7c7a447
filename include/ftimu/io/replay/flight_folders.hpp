// Where the logs of a flight are: a folder that holds imu1.csv.gz (or imu1.csv),
// imu2..., one log per IMU on one clock (docs/CONVENTIONS.md). The recorded-flight
// benchmarks and the batch replay find their flights alike.
#pragma once

#include <string>
#include <vector>

namespace ftimu::io {

// The IMU logs of the flight folder `dir`, in IMU order: imu1, imu2, ... up to the
// first one missing, each .csv.gz or else .csv. Empty when `dir` holds no imu1.
std::vector<std::string> flight_imu_logs(const std::string& dir);

// `root` itself when it is a flight folder, else every flight folder under it
// (recursively, in name order), each with at least `min_logs` logs. Throws
// InputError when `root` is not a folder or holds no such flight.
std::vector<std::string> find_flight_folders(const std::string& root, std::size_t min_logs);

// A list of flight folders, one per line; blank lines and lines starting with '#'
// are skipped, relative paths are taken from the list's own folder. Throws
// InputError naming the file and the line of an entry that is not a flight folder.
std::vector<std::string> read_flight_list(const std::string& list_path);

}  // namespace ftimu::io
