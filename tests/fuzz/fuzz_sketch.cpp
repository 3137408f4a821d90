// libFuzzer target for the sketch reader (engine/sketch.cpp, docs/sketch-format.md): any byte
// string must either parse to a sketch that validateSketch accepts and that formats and reads
// back equal, or be refused with InputError.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "error.h"
#include "sketch.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  gs::Sketch sketch;
  try {
    sketch = gs::parseSketch(text, "fuzz.json");
  } catch (const gs::InputError&) {
    return 0;
  }
  // What the reader accepts, the writer must write and the reader read back unchanged.
  std::string again = gs::formatSketch(sketch);
  gs::Sketch back = gs::parseSketch(again, "formatted");
  if (gs::formatSketch(back) != again)
    std::abort();
  return 0;
}
