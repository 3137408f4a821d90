#include "builtin_programs.h"

#include "fill_sequence.spv.h"

namespace gs::gpu {

ProgramDesc fillSequenceProgram() {
  ProgramDesc desc;
  desc.name = "fill_sequence";
  desc.spirv = kFillSequenceSpv;
  desc.spirvBytes = sizeof(kFillSequenceSpv);
  desc.bindings = {1};
  desc.pushConstantBytes = sizeof(FillSequencePush);
  return desc;
}

} // namespace gs::gpu
