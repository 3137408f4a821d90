#pragma once
// The Vulkan runtime: device discovery, the Context that owns a logical device, and buffers.
//
// Ownership: a Context owns the instance, the device, its queue and a command pool; Buffers and
// Programs (vk_program.h) are move-only owners created from a Context and must be destroyed
// before it. There is no global device: every GPU stage takes a Context&. Every VkResult is
// checked (vk_check.h); a failed call throws VulkanError.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk_check.h"

namespace gs::gpu {

struct ContextOptions {
  bool allowSoftware = false; // accept a CPU or virtual device (lavapipe) when no GPU is found
  bool validation = false;    // enable VK_LAYER_KHRONOS_validation and record its messages
  // A device name substring (case-insensitive) or an index into listDevices(); when empty the
  // environment variable GARMENTSKETCH_DEVICE is used. An explicit choice overrides the type rules
  // (a software device named here is used even without allowSoftware).
  std::string device;
  // For a context that also draws (the viewer): instance extensions to enable (the window
  // system's surface extensions, e.g. from glfwGetRequiredInstanceExtensions), device extensions
  // every accepted device must have (VK_KHR_swapchain), and a queue family with graphics as well
  // as compute. A device lacking any of them is rejected, and the rejection names what it lacks.
  std::vector<std::string> instanceExtensions;
  std::vector<std::string> deviceExtensions;
  bool graphics = false;
};

struct DeviceInfo {
  uint32_t index = 0; // position in vkEnumeratePhysicalDevices order
  std::string name;
  std::string type; // "discrete", "integrated", "virtual", "cpu" or "other"
  std::string apiVersion, driverVersion;
  uint64_t maxStorageBufferRange = 0;  // bytes one storage-buffer binding may cover
  uint64_t maxTexelBufferElements = 0; // texels one texel buffer view may cover
  uint64_t minStorageBufferOffsetAlignment = 0;
  uint64_t maxAllocationSize = 0; // bytes one allocation may have, 0 if unknown
  uint64_t deviceLocalBytes = 0;  // sum of the device-local heaps
  uint32_t maxComputeWorkGroupInvocations = 0;
  uint32_t maxComputeWorkGroupCount[3] = {0, 0, 0};
  uint32_t subgroupSize = 0;
  float timestampPeriodNs = 0.0f;
  bool timestamps = false;         // the compute queue can write timestamps
  bool int64Atomics = false;       // shaderInt64 + shaderBufferInt64Atomics
  bool dynamicBufferIndex = false; // shaderStorageBufferArrayDynamicIndexing
};

// Every physical device the loader reports. On failure (no loader or driver) returns an empty
// list and sets *error (when non-null) to a one-line reason.
std::vector<DeviceInfo> listDevices(std::string* error);

enum class MemoryKind {
  DeviceLocal, // fastest for the GPU; mapped directly when the device-local memory is also
               // host visible (integrated GPUs, lavapipe), else reached through staging copies
  HostVisible, // mapped, coherent; for staging and small parameter blocks
};

class Context;

// A VkBuffer with its own memory allocation. Usage is always storage + transfer source and
// destination. Move-only; destroys its handles when it goes.
class Buffer {
public:
  Buffer() = default;
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer();

  VkBuffer handle() const { return buffer_; }
  uint64_t size() const { return size_; }
  const std::string& name() const { return name_; }
  // Host pointer to the whole buffer when its memory is host visible, else null.
  void* mapped() const { return mapped_; }
  // The whole buffer as texels, for uniform texel buffer bindings; null unless the buffer was
  // made by Context::createTexelBuffer.
  VkBufferView texelView() const { return view_; }
  explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

private:
  friend class Context;
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkBufferView view_ = VK_NULL_HANDLE;
  uint64_t size_ = 0;
  void* mapped_ = nullptr;
  std::string name_;
};

class Context {
public:
  // The context on the device chosen by options: with options.device (or GARMENTSKETCH_DEVICE)
  // the named one, else the first discrete GPU, else the first integrated one, else (only with
  // allowSoftware) a CPU or virtual device. Returns null and sets *whyNot to one line when no
  // device fits, naming why each was rejected, or starting "no Vulkan loader/driver: " when
  // Vulkan itself is unavailable. Throws VulkanError if a chosen device then fails to start.
  static std::unique_ptr<Context> create(const ContextOptions& options, std::string* whyNot);

