// ftimu-config: writes the configuration files generated from the rows of the
// config structs (config/ftimu.yaml, config/ftimud.yaml, docs/CONFIG.md), or
// prints one of them. A test compares the committed files with this output.
#include <cstdio>
#include <fstream>
#include <string>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_reference.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-config --write DIR | --print FILE\n"
    "  --write DIR   write config/ftimu.yaml, config/ftimud.yaml and docs/CONFIG.md under DIR\n"
    "                (the source tree: `ftimu-config --write .` after editing a row)\n"
    "  --print FILE  print one of them (e.g. config/ftimu.yaml) to stdout\n";

int run(ftimu::cli::Args& args) {
  std::string write_dir, print_path;
  while (args.next()) {
    if (args.is("--write"))
      write_dir = args.value();
    else if (args.is("--print"))
      print_path = args.value();
    else
      args.unknown();
  }
  if (write_dir.empty() == print_path.empty())
    throw ftimu::cli::UsageError("give one of --write DIR or --print FILE");
  for (const ftimu::io::GeneratedFile& f : ftimu::io::generated_config_files()) {
    if (f.path == print_path) {
      std::fwrite(f.text.data(), 1, f.text.size(), stdout);
      return 0;
    }
    if (write_dir.empty()) continue;
    const std::string path = write_dir + "/" + f.path;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << f.text;
    if (!out.flush()) {
      std::fprintf(stderr, "ftimu-config: cannot write %s\n", path.c_str());
      return ftimu::cli::kExitFailure;
    }
    std::printf("%s\n", path.c_str());
  }
  if (!print_path.empty()) throw ftimu::cli::UsageError("no generated file " + print_path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-config", kUsage, argc, argv, run);
}
