// libFuzzer target for the design reader (engine/design.cpp, docs/design-format.md): any byte
// string must either parse to a design or be refused with InputError.
#include <cstdint>
#include <string>

#include "design.h"
#include "error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    gs::Design design = gs::parseDesign(text, "fuzz.json");
    (void)design;
  } catch (const gs::InputError&) {
  }
  return 0;
}
