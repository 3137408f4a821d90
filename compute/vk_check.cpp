#include "vk_check.h"

#include <cstring>

namespace gs::gpu {

std::string vkResultName(VkResult result) {
  switch (result) {
#define GS_RESULT_CASE(name)                                                                       \
  case name:                                                                                       \
    return #name;
    GS_RESULT_CASE(VK_SUCCESS)
    GS_RESULT_CASE(VK_NOT_READY)
    GS_RESULT_CASE(VK_TIMEOUT)
    GS_RESULT_CASE(VK_EVENT_SET)
    GS_RESULT_CASE(VK_EVENT_RESET)
    GS_RESULT_CASE(VK_INCOMPLETE)
    GS_RESULT_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    GS_RESULT_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    GS_RESULT_CASE(VK_ERROR_INITIALIZATION_FAILED)
    GS_RESULT_CASE(VK_ERROR_DEVICE_LOST)
    GS_RESULT_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    GS_RESULT_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    GS_RESULT_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    GS_RESULT_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    GS_RESULT_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    GS_RESULT_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    GS_RESULT_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    GS_RESULT_CASE(VK_ERROR_FRAGMENTED_POOL)
    GS_RESULT_CASE(VK_ERROR_UNKNOWN)
    GS_RESULT_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    GS_RESULT_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    GS_RESULT_CASE(VK_ERROR_FRAGMENTATION)
    GS_RESULT_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    GS_RESULT_CASE(VK_PIPELINE_COMPILE_REQUIRED)
    GS_RESULT_CASE(VK_ERROR_SURFACE_LOST_KHR)
    GS_RESULT_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    GS_RESULT_CASE(VK_SUBOPTIMAL_KHR)
    GS_RESULT_CASE(VK_ERROR_OUT_OF_DATE_KHR)
    GS_RESULT_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
    GS_RESULT_CASE(VK_ERROR_INVALID_SHADER_NV)
#undef GS_RESULT_CASE
  default:
    return "VkResult(" + std::to_string(int(result)) + ")";
  }
}

void checkVkResult(VkResult result, const char* call, const char* file, int line) {
  if (result == VK_SUCCESS)
    return;
  const char* slash = std::strrchr(file, '/');
  std::string where = std::string(slash ? slash + 1 : file) + ":" + std::to_string(line);
  // Keep the call name short: "vkCreateBuffer(device, ...)" -> "vkCreateBuffer".
  std::string name(call);
  if (size_t paren = name.find('('); paren != std::string::npos)
    name.resize(paren);
  throw VulkanError(name + " failed with " + vkResultName(result) + " (" + where + ")", result);
}

} // namespace gs::gpu
