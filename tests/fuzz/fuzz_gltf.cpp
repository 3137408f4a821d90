// libFuzzer target for the glTF loader (engine/gltf_io.cpp): the input is written to a scratch
// file named .glb when it starts with the GLB magic, else .gltf, and loaded with loadBody. It
// must load to a mesh whose every index addresses a vertex, or be refused with InputError.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "body_io.h"
#include "error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  std::string path = gs::fuzz::writeInput(data, size, glb ? "fuzz.glb" : "fuzz.gltf");
  gs::fuzz::checkBodyFile(path);
  return 0;
}
