// libFuzzer target for the OBJ loader (engine/obj_io.cpp): the input is written to a scratch
// .obj file and loaded with loadBody. It must load to a mesh whose every index addresses a
// vertex, or be refused with InputError.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "body_io.h"
#include "error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string path = gs::fuzz::writeInput(data, size, "fuzz.obj");
  gs::fuzz::checkBodyFile(path);
  return 0;
}
