#include "ftimu/io/replay/flight_folders.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "ftimu/io/formats/csv.hpp"

namespace ftimu::io {

namespace fs = std::filesystem;

std::vector<std::string> flight_imu_logs(const std::string& dir) {
  std::vector<std::string> logs;
  for (int i = 1;; ++i) {
    const fs::path stem = fs::path(dir) / ("imu" + std::to_string(i));
    fs::path p = stem;
    p += ".csv.gz";
    if (!fs::is_regular_file(p)) {
      p = stem;
      p += ".csv";
    }
    if (!fs::is_regular_file(p)) break;
    logs.push_back(p.string());
  }
  return logs;
}

std::vector<std::string> find_flight_folders(const std::string& root, std::size_t min_logs) {
  if (!fs::is_directory(root)) throw InputError(root, 0, "not a directory");
  const std::string what = "no flight folder with imu1" +
                           (min_logs > 1 ? "..imu" + std::to_string(min_logs) : std::string()) +
                           ".csv.gz (or .csv)";
  if (!flight_imu_logs(root).empty()) {
    if (flight_imu_logs(root).size() < min_logs) throw InputError(root, 0, what);
    return {root};
  }
  std::vector<std::string> dirs;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_directory() && flight_imu_logs(e.path().string()).size() >= min_logs)
      dirs.push_back(e.path().string());
  std::sort(dirs.begin(), dirs.end());
  if (dirs.empty()) throw InputError(root, 0, what);
  return dirs;
}

std::vector<std::string> read_flight_list(const std::string& list_path) {
  std::ifstream in(list_path);
  if (!in) throw InputError(list_path, 0, "cannot read the list of flights");
  const fs::path base = fs::path(list_path).parent_path();
  std::vector<std::string> dirs;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::size_t last = line.find_last_not_of(" \t\r");
    const fs::path entry = line.substr(first, last - first + 1);
    const fs::path dir = entry.is_absolute() ? entry : base / entry;
    if (!fs::is_directory(dir))
      throw InputError(list_path, number, "'" + entry.string() + "' is not a folder");
    if (flight_imu_logs(dir.string()).empty())
      throw InputError(list_path, number,
                       "'" + entry.string() + "' holds no imu1.csv.gz (or imu1.csv)");
    dirs.push_back(dir.lexically_normal().string());
  }
  if (dirs.empty()) throw InputError(list_path, 0, "lists no flight folder");
  return dirs;
}

}  // namespace ftimu::io
