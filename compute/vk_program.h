#pragma once
// Compute programs and batched command recording.
//
// A Program is one compute shader turned into a pipeline in one call, from SPIR-V embedded at
// build time (cmake/Shaders.cmake). Its layout is descriptor set 0 holding bindings 0..N-1, each
// a storage buffer or an array of them, or a uniform or storage texel buffer (a `textureBuffer`
// or `imageBuffer`, bound to a whole buffer made by Context::createTexelBuffer; no arrays of
// them: lavapipe cannot index those), plus one push-constant block; creation reflects
// the SPIR-V (which also tells each binding's kind) and throws if the declared bindings, array
// sizes or push-constant size disagree with the shader. Variants are specialization constants
// (constant_id 0, 1, ...).
//
// A CommandBatch records fills, dispatches, barriers and timestamped stages into ONE command
// buffer that is submitted once. Dispatches take thread counts; the batch does the ceiling
// division by the shader's local size, and every shader guards each axis.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "vk_context.h"

namespace gs::gpu {

enum class DescriptorKind : uint8_t {
  StorageBuffer,
  TexelBuffer,       // uniform texel buffer (textureBuffer)
  StorageTexelBuffer // storage texel buffer (imageBuffer)
};

struct ProgramDesc {
  std::string name; // debug name, used in errors
  const uint32_t* spirv = nullptr;
  size_t spirvBytes = 0;
  // descriptorCount of each binding 0..N-1 in set 0: 1 for a plain storage buffer, n for an
  // array of n buffers.
  std::vector<uint32_t> bindings;
  uint32_t pushConstantBytes = 0;
  std::vector<uint32_t> specialization; // values of constant_id 0, 1, ... (32-bit each)
};

class Program {
public:
  Program() = default;
  Program(Context& ctx, const ProgramDesc& desc);
  Program(Program&& other) noexcept;
  Program& operator=(Program&& other) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  ~Program();

  const std::string& name() const { return name_; }
  glm::uvec3 localSize() const { return localSize_; }
  const std::vector<uint32_t>& bindings() const { return bindings_; }
  const std::vector<DescriptorKind>& kinds() const { return kinds_; } // per binding
  uint32_t pushConstantBytes() const { return pushConstantBytes_; }
  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout setLayout() const { return setLayout_; }

private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::string name_;
  glm::uvec3 localSize_{1};
  std::vector<uint32_t> bindings_;
  std::vector<DescriptorKind> kinds_;
  uint32_t pushConstantBytes_ = 0;
};

// What a shader declares, read from its SPIR-V (exposed for tests).
struct ShaderReflection {
  glm::uvec3 localSize{0};
  std::vector<uint32_t> bindings;    // descriptorCount per binding number in set 0 (0 = unused)
  std::vector<DescriptorKind> kinds; // per binding number, as bindings
  uint32_t pushConstantBytes = 0;    // end of the last push-constant member, 0 if none
};
// Throws VulkanError naming `name` if the words are not a compute module this parser handles.
ShaderReflection reflectSpirv(const uint32_t* words, size_t bytes, const std::string& name);

// One buffer range bound to one descriptor: [offset, offset + range) of buffer (range 0 = all).
struct BufferView {
  const Buffer* buffer = nullptr;
  uint64_t offset = 0;
  uint64_t range = 0;
  BufferView() = default;
  BufferView(const Buffer& b, uint64_t off = 0, uint64_t r = 0)
      : buffer(&b), offset(off), range(r) {}
};
// Per binding, its descriptors (one for a plain binding, n for an array binding).
using Bindings = std::vector<std::vector<BufferView>>;

struct StageTime {
  std::string name;
  double ms = 0.0;
};

class CommandBatch {
public:
  // maxStages bounds the timestamped stages (beginStage calls) this batch may record.
  explicit CommandBatch(Context& ctx, uint32_t maxStages = 32);
  CommandBatch(const CommandBatch&) = delete;
  CommandBatch& operator=(const CommandBatch&) = delete;
  ~CommandBatch();

  // Fills buffer[offset, offset + bytes) (bytes 0 = to the end) with a repeated 32-bit value.
  void fill(const Buffer& buffer, uint32_t value, uint64_t offset = 0, uint64_t bytes = 0);
  // Copies src[srcOffset, srcOffset + bytes) to dst at dstOffset (device to device). Throws
  // VulkanError for a range past either buffer's size or a zero size.
  void copy(const Buffer& src, const Buffer& dst, uint64_t srcOffset, uint64_t dstOffset,
            uint64_t bytes);
  // A full compute+transfer memory barrier: every write recorded before is visible after.
  void barrier();
  // Dispatches enough workgroups to cover `threads` (each axis rounded up to the local size).
  // Throws VulkanError if bindings or push-constant size do not match the program, or the
  // workgroup count passes the device limit. A zero thread count records nothing.
  void dispatch(const Program& program, const Bindings& bindings, const void* push,
                uint32_t pushBytes, glm::uvec3 threads);
  template <typename Push>
  void dispatch(const Program& program, const Bindings& bindings, const Push& push,
                glm::uvec3 threads) {
    dispatch(program, bindings, &push, uint32_t(sizeof(Push)), threads);
  }
  // Brackets the commands recorded until endStage() with GPU timestamps (when the device has
  // them); stageTimes() reports each stage that recorded a dispatch, fill or copy, in recording
  // order, after submit() (a stage left empty by the options is not reported).
  void beginStage(const std::string& name);
  void endStage();

  // Ends, submits and waits. A batch is submitted once.
  void submit();
  std::vector<StageTime> stageTimes() const;
  VkCommandBuffer commandBuffer() const { return cmd_; }

private:
  VkDescriptorSet allocateSet(const Program& program);
  Context& ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> pools_;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  uint32_t maxStages_ = 0;
  std::vector<std::string> stageNames_;
  std::vector<uint8_t> stageUsed_; // 1: a dispatch or fill was recorded in the stage
  bool inStage_ = false;
  bool submitted_ = false;
  std::vector<uint64_t> stamps_;
  const Program* lastProgram_ = nullptr; // what the last dispatch bound
  std::vector<VkDescriptorBufferInfo> lastInfos_;
  std::vector<VkBufferView> lastTexels_;
};

} // namespace gs::gpu
