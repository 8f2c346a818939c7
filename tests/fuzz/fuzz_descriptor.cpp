// libFuzzer target: the experiment descriptor parser. Any input must either parse or raise
// InputError; nothing else (crash, hang, other exception, sanitizer report) is acceptable.
#include <cstddef>
#include <cstdint>
#include <string>

#include "grasplab/experiment_toml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)grasplab::parseExperiment(text, "fuzz.toml");
  } catch (const grasplab::InputError&) {
  }
  return 0;
}
