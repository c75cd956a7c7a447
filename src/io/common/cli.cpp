#include "ftimu/io/common/cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "ftimu/io/formats/yaml_config.hpp"
#include "ftimu/io/sim/sim_scenario.hpp"

namespace ftimu::cli {

bool Args::next() {
  if (index_ + 1 >= argc_) return false;
  option_ = argv_[++index_];
  return true;
}

std::string Args::value() {
  if (index_ + 1 >= argc_) throw UsageError(option_ + " needs a value");
  return argv_[++index_];
}

double Args::number(double lo, double hi) {
  const std::string v = value();
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE || !std::isfinite(d))
    throw UsageError(option_ + ": '" + v + "' is not a number");
  if (d < lo || d > hi)
    throw UsageError(option_ + ": " + v + " is outside [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return d;
}

long long Args::integer(long long lo, long long hi) {
  const std::string v = value();
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE)
    throw UsageError(option_ + ": '" + v + "' is not an integer");
  if (n < lo || n > hi)
    throw UsageError(option_ + ": " + v + " is outside [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return n;
}

void Args::unknown() const {
  throw UsageError("unknown option '" + option_ + "'");
}

bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  // One does not exist yet: resolve the symlinks of the part that does, then compare.
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return ca.lexically_normal() == cb.lexically_normal();
}

void refuse_shared_paths(const std::vector<PathOption>& outputs,
                         const std::vector<PathOption>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const PathOption& out = outputs[i];
    auto refuse = [&](const PathOption& other) {
      if (!out.path.empty() && !other.path.empty() && same_file(out.path, other.path))
        throw UsageError(out.option + " '" + out.path + "' and " + other.option + " '" +
                         other.path + "' are the same file");
    };
    for (std::size_t j = i + 1; j < outputs.size(); ++j) refuse(outputs[j]);
    for (const PathOption& in : inputs) refuse(in);
  }
}

int run_tool(const char* tool, const char* usage, int argc, char** argv,
             const std::function<int(Args&)>& body) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "--help") == 0) {
      std::fputs(usage, stdout);
      return 0;
    }
  }
  try {
    Args args(argc, argv);
    return body(args);
  } catch (const std::invalid_argument& e) {  // UsageError, or an option value parsed elsewhere
    std::fprintf(stderr, "%s: %s\n(%s --help for usage)\n", tool, e.what(), tool);
    return kExitUsage;
  } catch (const io::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return io::ConfigError::exit_code;
  } catch (const io::ScenarioError& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return io::ConfigError::exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return kExitFailure;
  }
}

}  // namespace ftimu::cli
