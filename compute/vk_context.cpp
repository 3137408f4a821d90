// The Vulkan context: instance, device choice, logical device, buffers and one-shot submits.
#include "vk_context.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace gs::gpu {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
// Synchronization validation leaks a few hundred KB from a module it unloads before exit, which
// LeakSanitizer reports and no suppression can name; so the AddressSanitizer build (CI's second
// run) keeps to core validation, and the plain build (the first run, and users) has both.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSynchronizationValidation = false;
#else
constexpr bool kSynchronizationValidation = true;
#endif
constexpr uint32_t kRequiredApi = VK_API_VERSION_1_2;

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string typeName(VkPhysicalDeviceType type) {
  switch (type) {
  case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
    return "discrete";
  case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
    return "integrated";
  case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
    return "virtual";
  case VK_PHYSICAL_DEVICE_TYPE_CPU:
    return "cpu";
  default:
    return "other";
  }
}

std::string lower(std::string s) {
  for (char& c : s)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool hasInstanceLayer(const char* name) {
  uint32_t count = 0;
  if (vkEnumerateInstanceLayerProperties(&count, nullptr) != VK_SUCCESS)
    return false;
  std::vector<VkLayerProperties> layers(count);
  if (vkEnumerateInstanceLayerProperties(&count, layers.data()) != VK_SUCCESS)
    return false;
  return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) {
    return std::strcmp(l.layerName, name) == 0;
  });
}

bool hasInstanceExtension(const char* name) {
  uint32_t count = 0;
  if (vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr) != VK_SUCCESS)
    return false;
  std::vector<VkExtensionProperties> exts(count);
  if (vkEnumerateInstanceExtensionProperties(nullptr, &count, exts.data()) != VK_SUCCESS)
    return false;
  return std::any_of(exts.begin(), exts.end(), [&](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

// The first queue family with compute (and graphics when asked), or UINT32_MAX.
uint32_t computeFamily(VkPhysicalDevice physical, uint32_t* timestampBits, bool graphics = false) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  for (uint32_t i = 0; i < count; ++i)
    if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) &&
        (!graphics || (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT))) {
      *timestampBits = families[i].timestampValidBits;
      return i;
    }
  return UINT32_MAX;
}

DeviceInfo describe(VkPhysicalDevice physical, uint32_t index) {
  auto maintenance3 = vkStruct<VkPhysicalDeviceMaintenance3Properties>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES);
  auto subgroup = vkStruct<VkPhysicalDeviceSubgroupProperties>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES, &maintenance3);
  auto props = vkStruct<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2,
                                                     &subgroup);
  vkGetPhysicalDeviceProperties(physical, &props.properties);
  bool has11 = props.properties.apiVersion >= VK_API_VERSION_1_1;
  if (has11)
    vkGetPhysicalDeviceProperties2(physical, &props);
  const VkPhysicalDeviceLimits& limits = props.properties.limits;

  DeviceInfo info;
  info.index = index;
  info.name = props.properties.deviceName;
  info.type = typeName(props.properties.deviceType);
  info.apiVersion = versionString(props.properties.apiVersion);
  info.driverVersion = versionString(props.properties.driverVersion);
  info.maxStorageBufferRange = limits.maxStorageBufferRange;
  info.maxTexelBufferElements = limits.maxTexelBufferElements;
  info.minStorageBufferOffsetAlignment = limits.minStorageBufferOffsetAlignment;
  info.maxAllocationSize = has11 ? maintenance3.maxMemoryAllocationSize : 0;
  info.maxComputeWorkGroupInvocations = limits.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i)
    info.maxComputeWorkGroupCount[i] = limits.maxComputeWorkGroupCount[i];
  info.subgroupSize = has11 ? subgroup.subgroupSize : 0;
  info.timestampPeriodNs = limits.timestampPeriod;
  uint32_t timestampBits = 0;
  computeFamily(physical, &timestampBits);
  info.timestamps = timestampBits > 0 && limits.timestampPeriod > 0.0f;

  VkPhysicalDeviceMemoryProperties memory;
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  for (uint32_t i = 0; i < memory.memoryHeapCount; ++i)
    if (memory.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.deviceLocalBytes += memory.memoryHeaps[i].size;

  if (props.properties.apiVersion >= VK_API_VERSION_1_2) {
    auto f12 = vkStruct<VkPhysicalDeviceVulkan12Features>(
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES);
    auto features =
        vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12);
    vkGetPhysicalDeviceFeatures2(physical, &features);
    info.int64Atomics = features.features.shaderInt64 && f12.shaderBufferInt64Atomics;
    info.dynamicBufferIndex = features.features.shaderStorageBufferArrayDynamicIndexing;
  }
  return info;
}

