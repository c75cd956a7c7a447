// The configuration loader (YAML → Config → validate()). Bad input must come out
// as io::ConfigError and nothing else: any other exception escapes this function,
// and libFuzzer reports it as a crash. A config that loads must pass validate().
#include <cstdint>
#include <string>

#include "ftimu/io/formats/config_loader.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ftimu::Config c = ftimu::io::load_config_text(text, "fuzz.yaml");
    FUZZ_CHECK(ftimu::validate(c).empty());
  } catch (const ftimu::io::ConfigError& e) {
    FUZZ_CHECK(e.what() != nullptr && e.what()[0] != '\0');
  }
  return 0;
}
