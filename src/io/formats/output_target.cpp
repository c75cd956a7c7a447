#include "ftimu/io/formats/output_target.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

namespace ftimu::io {

namespace {

// /proc/PID/fd/N (behind /dev/stdout and /dev/fd/N, whose /dev/fd is itself a
// link) names an open descriptor: its link text ("pipe:[42]", or a file the shell
// opened for `>>`) is no name to put a file at.
bool in_proc(const std::string& path) {
  std::error_code ec;
  const std::string dir =
      std::filesystem::weakly_canonical(std::filesystem::path(path).parent_path(), ec).string();
  return !ec && (dir == "/proc" || dir.rfind("/proc/", 0) == 0);
}

}  // namespace

OutputTarget resolve_output(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  OutputTarget out{fs::absolute(path, ec).string(), true};
  if (ec) return {path, true};
  // The kernel's own limit on symlinks in one lookup (MAXSYMLINKS): a loop ends
  // here, and the open then reports ELOOP.
  for (int hops = 0; hops < 40; ++hops) {
    if (in_proc(out.path)) return {path, false};
    struct stat st {};
    if (::lstat(out.path.c_str(), &st) != 0) return out;  // none yet (or the open says why)
    if (!S_ISLNK(st.st_mode)) {
      out.replace = S_ISREG(st.st_mode);
      return out;
    }
    std::vector<char> link(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1);
    const ssize_t n = ::readlink(out.path.c_str(), link.data(), link.size());
    if (n < 0 || static_cast<std::size_t>(n) >= link.size()) return out;  // changed under us
    const fs::path target(std::string(link.data(), static_cast<std::size_t>(n)));
    // A relative link is relative to the directory that holds the link. Not
    // normalised: `dir/..` is dir's parent only when dir is no symlink itself.
    out.path = (target.is_absolute() ? target : fs::path(out.path).parent_path() / target).string();
  }
  return out;
}

}  // namespace ftimu::io
