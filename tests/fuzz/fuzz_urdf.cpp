// libFuzzer target: the URDF loader (validation, model building; meshes are referenced by path
// and resolved in a scratch folder that holds none, so they fail cleanly). Any input must either
// load or raise InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "grasplab/error.hpp"
#include "grasplab/urdf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;
  static const grasplab::UrdfLoadOptions options;
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    (void)grasplab::loadUrdfString(xml, "fuzz.urdf", "/nonexistent", options);
  } catch (const grasplab::InputError&) {
  }
  return 0;
}
