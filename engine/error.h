#pragma once
// Errors the library reports instead of printing. InputError means the user's input (a file, a
// sketch, an option value) is at fault; its message names the object, the bad value and the limit,
// e.g. "body.glb: accessor 4: index 1203 is past the vertex count 900".
#include <stdexcept>
#include <string>

namespace gs {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

} // namespace gs