VkBool32 VKAPI_PTR recordMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                 VkDebugUtilsMessageTypeFlagsEXT,
                                 const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<Context::MessageLog*>(user);
  std::string text =
      severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error: " : "warning: ";
  if (data && data->pMessageIdName)
    text += std::string(data->pMessageIdName) + ": ";
  if (data && data->pMessage)
    text += data->pMessage;
  std::lock_guard<std::mutex> lock(log->mutex);
  log->messages.push_back(std::move(text));
  return VK_FALSE;
}

VkDebugUtilsMessengerCreateInfoEXT messengerInfo(Context::MessageLog* log) {
  auto info = vkStruct<VkDebugUtilsMessengerCreateInfoEXT>(
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = recordMessage;
  info.pUserData = log;
  return info;
}

// Creates an instance; on failure returns VK_NULL_HANDLE and sets *whyNot.
VkInstance createInstance(bool validation, bool debugUtils, Context::MessageLog* log,
                          std::string* whyNot, const std::vector<std::string>& extra = {}) {
  auto app = vkStruct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "garmentsketch";
  app.pEngineName = "garmentsketch";
  app.apiVersion = kRequiredApi;
  std::vector<const char*> layers, extensions;
  if (validation)
    layers.push_back(kValidationLayer);
  if (debugUtils)
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  for (const std::string& name : extra)
    extensions.push_back(name.c_str());
  VkDebugUtilsMessengerCreateInfoEXT messenger = messengerInfo(log);
  // With validation, synchronization validation too (missing or wrong barriers between
  // dispatches, copies and draws): VK_EXT_validation_features, which the layer provides.
  const VkValidationFeatureEnableEXT enables[] = {
      VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  auto features = vkStruct<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  if (validation && kSynchronizationValidation) {
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    messenger.pNext = &features;
  }
  auto info = vkStruct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  info.pNext = validation ? &messenger : nullptr; // also reports instance creation itself
  info.pApplicationInfo = &app;
  info.enabledLayerCount = uint32_t(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult result = vkCreateInstance(&info, nullptr, &instance);
  if (result != VK_SUCCESS) {
    if (whyNot)
      *whyNot = "no Vulkan loader/driver: vkCreateInstance failed with " + vkResultName(result);
    return VK_NULL_HANDLE;
  }
  return instance;
}

bool enumerate(VkInstance instance, std::vector<VkPhysicalDevice>* devices, std::string* whyNot) {
  uint32_t count = 0;
  VkResult result = vkEnumeratePhysicalDevices(instance, &count, nullptr);
  if (result == VK_SUCCESS && count > 0) {
    devices->resize(count);
    result = vkEnumeratePhysicalDevices(instance, &count, devices->data());
    devices->resize(count);
  }
  if (result != VK_SUCCESS && result != VK_INCOMPLETE) {
    if (whyNot)
      *whyNot =
          "no Vulkan loader/driver: vkEnumeratePhysicalDevices failed with " + vkResultName(result);
    return false;
  }
  if (devices->empty()) {
    if (whyNot)
      *whyNot = "no Vulkan loader/driver: the loader reports no physical device";
    return false;
  }
  return true;
}

// Why `info` cannot run our compute stages (or, with options.graphics and deviceExtensions, draw)
// at all, or empty.
std::string unusable(VkPhysicalDevice physical, const VkPhysicalDeviceProperties& props,
                     const ContextOptions& options) {
  uint32_t bits = 0;
  if (props.apiVersion < kRequiredApi)
    return "Vulkan " + versionString(props.apiVersion) + " is below the required 1.2";
  if (computeFamily(physical, &bits) == UINT32_MAX)
    return "no compute queue";
  if (options.graphics && computeFamily(physical, &bits, true) == UINT32_MAX)
    return "no queue family with both graphics and compute";
  if (!options.deviceExtensions.empty()) {
    uint32_t count = 0;
    std::vector<VkExtensionProperties> exts;
    if (vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, nullptr) == VK_SUCCESS) {
      exts.resize(count);
      if (vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, exts.data()) !=
          VK_SUCCESS)
        exts.clear();
    }
    for (const std::string& name : options.deviceExtensions)
      if (std::none_of(exts.begin(), exts.end(),
                       [&](const VkExtensionProperties& e) { return name == e.extensionName; }))
        return "lacks the device extension " + name;
  }
  return {};
}

} // namespace

