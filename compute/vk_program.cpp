// Programs (SPIR-V -> compute pipeline, with a small SPIR-V reflection to check the declared
// layout against the shader) and CommandBatch (one command buffer, submitted once).
#include "vk_program.h"

#include <algorithm>
#include <map>
#include <utility>

namespace gs::gpu {

// ---- SPIR-V reflection -------------------------------------------------------------------------
// Reads just enough of the module (SPIR-V 1.x, section 2.3 "Physical layout") to learn the local
// size, the set-0 bindings with their array sizes and the push-constant block size.
ShaderReflection reflectSpirv(const uint32_t* words, size_t bytes, const std::string& name) {
  enum : uint32_t {
    OpExecutionMode = 16,
    OpTypeInt = 21,
    OpTypeFloat = 22,
    OpTypeVector = 23,
    OpTypeImage = 25,
    OpTypeArray = 28,
    OpTypeStruct = 30,
    OpTypePointer = 32,
    OpConstant = 43,
    OpVariable = 59,
    OpDecorate = 71,
    OpMemberDecorate = 72,
    DecorationArrayStride = 6,
    DecorationBinding = 33,
    DecorationDescriptorSet = 34,
    DecorationOffset = 35,
    ModeLocalSize = 17,
    DimBuffer = 5,
    StorageClassPushConstant = 9
  };
  size_t count = bytes / 4;
  if (!words || count < 5 || words[0] != 0x07230203u)
    throw VulkanError("program \"" + name + "\": not a SPIR-V module");
  std::map<uint32_t, uint32_t> binding, set, stride, constant, scalarBits, pointee;
  std::map<uint32_t, std::pair<uint32_t, uint32_t>> vector, array; // (element, count | length id)
  std::map<uint32_t, std::vector<uint32_t>> structMembers;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> memberOffset;
  std::map<uint32_t, uint32_t> imageSampled; // image type -> its Sampled operand, Dim Buffer only
  std::vector<std::pair<uint32_t, uint32_t>> variables; // (pointer type, result)
  uint32_t pushPointer = 0;
  ShaderReflection out;
  for (size_t at = 5; at < count;) {
    uint32_t op = words[at] & 0xFFFFu, n = words[at] >> 16;
    if (n == 0 || at + n > count)
      throw VulkanError("program \"" + name + "\": truncated SPIR-V at word " + std::to_string(at));
    const uint32_t* w = words + at;
    switch (op) {
    case OpExecutionMode:
      if (n >= 6 && w[2] == ModeLocalSize)
        out.localSize = glm::uvec3(w[3], w[4], w[5]);
      break;
    case OpTypeInt:
    case OpTypeFloat:
      scalarBits[w[1]] = w[2];
      break;
    case OpTypeVector:
      vector[w[1]] = {w[2], w[3]};
      break;
    case OpTypeArray:
      array[w[1]] = {w[2], w[3]};
      break;
    case OpTypeImage:
      if (n >= 9 && w[3] == DimBuffer)
        imageSampled[w[1]] = w[7];
      else
        throw VulkanError("program \"" + name + "\": declares an image other than a texel buffer");
      break;
    case OpTypeStruct:
      structMembers[w[1]] = std::vector<uint32_t>(w + 2, w + n);
      break;
    case OpTypePointer:
      pointee[w[1]] = w[3];
      break;
    case OpConstant:
      if (n >= 4)
        constant[w[2]] = w[3];
      break;
    case OpVariable:
      if (w[3] == StorageClassPushConstant)
        pushPointer = w[1];
      else
        variables.push_back({w[1], w[2]});
      break;
    case OpDecorate:
      if (n >= 4 && w[2] == DecorationBinding)
        binding[w[1]] = w[3];
      else if (n >= 4 && w[2] == DecorationDescriptorSet)
        set[w[1]] = w[3];
      else if (n >= 4 && w[2] == DecorationArrayStride)
        stride[w[1]] = w[3];
      break;
    case OpMemberDecorate:
      if (n >= 5 && w[3] == DecorationOffset)
        memberOffset[{w[1], w[2]}] = w[4];
      break;
    default:
      break;
    }
    at += n;
  }
  if (out.localSize.x == 0)
    throw VulkanError("program \"" + name + "\": no literal local_size (LocalSize execution mode)");

  for (auto [type, id] : variables) {
    if (!binding.count(id))
      continue;
    if (set.count(id) && set[id] != 0)
      throw VulkanError("program \"" + name + "\": uses descriptor set " + std::to_string(set[id]) +
                        "; the runtime binds set 0 only");
    uint32_t slot = binding[id], descriptors = 1, element = pointee[type];
    if (auto it = array.find(element); it != array.end()) {
      descriptors = constant.count(it->second.second) ? constant[it->second.second] : 0;
      element = it->second.first;
    }
    DescriptorKind kind = DescriptorKind::StorageBuffer;
    if (auto it = imageSampled.find(element); it != imageSampled.end()) {
      if (descriptors != 1)
        throw VulkanError("program \"" + name + "\": binding " + std::to_string(slot) +
                          " is an array of texel buffers, which this runtime does not bind");
      kind = it->second == 1 ? DescriptorKind::TexelBuffer : DescriptorKind::StorageTexelBuffer;
    }
    if (out.bindings.size() <= slot) {
      out.bindings.resize(slot + 1, 0);
      out.kinds.resize(slot + 1, DescriptorKind::StorageBuffer);
    }
    out.bindings[slot] = descriptors;
    out.kinds[slot] = kind;
  }

  if (pushPointer) {
    // Size of a member type: scalars, vectors and fixed arrays with an ArrayStride.
    auto sizeOf = [&](uint32_t type) -> uint32_t {
      if (scalarBits.count(type))
        return scalarBits[type] / 8;
      if (vector.count(type))
        return scalarBits[vector[type].first] / 8 * vector[type].second;
      if (array.count(type) && stride.count(type) && constant.count(array[type].second))
        return stride[type] * constant[array[type].second];
      throw VulkanError("program \"" + name +
                        "\": push-constant member of a type this runtime does not size");
    };
    uint32_t block = pointee[pushPointer];
    const std::vector<uint32_t>& members = structMembers[block];
    for (uint32_t m = 0; m < members.size(); ++m)
      out.pushConstantBytes =
          std::max(out.pushConstantBytes, memberOffset[{block, m}] + sizeOf(members[m]));
  }
  return out;
}

// ---- Program -----------------------------------------------------------------------------------

Program::Program(Context& ctx, const ProgramDesc& desc)
    : device_(ctx.vkDevice()), name_(desc.name), bindings_(desc.bindings),
      pushConstantBytes_(desc.pushConstantBytes) {
  ShaderReflection shader = reflectSpirv(desc.spirv, desc.spirvBytes, desc.name);
  std::vector<uint32_t> declared = desc.bindings;
  if (shader.bindings != declared) {
    auto list = [](const std::vector<uint32_t>& v) {
      std::string s = "[";
      for (size_t i = 0; i < v.size(); ++i)
        s += (i ? ", " : "") + std::to_string(v[i]);
      return s + "]";
    };
    throw VulkanError("program \"" + name_ + "\": declared bindings " + list(declared) +
                      " (descriptors per binding) but the shader has " + list(shader.bindings));
  }
  if (shader.pushConstantBytes != desc.pushConstantBytes)
    throw VulkanError("program \"" + name_ + "\": declared " +
                      std::to_string(desc.pushConstantBytes) +
                      " push-constant bytes but the shader's block has " +
                      std::to_string(shader.pushConstantBytes));
  localSize_ = shader.localSize;
  kinds_ = shader.kinds;
  uint32_t invocations = localSize_.x * localSize_.y * localSize_.z;
  if (invocations > ctx.device().maxComputeWorkGroupInvocations)
    throw VulkanError("program \"" + name_ + "\": local size " + std::to_string(invocations) +
                      " invocations exceeds the device limit " +
                      std::to_string(ctx.device().maxComputeWorkGroupInvocations));

  try {
    std::vector<VkDescriptorSetLayoutBinding> layoutBindings;
    for (uint32_t b = 0; b < desc.bindings.size(); ++b)
      layoutBindings.push_back({b,
                                kinds_[b] == DescriptorKind::TexelBuffer
                                    ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                    : (kinds_[b] == DescriptorKind::StorageTexelBuffer
                                           ? VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER
                                           : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                                desc.bindings[b], VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
    auto setInfo = vkStruct<VkDescriptorSetLayoutCreateInfo>(
        VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    setInfo.bindingCount = uint32_t(layoutBindings.size());
    setInfo.pBindings = layoutBindings.data();
    GS_VK_CHECK(vkCreateDescriptorSetLayout(device_, &setInfo, nullptr, &setLayout_));

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.pushConstantBytes};
    auto layoutInfo =
        vkStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    layoutInfo.setLayoutCount = 1;
    layoutInfo.pSetLayouts = &setLayout_;
    layoutInfo.pushConstantRangeCount = desc.pushConstantBytes ? 1 : 0;
    layoutInfo.pPushConstantRanges = &range;
    GS_VK_CHECK(vkCreatePipelineLayout(device_, &layoutInfo, nullptr, &layout_));

    auto moduleInfo =
        vkStruct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    moduleInfo.codeSize = desc.spirvBytes;
    moduleInfo.pCode = desc.spirv;
    VkShaderModule module = VK_NULL_HANDLE;
    GS_VK_CHECK(vkCreateShaderModule(device_, &moduleInfo, nullptr, &module));

    std::vector<VkSpecializationMapEntry> entries;
    for (uint32_t i = 0; i < desc.specialization.size(); ++i)
      entries.push_back({i, i * 4u, 4u});
    VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(),
                              desc.specialization.size() * 4, desc.specialization.data()};
    auto pipeInfo =
        vkStruct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    pipeInfo.stage = vkStruct<VkPipelineShaderStageCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    pipeInfo.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipeInfo.stage.module = module;
    pipeInfo.stage.pName = "main";
    pipeInfo.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
    pipeInfo.layout = layout_;
    VkResult result =
        vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &pipeInfo, nullptr, &pipeline_);
    vkDestroyShaderModule(device_, module, nullptr);
    GS_VK_CHECK(result);
    ctx.setName(VK_OBJECT_TYPE_PIPELINE, uint64_t(pipeline_), name_);
  } catch (...) {
    release();
    throw;
  }
}

Program::Program(Program&& other) noexcept {
  *this = std::move(other);
}

Program& Program::operator=(Program&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    setLayout_ = std::exchange(other.setLayout_, VK_NULL_HANDLE);
    layout_ = std::exchange(other.layout_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(other.pipeline_, VK_NULL_HANDLE);
    name_ = std::move(other.name_);
    localSize_ = other.localSize_;
    bindings_ = std::move(other.bindings_);
    kinds_ = std::move(other.kinds_);
    pushConstantBytes_ = other.pushConstantBytes_;
  }
  return *this;
}

Program::~Program() {
  release();
}

void Program::release() {
  if (!device_)
    return;
  vkDestroyPipeline(device_, pipeline_, nullptr);
  vkDestroyPipelineLayout(device_, layout_, nullptr);
  vkDestroyDescriptorSetLayout(device_, setLayout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  setLayout_ = VK_NULL_HANDLE;
  device_ = VK_NULL_HANDLE;
}

// ---- CommandBatch ------------------------------------------------------------------------------

namespace {
constexpr uint32_t kSetsPerPool = 64;
constexpr uint32_t kDescriptorsPerPool = 64 * 32;
} // namespace

CommandBatch::CommandBatch(Context& ctx, uint32_t maxStages) : ctx_(ctx), maxStages_(maxStages) {
  auto alloc =
      vkStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  alloc.commandPool = ctx.commandPool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  GS_VK_CHECK(vkAllocateCommandBuffers(ctx.vkDevice(), &alloc, &cmd_));
  try {
    if (ctx.device().timestamps && maxStages > 0) {
      auto queryInfo = vkStruct<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
      queryInfo.queryType = VK_QUERY_TYPE_TIMESTAMP;
      queryInfo.queryCount = 2 * maxStages;
      GS_VK_CHECK(vkCreateQueryPool(ctx.vkDevice(), &queryInfo, nullptr, &queries_));
    }
    auto begin = vkStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    GS_VK_CHECK(vkBeginCommandBuffer(cmd_, &begin));
    if (queries_)
      vkCmdResetQueryPool(cmd_, queries_, 0, 2 * maxStages);
  } catch (...) {
    if (queries_)
      vkDestroyQueryPool(ctx.vkDevice(), queries_, nullptr);
    vkFreeCommandBuffers(ctx.vkDevice(), ctx.commandPool(), 1, &cmd_);
    throw;
  }
}

CommandBatch::~CommandBatch() {
  VkDevice device = ctx_.vkDevice();
  if (!submitted_)
    vkEndCommandBuffer(cmd_); // cannot throw here; the buffer is freed either way
  vkFreeCommandBuffers(device, ctx_.commandPool(), 1, &cmd_);
  for (VkDescriptorPool pool : pools_)
    vkDestroyDescriptorPool(device, pool, nullptr);
  if (queries_)
    vkDestroyQueryPool(device, queries_, nullptr);
}

void CommandBatch::fill(const Buffer& buffer, uint32_t value, uint64_t offset, uint64_t bytes) {
  if (inStage_)
    stageUsed_.back() = 1;
  uint64_t size = bytes ? bytes : buffer.size() - offset;
  if (offset % 4 || size % 4 || offset + size > buffer.size())
    throw VulkanError("fill of \"" + buffer.name() + "\": range [" + std::to_string(offset) + ", " +
                      std::to_string(offset + size) + ") is unaligned or past its size " +
                      std::to_string(buffer.size()));
  vkCmdFillBuffer(cmd_, buffer.handle(), offset, size, value);
}

void CommandBatch::copy(const Buffer& src, const Buffer& dst, uint64_t srcOffset,
                        uint64_t dstOffset, uint64_t bytes) {
  if (inStage_)
    stageUsed_.back() = 1;
  if (bytes == 0 || srcOffset + bytes > src.size() || dstOffset + bytes > dst.size())
    throw VulkanError("copy of " + std::to_string(bytes) + " bytes from \"" + src.name() +
                      "\" at " + std::to_string(srcOffset) + " to \"" + dst.name() + "\" at " +
                      std::to_string(dstOffset) + ": past a buffer's size (" +
                      std::to_string(src.size()) + ", " + std::to_string(dst.size()) + ")");
  VkBufferCopy region{srcOffset, dstOffset, bytes};
  vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &region);
}

void CommandBatch::barrier() {
  auto memory = vkStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
  memory.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  memory.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                         VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  VkPipelineStageFlags stages =
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd_, stages, stages, 0, 1, &memory, 0, nullptr, 0, nullptr);
}

VkDescriptorSet CommandBatch::allocateSet(const Program& program) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!pools_.empty()) {
      auto alloc =
          vkStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
      alloc.descriptorPool = pools_.back();
      alloc.descriptorSetCount = 1;
      VkDescriptorSetLayout layout = program.setLayout();
      alloc.pSetLayouts = &layout;
      VkDescriptorSet set = VK_NULL_HANDLE;
      VkResult result = vkAllocateDescriptorSets(ctx_.vkDevice(), &alloc, &set);
      if (result == VK_SUCCESS)
        return set;
      if (result != VK_ERROR_OUT_OF_POOL_MEMORY && result != VK_ERROR_FRAGMENTED_POOL)
        GS_VK_CHECK(result);
    }
    VkDescriptorPoolSize sizes[3] = {
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kDescriptorsPerPool},
        {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kDescriptorsPerPool},
        {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, kDescriptorsPerPool}};
    auto poolInfo =
        vkStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    poolInfo.maxSets = kSetsPerPool;
    poolInfo.poolSizeCount = 3;
    poolInfo.pPoolSizes = sizes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    GS_VK_CHECK(vkCreateDescriptorPool(ctx_.vkDevice(), &poolInfo, nullptr, &pool));
    pools_.push_back(pool);
  }
  throw VulkanError("program \"" + program.name() + "\": cannot allocate a descriptor set");
}

