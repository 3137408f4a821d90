#pragma once
// VkResult checking for the Vulkan runtime. Every call that returns a VkResult goes through
// GS_VK_CHECK in every build type; a failure throws VulkanError naming the call, the file:line and
// the result, e.g. "vkCreateBuffer failed with VK_ERROR_OUT_OF_DEVICE_MEMORY (vk_buffer.cpp:42)".
#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace gs::gpu {

// A Vulkan call failed or the device cannot do what was asked (a limit, a missing feature).
// result() is VK_SUCCESS for failures that are not a VkResult (e.g. a limit check).
class VulkanError : public std::runtime_error {
public:
  VulkanError(const std::string& message, VkResult result = VK_SUCCESS)
      : std::runtime_error(message), result_(result) {}
  VkResult result() const { return result_; }

private:
  VkResult result_;
};

// "VK_ERROR_OUT_OF_DEVICE_MEMORY", or "VkResult(<number>)" for values this build does not know.
std::string vkResultName(VkResult result);

// A zeroed Vulkan struct with its sType (and pNext) set, e.g.
// `auto info = vkStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);`.
template <typename T>
T vkStruct(VkStructureType type, void* next = nullptr) {
  T value{};
  value.sType = type;
  value.pNext = next;
  return value;
}

// Throws VulkanError("<call> failed with <result name> (<file>:<line>)") unless result is
// VK_SUCCESS. Other non-error codes (VK_INCOMPLETE, VK_TIMEOUT...) count as failure too: callers
// that expect them test the result themselves.
void checkVkResult(VkResult result, const char* call, const char* file, int line);

} // namespace gs::gpu

#define GS_VK_CHECK(call) ::gs::gpu::checkVkResult((call), #call, __FILE__, __LINE__)