std::vector<DeviceInfo> listDevices(std::string* error) {
  VkInstance instance = createInstance(false, false, nullptr, error);
  if (!instance)
    return {};
  std::vector<VkPhysicalDevice> physical;
  std::vector<DeviceInfo> result;
  if (enumerate(instance, &physical, error))
    for (uint32_t i = 0; i < physical.size(); ++i)
      result.push_back(describe(physical[i], i));
  vkDestroyInstance(instance, nullptr);
  return result;
}

std::unique_ptr<Context> Context::create(const ContextOptions& options, std::string* whyNot) {
  std::unique_ptr<Context> ctx(new Context());
  ctx->log_ = std::make_unique<MessageLog>();
  if (options.validation && !hasInstanceLayer(kValidationLayer)) {
    if (whyNot)
      *whyNot = std::string("validation requested but ") + kValidationLayer + " is not installed";
    return nullptr;
  }
  bool debugUtils = hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (options.validation && !debugUtils) {
    if (whyNot)
      *whyNot = "validation requested but VK_EXT_debug_utils is not available";
    return nullptr;
  }
  for (const std::string& name : options.instanceExtensions)
    if (!hasInstanceExtension(name.c_str())) {
      if (whyNot)
        *whyNot = "no window-system support: the instance extension " + name + " is missing";
      return nullptr;
    }
  ctx->instance_ = createInstance(options.validation, debugUtils, ctx->log_.get(), whyNot,
                                  options.instanceExtensions);
  if (!ctx->instance_)
    return nullptr;
  if (options.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx->instance_, "vkCreateDebugUtilsMessengerEXT"));
    VkDebugUtilsMessengerCreateInfoEXT info = messengerInfo(ctx->log_.get());
    if (!create)
      throw VulkanError(
          "vkCreateDebugUtilsMessengerEXT is missing although VK_EXT_debug_utils is on");
    GS_VK_CHECK(create(ctx->instance_, &info, nullptr, &ctx->messenger_));
  }
  if (debugUtils)
    ctx->setObjectName_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetInstanceProcAddr(ctx->instance_, "vkSetDebugUtilsObjectNameEXT"));

  std::vector<VkPhysicalDevice> physical;
  if (!enumerate(ctx->instance_, &physical, whyNot))
    return nullptr;

  // Choose: an explicit name or index first, else discrete > integrated > (software if allowed).
  std::string wanted = options.device;
  if (wanted.empty())
    if (const char* env = std::getenv("GARMENTSKETCH_DEVICE"))
      wanted = env;
  int chosen = -1;
  std::string rejected;
  auto reject = [&](const std::string& name, const std::string& why) {
    rejected += (rejected.empty() ? "" : "; ") + name + " " + why;
  };
  if (!wanted.empty()) {
    bool isIndex = std::all_of(wanted.begin(), wanted.end(),
                               [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
    for (uint32_t i = 0; i < physical.size() && chosen < 0; ++i) {
      VkPhysicalDeviceProperties props;
      vkGetPhysicalDeviceProperties(physical[i], &props);
      bool match = isIndex ? std::stoul(wanted) == i
                           : lower(props.deviceName).find(lower(wanted)) != std::string::npos;
      if (!match) {
        reject(props.deviceName, "does not match device \"" + wanted + "\"");
        continue;
      }
      if (std::string why = unusable(physical[i], props, options); !why.empty())
        reject(props.deviceName, "matches but is unusable: " + why);
      else
        chosen = int(i);
    }
  } else {
    int best = -1, bestRank = 0;
    for (uint32_t i = 0; i < physical.size(); ++i) {
      VkPhysicalDeviceProperties props;
      vkGetPhysicalDeviceProperties(physical[i], &props);
      if (std::string why = unusable(physical[i], props, options); !why.empty()) {
        reject(props.deviceName, "is unusable: " + why);
        continue;
      }
      int rank = 0;
      if (props.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)
        rank = 3;
      else if (props.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU)
        rank = 2;
      else if (options.allowSoftware)
        rank = 1;
      else
        reject(props.deviceName, "is a software device (" + typeName(props.deviceType) + ")");
      if (rank > bestRank) {
        best = int(i);
        bestRank = rank;
      }
    }
    chosen = best;
  }
  if (chosen < 0) {
    if (whyNot)
      *whyNot = (wanted.empty() ? "no hardware GPU: " : "no device matches \"" + wanted + "\": ") +
                rejected +
                (wanted.empty() && !options.allowSoftware ? "; use --gpu to run Vulkan on it anyway"
                                                          : "");
    return nullptr;
  }

  ctx->physical_ = physical[size_t(chosen)];
  ctx->info_ = describe(ctx->physical_, uint32_t(chosen));
  vkGetPhysicalDeviceMemoryProperties(ctx->physical_, &ctx->memory_);
  uint32_t timestampBits = 0;
  ctx->queueFamily_ = computeFamily(ctx->physical_, &timestampBits, options.graphics);

  // Enable only what the stages use and the device has; stages check DeviceInfo before relying
  // on an optional feature.
  auto have12 = vkStruct<VkPhysicalDeviceVulkan12Features>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES);
  auto have =
      vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &have12);
  vkGetPhysicalDeviceFeatures2(ctx->physical_, &have);
  auto want12 = vkStruct<VkPhysicalDeviceVulkan12Features>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES);
  want12.shaderBufferInt64Atomics = have12.shaderBufferInt64Atomics;
  want12.hostQueryReset = have12.hostQueryReset;
  auto want =
      vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &want12);
  want.features.shaderInt64 = have.features.shaderInt64;
  want.features.shaderStorageBufferArrayDynamicIndexing =
      have.features.shaderStorageBufferArrayDynamicIndexing;

  float priority = 1.0f;
  auto queueInfo = vkStruct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  queueInfo.queueFamilyIndex = ctx->queueFamily_;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  auto deviceInfo = vkStruct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &want);
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  std::vector<const char*> deviceExtensions;
  for (const std::string& name : options.deviceExtensions)
    deviceExtensions.push_back(name.c_str());
  deviceInfo.enabledExtensionCount = uint32_t(deviceExtensions.size());
  deviceInfo.ppEnabledExtensionNames = deviceExtensions.data();
  GS_VK_CHECK(vkCreateDevice(ctx->physical_, &deviceInfo, nullptr, &ctx->device_));
  vkGetDeviceQueue(ctx->device_, ctx->queueFamily_, 0, &ctx->queue_);

  auto poolInfo = vkStruct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = ctx->queueFamily_;
  GS_VK_CHECK(vkCreateCommandPool(ctx->device_, &poolInfo, nullptr, &ctx->commandPool_));
  return ctx;
}

