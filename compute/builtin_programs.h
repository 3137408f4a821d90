#pragma once
// The runtime's own small programs, for self-tests and `garmentsketch info`.
#include <cstddef>

#include "shaders/runtime_shared.h"
#include "vk_program.h"

namespace gs::gpu {

static_assert(sizeof(FillSequencePush) == 16);
static_assert(offsetof(FillSequencePush, count) == 0 && offsetof(FillSequencePush, pad) == 12);

// fill_sequence.comp: one binding (uint values[]), push FillSequencePush, local size 64.
ProgramDesc fillSequenceProgram();

} // namespace gs::gpu
