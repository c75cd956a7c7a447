#pragma once
// Command-line glue shared by the tools: one option cursor and one policy for
// what escapes a tool's body (which exit status, what goes on stderr).
//
//   int run(ftimu::cli::Args& args) {
//     while (args.next()) {
//       if (args.is("--rate")) rate = args.number(1.0, 10000.0);
//       else args.unknown();
//     }
//     ...
//   }
//   int main(int argc, char** argv) { return ftimu::cli::run_tool("ftimu-x", kUsage, argc, argv,
//   run); }
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ftimu::cli {

inline constexpr int kExitFailure = 1;  // the input or the run failed
inline constexpr int kExitUsage = 64;   // EX_USAGE of sysexits.h: a bad command line
// A bad configuration exits with io::ConfigError::exit_code (78, EX_CONFIG).

// A bad command line: the tool prints the message and a pointer to --help.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The arguments after the program name, one option at a time.
class Args {
 public:
  Args(int argc, char** argv) : argc_(argc), argv_(argv) {}

  // Moves to the next option; false when none is left.
  bool next();
  const std::string& option() const { return option_; }
  bool is(const char* name) const { return option_ == name; }
  // The argument that follows the option (UsageError if there is none).
  std::string value();
  // value() as a number, strictly parsed and within [lo, hi].
  double number(double lo, double hi);
  long long integer(long long lo, long long hi);
  [[noreturn]] void unknown() const;

 private:
  int argc_;
  char** argv_;
  int index_ = 0;
  std::string option_;
};

// True when the two paths name one file: std::filesystem::equivalent when both
// exist (hard links, symlinks, `./x` and `x`), else their normalised absolute paths.
bool same_file(const std::string& a, const std::string& b);

// An option and the path it was given ("--out", "run.csv").
struct PathOption {
  std::string option;
  std::string path;
};

// UsageError naming both options and the path when an output is the same file as
// another output or an input: two writers would leave one corrupt file, and an
// output over an input destroys the user's data before it has been read.
void refuse_shared_paths(const std::vector<PathOption>& outputs,
                         const std::vector<PathOption>& inputs);

// Runs `body`, printing `usage` for -h/--help, and maps what escapes to an exit
// status with one line on stderr prefixed by the tool's name: UsageError (or any
// std::invalid_argument, e.g. from parsing an option's value) 64,
// io::ConfigError and io::ScenarioError 78 (the message names file:line:col),
// any other exception 1.
int run_tool(const char* tool, const char* usage, int argc, char** argv,
             const std::function<int(Args&)>& body);

}  // namespace ftimu::cli