Context::Context(Context&& other) noexcept
    : instance_(std::exchange(other.instance_, VK_NULL_HANDLE)),
      messenger_(std::exchange(other.messenger_, VK_NULL_HANDLE)),
      physical_(std::exchange(other.physical_, VK_NULL_HANDLE)),
      device_(std::exchange(other.device_, VK_NULL_HANDLE)),
      queue_(std::exchange(other.queue_, VK_NULL_HANDLE)), queueFamily_(other.queueFamily_),
      commandPool_(std::exchange(other.commandPool_, VK_NULL_HANDLE)), memory_(other.memory_),
      setObjectName_(other.setObjectName_), info_(std::move(other.info_)),
      log_(std::move(other.log_)) {}

Context::~Context() {
  if (device_) {
    vkDeviceWaitIdle(device_); // a destructor cannot throw; nothing useful to do on failure
    vkDestroyCommandPool(device_, commandPool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy)
      destroy(instance_, messenger_, nullptr);
  }
  if (instance_)
    vkDestroyInstance(instance_, nullptr);
}

std::vector<std::string> Context::validationMessages() const {
  if (!log_)
    return {};
  std::lock_guard<std::mutex> lock(log_->mutex);
  return log_->messages;
}

void Context::clearValidationMessages() {
  if (!log_)
    return;
  std::lock_guard<std::mutex> lock(log_->mutex);
  log_->messages.clear();
}

void Context::setName(VkObjectType type, uint64_t handle, const std::string& name) const {
  if (!setObjectName_ || name.empty())
    return;
  auto info =
      vkStruct<VkDebugUtilsObjectNameInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT);
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = name.c_str();
  GS_VK_CHECK(setObjectName_(device_, &info));
}