void CommandBatch::dispatch(const Program& program, const Bindings& bindings, const void* push,
                            uint32_t pushBytes, glm::uvec3 threads) {
  if (inStage_)
    stageUsed_.back() = 1;
  if (submitted_)
    throw VulkanError("program \"" + program.name() + "\": dispatch into a submitted batch");
  if (pushBytes != program.pushConstantBytes())
    throw VulkanError("program \"" + program.name() + "\": " + std::to_string(pushBytes) +
                      " push-constant bytes given, the shader takes " +
                      std::to_string(program.pushConstantBytes()));
  const std::vector<uint32_t>& layout = program.bindings();
  if (bindings.size() != layout.size())
    throw VulkanError("program \"" + program.name() + "\": " + std::to_string(bindings.size()) +
                      " bindings given, the shader has " + std::to_string(layout.size()));
  for (size_t b = 0; b < layout.size(); ++b) {
    if (bindings[b].size() != layout[b])
      throw VulkanError("program \"" + program.name() + "\": binding " + std::to_string(b) +
                        " given " + std::to_string(bindings[b].size()) +
                        " buffers, the shader has " + std::to_string(layout[b]));
    for (const BufferView& view : bindings[b]) {
      if (!view.buffer || !*view.buffer)
        throw VulkanError("program \"" + program.name() + "\": binding " + std::to_string(b) +
                          " is an empty buffer");
      if (program.kinds()[b] != DescriptorKind::StorageBuffer) {
        if (!view.buffer->texelView() || view.offset != 0 || view.range != 0)
          throw VulkanError("program \"" + program.name() + "\": binding " + std::to_string(b) +
                            " is a texel buffer: it takes a whole buffer made by "
                            "createTexelBuffer, not \"" +
                            view.buffer->name() + "\"");
        continue;
      }
      uint64_t range = view.range ? view.range : view.buffer->size() - view.offset;
      if (range > ctx_.device().maxStorageBufferRange)
        throw VulkanError("program \"" + program.name() + "\": binding " + std::to_string(b) +
                          " (\"" + view.buffer->name() + "\") covers " + std::to_string(range) +
                          " bytes, over maxStorageBufferRange " +
                          std::to_string(ctx_.device().maxStorageBufferRange));
    }
  }
  glm::uvec3 local = program.localSize();
  glm::uvec3 groups = (threads + local - glm::uvec3(1)) / local;
  for (int a = 0; a < 3; ++a)
    if (groups[a] > ctx_.device().maxComputeWorkGroupCount[a])
      throw VulkanError("program \"" + program.name() + "\": " + std::to_string(groups[a]) +
                        " workgroups along axis " + std::to_string(a) +
                        " exceed the device limit " +
                        std::to_string(ctx_.device().maxComputeWorkGroupCount[a]));
  if (groups.x == 0 || groups.y == 0 || groups.z == 0)
    return;

  // Consecutive dispatches of one program on the same buffers (plane sweeps: thousands) reuse
  // the bound pipeline and descriptor set; only the push constants change.
  std::vector<VkDescriptorBufferInfo> infos;
  std::vector<VkBufferView> texels; // per descriptor as infos; null for storage buffers
  for (size_t b = 0; b < bindings.size(); ++b)
    for (const BufferView& view : bindings[b]) {
      infos.push_back(
          {view.buffer->handle(), view.offset, view.range ? view.range : VK_WHOLE_SIZE});
      texels.push_back(program.kinds()[b] != DescriptorKind::StorageBuffer
                           ? view.buffer->texelView()
                           : VK_NULL_HANDLE);
    }
  auto sameInfo = [](const VkDescriptorBufferInfo& a, const VkDescriptorBufferInfo& b) {
    return a.buffer == b.buffer && a.offset == b.offset && a.range == b.range;
  };
  bool reuse = lastProgram_ == &program && lastInfos_.size() == infos.size() &&
               std::equal(infos.begin(), infos.end(), lastInfos_.begin(), sameInfo) &&
               texels == lastTexels_;
  if (!reuse) {
    VkDescriptorSet set = allocateSet(program);
    std::vector<VkWriteDescriptorSet> writes;
    size_t next = 0;
    for (uint32_t b = 0; b < bindings.size(); ++b) {
      if (bindings[b].empty())
        continue;
      auto write = vkStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
      write.dstSet = set;
      write.dstBinding = b;
      write.descriptorCount = uint32_t(bindings[b].size());
      if (program.kinds()[b] != DescriptorKind::StorageBuffer) {
        write.descriptorType = program.kinds()[b] == DescriptorKind::TexelBuffer
                                   ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                   : VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
        write.pTexelBufferView = texels.data() + next;
      } else {
        write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        write.pBufferInfo = infos.data() + next;
      }
      next += bindings[b].size();
      writes.push_back(write);
    }
    vkUpdateDescriptorSets(ctx_.vkDevice(), uint32_t(writes.size()), writes.data(), 0, nullptr);
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, program.pipeline());
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, program.layout(), 0, 1, &set, 0,
                            nullptr);
    lastProgram_ = &program;
    lastInfos_ = std::move(infos);
    lastTexels_ = std::move(texels);
  }
  if (pushBytes)
    vkCmdPushConstants(cmd_, program.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
  vkCmdDispatch(cmd_, groups.x, groups.y, groups.z);
}