  Context(Context&& other) noexcept;
  Context& operator=(Context&&) = delete;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  const DeviceInfo& device() const { return info_; }
  // Validation-layer warnings and errors recorded so far (empty without validation).
  std::vector<std::string> validationMessages() const;
  void clearValidationMessages();

  // A buffer of `bytes` (> 0, <= maxAllocationSize) named `name` in debuggers and errors.
  Buffer createBuffer(uint64_t bytes, MemoryKind kind, const std::string& name);
  // A buffer that shaders may also bind as a texel buffer (textureBuffer + texelFetch, or
  // imageBuffer + imageLoad) of `format` texels (RGBA32F, RG32UI or R32F), as well as a storage
  // buffer. On lavapipe every storage-buffer load runs lane by lane, component by component
  // (Mesa's emit_load_mem), while a texel fetch or image load serves all lanes at once: for
  // data read at lane-varying indices (triangles, grid neighbours) this measured 2.5x fewer
  // instructions per vec4 row. bytes must be a whole number of texels, at most
  // maxTexelBufferElements of them.
  Buffer createTexelBuffer(uint64_t bytes, MemoryKind kind, const std::string& name,
                           VkFormat format = VK_FORMAT_R32G32B32A32_SFLOAT);
  // The same with usage flags added to storage + transfer (e.g. VK_BUFFER_USAGE_INDEX_BUFFER_BIT
  // for the viewer's index buffers).
  Buffer createBuffer(uint64_t bytes, MemoryKind kind, const std::string& name,
                      VkBufferUsageFlags extraUsage);
  // Copies host data into / out of buffer[offset, offset + bytes); direct memcpy when mapped,
  // else through a temporary staging buffer and one submitted copy. Blocks until done.
  void upload(Buffer& buffer, const void* data, uint64_t bytes, uint64_t offset = 0);
  void readback(const Buffer& buffer, void* data, uint64_t bytes, uint64_t offset = 0);
  // Runs `record` on a fresh primary command buffer, submits it once and waits.
  template <typename Record>
  void submitNow(const Record& record) {
    VkCommandBuffer cmd = beginOneShot();
    try {
      record(cmd);
    } catch (...) {
      abandonOneShot(cmd);
      throw;
    }
    endOneShot(cmd);
  }

  // Attaches a debug name to a handle when VK_EXT_debug_utils is on (no-op otherwise).
  void setName(VkObjectType type, uint64_t handle, const std::string& name) const;

  VkInstance vkInstance() const { return instance_; }
  VkPhysicalDevice vkPhysicalDevice() const { return physical_; }
  VkDevice vkDevice() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }
  VkCommandPool commandPool() const { return commandPool_; }

  struct MessageLog {
    std::mutex mutex;
    std::vector<std::string> messages;
  };

private:
  Context() = default;
  VkCommandBuffer beginOneShot();
  void endOneShot(VkCommandBuffer cmd);
  void abandonOneShot(VkCommandBuffer cmd);
  uint32_t findMemoryType(uint32_t typeBits, MemoryKind kind, bool* hostVisible) const;

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queueFamily_ = 0;
  VkCommandPool commandPool_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  PFN_vkSetDebugUtilsObjectNameEXT setObjectName_ = nullptr;
  DeviceInfo info_;
  std::unique_ptr<MessageLog> log_; // stable address: the messenger's user data
};

// `buffer` made a device-local buffer of at least `bytes` (16 at least), reallocated only when it
// must grow, so that regeneration after regeneration reuses it (on a software device such as
// lavapipe device memory is host memory: a fresh buffer's pages fault in under the first pass).
void ensureDeviceBuffer(Context& ctx, Buffer& buffer, uint64_t bytes, const std::string& name);
// The same for a texel buffer of `format` (Context::createTexelBuffer).
void ensureTexelBuffer(Context& ctx, Buffer& buffer, uint64_t bytes, const std::string& name,
                       VkFormat format);

} // namespace gs::gpu
