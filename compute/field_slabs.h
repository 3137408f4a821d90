#pragma once
// A node-sampled field (engine/grid.h) uploaded to the GPU as z-slabs: runs of whole z-layers,
// each small enough for one storage-buffer binding (lavapipe allows 128 MiB), so shaders read node
// (i, j, k) from slab k / layersPerSlab at local index i + nx * (j + ny * (k % layersPerSlab)).
#include <cstdint>
#include <string>
#include <vector>

#include "grid.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct FieldSlabs {
  GridSpec grid;
  uint32_t layersPerSlab = 0;
  std::vector<Buffer> buffers;

  bool empty() const { return buffers.empty(); }
  // `count` views for a binding array of that size; entries past the last slab repeat slab 0
  // (bound but never read).
  std::vector<BufferView> views(uint32_t count) const;
};

// Uploads `field` into slabs of at most min(maxStorageBufferRange, maxBindingBytes) bytes
// (maxBindingBytes 0 = no extra cap), reusing `slabs`' buffers when the layout is unchanged.
// Throws InputError naming `stage` for a field whose value count does not match its grid, and
// VulkanError when one layer does not fit a binding or more than maxSlabs slabs are needed.
void uploadFieldSlabs(Context& ctx, const ScalarField& field, uint32_t maxSlabs,
                      uint64_t maxBindingBytes, const std::string& stage, FieldSlabs& slabs);

} // namespace gs::gpu