uint32_t Context::findMemoryType(uint32_t typeBits, MemoryKind kind, bool* hostVisible) const {
  const VkMemoryPropertyFlags mappable =
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  // Preference lists, best first.
  std::vector<VkMemoryPropertyFlags> wanted;
  if (kind == MemoryKind::DeviceLocal)
    wanted = {VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | mappable, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
              0};
  else
    wanted = {mappable | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, mappable};
  for (VkMemoryPropertyFlags flags : wanted)
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
      if ((typeBits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & flags) == flags) {
        *hostVisible = (memory_.memoryTypes[i].propertyFlags & mappable) == mappable;
        return i;
      }
  throw VulkanError("no memory type fits (type bits 0x" + std::to_string(typeBits) + ")");
}

Buffer Context::createBuffer(uint64_t bytes, MemoryKind kind, const std::string& name) {
  return createBuffer(bytes, kind, name, 0);
}

Buffer Context::createBuffer(uint64_t bytes, MemoryKind kind, const std::string& name,
                             VkBufferUsageFlags extraUsage) {
  if (bytes == 0)
    throw VulkanError("buffer \"" + name + "\": size 0");
  if (info_.maxAllocationSize && bytes > info_.maxAllocationSize)
    throw VulkanError("buffer \"" + name + "\": " + std::to_string(bytes) +
                      " bytes exceed the device's maxMemoryAllocationSize " +
                      std::to_string(info_.maxAllocationSize));
  Buffer buffer;
  buffer.device_ = device_;
  buffer.size_ = bytes;
  buffer.name_ = name;
  auto info = vkStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = bytes;
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
               VK_BUFFER_USAGE_TRANSFER_DST_BIT | extraUsage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  GS_VK_CHECK(vkCreateBuffer(device_, &info, nullptr, &buffer.buffer_));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, buffer.buffer_, &req);
  bool hostVisible = false;
  auto alloc = vkStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = findMemoryType(req.memoryTypeBits, kind, &hostVisible);
  GS_VK_CHECK(vkAllocateMemory(device_, &alloc, nullptr, &buffer.memory_));
  GS_VK_CHECK(vkBindBufferMemory(device_, buffer.buffer_, buffer.memory_, 0));
  if (hostVisible)
    GS_VK_CHECK(vkMapMemory(device_, buffer.memory_, 0, VK_WHOLE_SIZE, 0, &buffer.mapped_));
  setName(VK_OBJECT_TYPE_BUFFER, uint64_t(buffer.buffer_), name);
  return buffer;
}

Buffer Context::createTexelBuffer(uint64_t bytes, MemoryKind kind, const std::string& name,
                                  VkFormat format) {
  if (format != VK_FORMAT_R32G32B32A32_SFLOAT && format != VK_FORMAT_R32G32_UINT &&
      format != VK_FORMAT_R32_SFLOAT && format != VK_FORMAT_R32_UINT)
    throw VulkanError("buffer \"" + name + "\": texel format " + std::to_string(int(format)) +
                      " is not RGBA32F, RG32UI, R32F or R32UI");
  const bool oneWord = format == VK_FORMAT_R32_SFLOAT || format == VK_FORMAT_R32_UINT;
  const uint64_t texel = format == VK_FORMAT_R32G32_UINT ? 8 : oneWord ? 4 : 16;
  if (bytes % texel != 0 || bytes / texel > info_.maxTexelBufferElements)
    throw VulkanError("buffer \"" + name + "\": " + std::to_string(bytes) +
                      " bytes is not a whole number of " + std::to_string(texel) +
                      "-byte texels within the device's " +
                      std::to_string(info_.maxTexelBufferElements) + " (maxTexelBufferElements)");
  Buffer buffer = createBuffer(bytes, kind, name,
                               VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                   VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT);
  auto info = vkStruct<VkBufferViewCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO);
  info.buffer = buffer.buffer_;
  info.format = format;
  info.offset = 0;
  info.range = VK_WHOLE_SIZE;
  GS_VK_CHECK(vkCreateBufferView(device_, &info, nullptr, &buffer.view_));
  setName(VK_OBJECT_TYPE_BUFFER_VIEW, uint64_t(buffer.view_), name);
  return buffer;
}