void CommandBatch::beginStage(const std::string& name) {
  if (inStage_)
    throw VulkanError("stage \"" + name + "\" begun inside stage \"" + stageNames_.back() + "\"");
  if (stageNames_.size() >= maxStages_)
    throw VulkanError("stage \"" + name + "\": the batch was created for " +
                      std::to_string(maxStages_) + " stages");
  if (queries_)
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_,
                        2 * uint32_t(stageNames_.size()));
  stageNames_.push_back(name);
  stageUsed_.push_back(0);
  inStage_ = true;
}

void CommandBatch::endStage() {
  if (!inStage_)
    throw VulkanError("endStage without beginStage");
  if (queries_)
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_,
                        2 * uint32_t(stageNames_.size()) - 1);
  inStage_ = false;
}

void CommandBatch::submit() {
  if (submitted_)
    throw VulkanError("command batch submitted twice");
  if (inStage_)
    endStage();
  submitted_ = true;
  GS_VK_CHECK(vkEndCommandBuffer(cmd_));
  auto fenceInfo = vkStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  VkFence fence = VK_NULL_HANDLE;
  GS_VK_CHECK(vkCreateFence(ctx_.vkDevice(), &fenceInfo, nullptr, &fence));
  struct DestroyFence {
    VkDevice device;
    VkFence fence;
    ~DestroyFence() { vkDestroyFence(device, fence, nullptr); }
  } destroy{ctx_.vkDevice(), fence};
  auto submitInfo = vkStruct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  submitInfo.commandBufferCount = 1;
  submitInfo.pCommandBuffers = &cmd_;
  GS_VK_CHECK(vkQueueSubmit(ctx_.queue(), 1, &submitInfo, fence));
  GS_VK_CHECK(vkWaitForFences(ctx_.vkDevice(), 1, &fence, VK_TRUE, UINT64_MAX));
  if (queries_ && !stageNames_.empty()) {
    stamps_.resize(2 * stageNames_.size());
    GS_VK_CHECK(vkGetQueryPoolResults(
        ctx_.vkDevice(), queries_, 0, uint32_t(stamps_.size()), stamps_.size() * sizeof(uint64_t),
        stamps_.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  }
}

std::vector<StageTime> CommandBatch::stageTimes() const {
  std::vector<StageTime> out;
  for (size_t i = 0; i < stageNames_.size(); ++i) {
    double ms = 0.0;
    if (stamps_.size() >= 2 * (i + 1))
      ms = double(stamps_[2 * i + 1] - stamps_[2 * i]) * ctx_.device().timestampPeriodNs * 1e-6;
    if (stageUsed_[i])
      out.push_back({stageNames_[i], ms});
  }
  return out;
}

} // namespace gs::gpu
