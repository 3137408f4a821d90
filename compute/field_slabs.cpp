#include "field_slabs.h"

#include <algorithm>

#include "error.h"
#include "vk_check.h"

namespace gs::gpu {

std::vector<BufferView> FieldSlabs::views(uint32_t count) const {
  std::vector<BufferView> result;
  for (uint32_t s = 0; s < count; ++s)
    result.emplace_back(buffers[s < buffers.size() ? s : 0]);
  return result;
}

void uploadFieldSlabs(Context& ctx, const ScalarField& field, uint32_t maxSlabs,
                      uint64_t maxBindingBytes, const std::string& stage, FieldSlabs& slabs) {
  const GridSpec& spec = field.grid;
  const std::string size = std::to_string(spec.dims.x) + "x" + std::to_string(spec.dims.y) + "x" +
                           std::to_string(spec.dims.z);
  if (field.values.size() != spec.sampleCount() || spec.sampleCount() == 0)
    throw InputError(stage + ": field " + size + " holds " + std::to_string(field.values.size()) +
                     " samples instead of " + std::to_string(spec.sampleCount()));
  uint64_t limit = ctx.device().maxStorageBufferRange;
  if (maxBindingBytes)
    limit = std::min(limit, maxBindingBytes);
  const uint64_t layerBytes = 4 * uint64_t(spec.dims.x) * uint64_t(spec.dims.y);
  const uint64_t layers = std::min<uint64_t>(limit / layerBytes, uint64_t(spec.dims.z));
  if (layers == 0)
    throw VulkanError(stage + ": field " + size + " has " + std::to_string(layerBytes) +
                      "-byte layers, over the storage binding limit of " + std::to_string(limit) +
                      " bytes");
  const uint64_t count = (uint64_t(spec.dims.z) + layers - 1) / layers;
  if (count > maxSlabs)
    throw VulkanError(stage + ": field " + size + " needs " + std::to_string(count) +
                      " slabs of at most " + std::to_string(limit) + " bytes, over the " +
                      std::to_string(maxSlabs) + " bindings the shader has");
  bool reuse = slabs.buffers.size() == count && slabs.layersPerSlab == layers &&
               slabs.grid.dims == spec.dims;
  if (!reuse)
    slabs.buffers.clear();
  for (uint64_t s = 0; s < count; ++s) {
    uint64_t first = s * layers, n = std::min(layers, uint64_t(spec.dims.z) - first);
    if (!reuse)
      slabs.buffers.push_back(ctx.createBuffer(n * layerBytes, MemoryKind::DeviceLocal,
                                               stage + " field slab " + std::to_string(s)));
    ctx.upload(slabs.buffers[s], field.values.data() + first * (layerBytes / 4), n * layerBytes);
  }
  slabs.grid = spec;
  slabs.layersPerSlab = uint32_t(layers);
}

} // namespace gs::gpu