void Context::upload(Buffer& buffer, const void* data, uint64_t bytes, uint64_t offset) {
  if (bytes == 0)
    return;
  if (offset + bytes > buffer.size())
    throw VulkanError("upload to \"" + buffer.name() + "\": bytes [" + std::to_string(offset) +
                      ", " + std::to_string(offset + bytes) + ") past its size " +
                      std::to_string(buffer.size()));
  if (buffer.mapped()) {
    std::memcpy(static_cast<char*>(buffer.mapped()) + offset, data, bytes);
    return;
  }
  Buffer staging = createBuffer(bytes, MemoryKind::HostVisible, buffer.name() + " upload");
  std::memcpy(staging.mapped(), data, bytes);
  submitNow([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), buffer.handle(), 1, &region);
  });
}

void Context::readback(const Buffer& buffer, void* data, uint64_t bytes, uint64_t offset) {
  if (bytes == 0)
    return;
  if (offset + bytes > buffer.size())
    throw VulkanError("readback from \"" + buffer.name() + "\": bytes [" + std::to_string(offset) +
                      ", " + std::to_string(offset + bytes) + ") past its size " +
                      std::to_string(buffer.size()));
  if (buffer.mapped()) {
    std::memcpy(data, static_cast<const char*>(buffer.mapped()) + offset, bytes);
    return;
  }
  Buffer staging = createBuffer(bytes, MemoryKind::HostVisible, buffer.name() + " readback");
  submitNow([&](VkCommandBuffer cmd) {
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cmd, buffer.handle(), staging.handle(), 1, &region);
  });
  std::memcpy(data, staging.mapped(), bytes);
}

VkCommandBuffer Context::beginOneShot() {
  auto alloc =
      vkStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  alloc.commandPool = commandPool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  GS_VK_CHECK(vkAllocateCommandBuffers(device_, &alloc, &cmd));
  auto begin = vkStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VkResult result = vkBeginCommandBuffer(cmd, &begin);
  if (result != VK_SUCCESS) {
    vkFreeCommandBuffers(device_, commandPool_, 1, &cmd);
    GS_VK_CHECK(result);
  }
  return cmd;
}

void Context::abandonOneShot(VkCommandBuffer cmd) {
  vkFreeCommandBuffers(device_, commandPool_, 1, &cmd);
}

void Context::endOneShot(VkCommandBuffer cmd) {
  struct Free {
    Context* ctx;
    VkCommandBuffer cmd;
    ~Free() { ctx->abandonOneShot(cmd); }
  } release{this, cmd};
  GS_VK_CHECK(vkEndCommandBuffer(cmd));
  auto fenceInfo = vkStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  VkFence fence = VK_NULL_HANDLE;
  GS_VK_CHECK(vkCreateFence(device_, &fenceInfo, nullptr, &fence));
  struct DestroyFence {
    VkDevice device;
    VkFence fence;
    ~DestroyFence() { vkDestroyFence(device, fence, nullptr); }
  } destroyFence{device_, fence};
  auto submit = vkStruct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  GS_VK_CHECK(vkQueueSubmit(queue_, 1, &submit, fence));
  GS_VK_CHECK(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX));
}

// ---- Buffer ----------------------------------------------------------------------------------

Buffer::Buffer(Buffer&& other) noexcept {
  *this = std::move(other);
}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(other.memory_, VK_NULL_HANDLE);
    view_ = std::exchange(other.view_, VK_NULL_HANDLE);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, nullptr);
    name_ = std::move(other.name_);
  }
  return *this;
}

Buffer::~Buffer() {
  release();
}

void Buffer::release() {
  if (!device_)
    return;
  if (view_)
    vkDestroyBufferView(device_, view_, nullptr);
  if (buffer_)
    vkDestroyBuffer(device_, buffer_, nullptr);
  if (memory_)
    vkFreeMemory(device_, memory_, nullptr); // unmaps implicitly
  device_ = VK_NULL_HANDLE;
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  view_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
  size_ = 0;
}

void ensureDeviceBuffer(Context& ctx, Buffer& buffer, uint64_t bytes, const std::string& name) {
  bytes = std::max<uint64_t>(bytes, 16);
  if (!buffer || buffer.size() < bytes)
    buffer = ctx.createBuffer(bytes, MemoryKind::DeviceLocal, name);
}

void ensureTexelBuffer(Context& ctx, Buffer& buffer, uint64_t bytes, const std::string& name,
                       VkFormat format) {
  bytes = std::max<uint64_t>(bytes, 16);
  if (!buffer || buffer.size() < bytes)
    buffer = ctx.createTexelBuffer(bytes, MemoryKind::DeviceLocal, name, format);
}

} // namespace gs::gpu
