// The viewer's Vulkan drawing (renderer.h). One swapchain image in flight: the frame's fence is
// waited before drawFrame returns (see renderer.h for why that is the right trade here).
#include "renderer.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "mesh_fragment.spv.h"
#include "mesh_vertex.spv.h"
#include "overlay_fragment.spv.h"
#include "overlay_vertex.spv.h"
#include "viewer_shared.h"

namespace gs::viewer {
namespace {

using gpu::vkStruct;
using gpu::VulkanError;

static_assert(sizeof(gpu::DrawPush) == 96);
static_assert(offsetof(gpu::DrawPush, colour) == 64);
static_assert(offsetof(gpu::DrawPush, eye) == 80);
static_assert(sizeof(DrawVertex) == 32); // two vec4, as the shaders index them

constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

VkShaderModule createModule(VkDevice device, const uint32_t* code, size_t bytes) {
  auto info = vkStruct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
  info.codeSize = bytes;
  info.pCode = code;
  VkShaderModule module = VK_NULL_HANDLE;
  GS_VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &module));
  return module;
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                  VkAccessFlags srcAccess, VkAccessFlags dstAccess, VkPipelineStageFlags srcStage,
                  VkPipelineStageFlags dstStage) {
  auto barrier = vkStruct<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
  barrier.srcAccessMask = srcAccess;
  barrier.dstAccessMask = dstAccess;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image;
  barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &barrier);
}

} // namespace

Renderer::Renderer(gpu::Context& ctx, GLFWwindow* window) : ctx_(ctx), window_(window) {
  VkDevice device = ctx_.vkDevice();
  GS_VK_CHECK(glfwCreateWindowSurface(ctx_.vkInstance(), window_, nullptr, &surface_));
  VkBool32 present = VK_FALSE;
  GS_VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx_.vkPhysicalDevice(), ctx_.queueFamily(),
                                                   surface_, &present));
  if (!present)
    throw VulkanError("viewer: queue family " + std::to_string(ctx_.queueFamily()) + " of " +
                      ctx_.device().name + " cannot present to the window");

  auto semaphoreInfo = vkStruct<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
  GS_VK_CHECK(vkCreateSemaphore(device, &semaphoreInfo, nullptr, &imageReady_));
  auto fenceInfo = vkStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  GS_VK_CHECK(vkCreateFence(device, &fenceInfo, nullptr, &frameDone_));
  auto alloc =
      vkStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  alloc.commandPool = ctx_.commandPool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  GS_VK_CHECK(vkAllocateCommandBuffers(device, &alloc, &cmd_));

  createSwapchain();
  createPipelines();
}

Renderer::~Renderer() {
  VkDevice device = ctx_.vkDevice();
  vkDeviceWaitIdle(device); // a destructor cannot throw; nothing useful to do on failure
  for (MeshSlot& slot : slots_) {
    slot.vertices = {};
    slot.indices = {};
  }
  screenshotBuffer_ = {};
  destroySwapchain();
  vkDestroyPipeline(device, meshOpaque_, nullptr);
  vkDestroyPipeline(device, meshTranslucent_, nullptr);
  vkDestroyPipeline(device, overlay_, nullptr);
  vkDestroyPipelineLayout(device, pipelineLayout_, nullptr);
  vkDestroyDescriptorPool(device, descriptorPool_, nullptr);
  vkDestroyDescriptorSetLayout(device, setLayout_, nullptr);
  vkDestroyRenderPass(device, renderPass_, nullptr);
  vkFreeCommandBuffers(device, ctx_.commandPool(), 1, &cmd_);
  vkDestroyFence(device, frameDone_, nullptr);
  vkDestroySemaphore(device, imageReady_, nullptr);
  vkDestroySwapchainKHR(device, swapchain_, nullptr);
  vkDestroySurfaceKHR(ctx_.vkInstance(), surface_, nullptr);
}

uint32_t Renderer::memoryType(uint32_t bits, VkMemoryPropertyFlags flags) const {
  VkPhysicalDeviceMemoryProperties memory;
  vkGetPhysicalDeviceMemoryProperties(ctx_.vkPhysicalDevice(), &memory);
  for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
    if ((bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & flags) == flags)
      return i;
  throw VulkanError("viewer: no memory type fits the depth image (type bits " +
                    std::to_string(bits) + ")");
}

void Renderer::createSwapchain() {
  VkDevice device = ctx_.vkDevice();
  VkPhysicalDevice physical = ctx_.vkPhysicalDevice();
  VkSurfaceCapabilitiesKHR caps;
  GS_VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, surface_, &caps));
  uint32_t count = 0;
  GS_VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &count, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(count);
  GS_VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &count, formats.data()));
  if (formats.empty())
    throw VulkanError("viewer: the surface reports no format");
  // An sRGB format, so the shaders write linear colour; the first format otherwise.
  VkSurfaceFormatKHR chosen = formats[0];
  for (const VkSurfaceFormatKHR& f : formats)
    if ((f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) &&
        f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
      chosen = f;
      break;
    }
  if (renderPass_ != VK_NULL_HANDLE && chosen.format != format_)
    throw VulkanError("viewer: the surface format changed while the window was open");
  format_ = chosen.format;

  if (caps.currentExtent.width != UINT32_MAX) {
    extent_ = caps.currentExtent;
  } else {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    extent_.width =
        std::clamp(uint32_t(std::max(w, 0)), caps.minImageExtent.width, caps.maxImageExtent.width);
    extent_.height = std::clamp(uint32_t(std::max(h, 0)), caps.minImageExtent.height,
                                caps.maxImageExtent.height);
  }
  if (extent_.width == 0 || extent_.height == 0)
    return; // minimised: drawFrame retries

  uint32_t imageCount = caps.minImageCount + 1;
  if (caps.maxImageCount > 0)
    imageCount = std::min(imageCount, caps.maxImageCount);
  canReadBack_ = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
  VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  if (!(caps.supportedCompositeAlpha & alpha))
    for (uint32_t bit = 1; bit <= VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR; bit <<= 1)
      if (caps.supportedCompositeAlpha & bit) {
        alpha = VkCompositeAlphaFlagBitsKHR(bit);
        break;
      }

  auto info = vkStruct<VkSwapchainCreateInfoKHR>(VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR);
  info.surface = surface_;
  info.minImageCount = imageCount;
  info.imageFormat = chosen.format;
  info.imageColorSpace = chosen.colorSpace;
  info.imageExtent = extent_;
  info.imageArrayLayers = 1;
  info.imageUsage =
      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (canReadBack_ ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = alpha;
  info.presentMode = VK_PRESENT_MODE_FIFO_KHR; // the one mode every device must support
  info.clipped = VK_TRUE;
  info.oldSwapchain = swapchain_;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  GS_VK_CHECK(vkCreateSwapchainKHR(device, &info, nullptr, &created));
  if (swapchain_)
    vkDestroySwapchainKHR(device, swapchain_, nullptr);
  swapchain_ = created;

  GS_VK_CHECK(vkGetSwapchainImagesKHR(device, swapchain_, &count, nullptr));
  images_.resize(count);
  GS_VK_CHECK(vkGetSwapchainImagesKHR(device, swapchain_, &count, images_.data()));

  if (!renderPass_) {
    VkAttachmentDescription attachments[2] = {};
    attachments[0].format = format_;
    attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
    attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    attachments[0].finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    attachments[1] = attachments[0];
    attachments[1].format = kDepthFormat;
    attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference colourRef{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depthRef{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &colourRef;
    subpass.pDepthStencilAttachment = &depthRef;
    // The previous frame's writes (and the acquire's semaphore wait) come before this frame's
    // clears of both attachments.
    VkSubpassDependency dependency{};
    dependency.srcSubpass = VK_SUBPASS_EXTERNAL;
    dependency.dstSubpass = 0;
    dependency.srcStageMask =
        VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    dependency.dstStageMask =
        VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
    dependency.srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    dependency.dstAccessMask =
        VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    auto passInfo = vkStruct<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
    passInfo.attachmentCount = 2;
    passInfo.pAttachments = attachments;
    passInfo.subpassCount = 1;
    passInfo.pSubpasses = &subpass;
    passInfo.dependencyCount = 1;
    passInfo.pDependencies = &dependency;
    GS_VK_CHECK(vkCreateRenderPass(device, &passInfo, nullptr, &renderPass_));
  }

  auto imageInfo = vkStruct<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
  imageInfo.imageType = VK_IMAGE_TYPE_2D;
  imageInfo.format = kDepthFormat;
  imageInfo.extent = {extent_.width, extent_.height, 1};
  imageInfo.mipLevels = 1;
  imageInfo.arrayLayers = 1;
  imageInfo.samples = VK_SAMPLE_COUNT_1_BIT;
  imageInfo.tiling = VK_IMAGE_TILING_OPTIMAL;
  imageInfo.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
  imageInfo.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  GS_VK_CHECK(vkCreateImage(device, &imageInfo, nullptr, &depthImage_));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device, depthImage_, &req);
  auto alloc = vkStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  GS_VK_CHECK(vkAllocateMemory(device, &alloc, nullptr, &depthMemory_));
  GS_VK_CHECK(vkBindImageMemory(device, depthImage_, depthMemory_, 0));
  auto viewInfo = vkStruct<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
  viewInfo.image = depthImage_;
  viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
  viewInfo.format = kDepthFormat;
  viewInfo.subresourceRange = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
  GS_VK_CHECK(vkCreateImageView(device, &viewInfo, nullptr, &depthView_));

  auto semaphoreInfo = vkStruct<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
  for (VkImage image : images_) {
    viewInfo.image = image;
    viewInfo.format = format_;
    viewInfo.subresourceRange.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
    VkImageView view = VK_NULL_HANDLE;
    GS_VK_CHECK(vkCreateImageView(device, &viewInfo, nullptr, &view));
    views_.push_back(view);
    VkImageView attachments[2] = {view, depthView_};
    auto fbInfo = vkStruct<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
    fbInfo.renderPass = renderPass_;
    fbInfo.attachmentCount = 2;
    fbInfo.pAttachments = attachments;
    fbInfo.width = extent_.width;
    fbInfo.height = extent_.height;
    fbInfo.layers = 1;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    GS_VK_CHECK(vkCreateFramebuffer(device, &fbInfo, nullptr, &framebuffer));
    framebuffers_.push_back(framebuffer);
    VkSemaphore done = VK_NULL_HANDLE;
    GS_VK_CHECK(vkCreateSemaphore(device, &semaphoreInfo, nullptr, &done));
    renderDone_.push_back(done);
  }
}

// Everything that depends on the swapchain's images and size, but not the swapchain itself
// (kept as oldSwapchain for the next one).
void Renderer::destroySwapchain() {
  VkDevice device = ctx_.vkDevice();
  for (VkFramebuffer f : framebuffers_)
    vkDestroyFramebuffer(device, f, nullptr);
  for (VkImageView v : views_)
    vkDestroyImageView(device, v, nullptr);
  for (VkSemaphore s : renderDone_)
    vkDestroySemaphore(device, s, nullptr);
  framebuffers_.clear();
  views_.clear();
  renderDone_.clear();
  images_.clear();
  if (depthView_)
    vkDestroyImageView(device, depthView_, nullptr);
  if (depthImage_)
    vkDestroyImage(device, depthImage_, nullptr);
  if (depthMemory_)
    vkFreeMemory(device, depthMemory_, nullptr);
  depthView_ = VK_NULL_HANDLE;
  depthImage_ = VK_NULL_HANDLE;
  depthMemory_ = VK_NULL_HANDLE;
}

VkPipeline Renderer::createPipeline(VkShaderModule vertex, VkShaderModule fragment, bool depthTest,
                                    bool depthWrite, bool blend) const {
  VkPipelineShaderStageCreateInfo stages[2] = {
      vkStruct<VkPipelineShaderStageCreateInfo>(
          VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO),
      vkStruct<VkPipelineShaderStageCreateInfo>(
          VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO)};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vertex;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = fragment;
  stages[1].pName = "main";
  auto vertexInput = vkStruct<VkPipelineVertexInputStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
  auto assembly = vkStruct<VkPipelineInputAssemblyStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
  assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  auto viewport = vkStruct<VkPipelineViewportStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  auto raster = vkStruct<VkPipelineRasterizationStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = VK_CULL_MODE_NONE; // garments are open sheets, seen from both sides
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  auto multisample = vkStruct<VkPipelineMultisampleStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  auto depth = vkStruct<VkPipelineDepthStencilStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
  depth.depthTestEnable = depthTest;
  depth.depthWriteEnable = depthWrite;
  depth.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  VkPipelineColorBlendAttachmentState attachment{};
  attachment.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                              VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (blend) {
    attachment.blendEnable = VK_TRUE;
    attachment.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    attachment.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    attachment.colorBlendOp = VK_BLEND_OP_ADD;
    attachment.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    attachment.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    attachment.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  auto blending = vkStruct<VkPipelineColorBlendStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
  blending.attachmentCount = 1;
  blending.pAttachments = &attachment;
  VkDynamicState dynamicStates[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  auto dynamic = vkStruct<VkPipelineDynamicStateCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamicStates;

  auto info =
      vkStruct<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
  info.stageCount = 2;
  info.pStages = stages;
  info.pVertexInputState = &vertexInput;
  info.pInputAssemblyState = &assembly;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blending;
  info.pDynamicState = &dynamic;
  info.layout = pipelineLayout_;
  info.renderPass = renderPass_;
  VkPipeline pipeline = VK_NULL_HANDLE;
  GS_VK_CHECK(
      vkCreateGraphicsPipelines(ctx_.vkDevice(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  return pipeline;
}

void Renderer::createPipelines() {
  VkDevice device = ctx_.vkDevice();
  VkDescriptorSetLayoutBinding binding{};
  binding.binding = 0;
  binding.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  binding.descriptorCount = 1;
  binding.stageFlags = VK_SHADER_STAGE_VERTEX_BIT;
  auto layoutInfo = vkStruct<VkDescriptorSetLayoutCreateInfo>(
      VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
  layoutInfo.bindingCount = 1;
  layoutInfo.pBindings = &binding;
  GS_VK_CHECK(vkCreateDescriptorSetLayout(device, &layoutInfo, nullptr, &setLayout_));

  VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSlotCount};
  auto poolInfo =
      vkStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  poolInfo.maxSets = kSlotCount;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &poolSize;
  GS_VK_CHECK(vkCreateDescriptorPool(device, &poolInfo, nullptr, &descriptorPool_));
  VkDescriptorSetLayout layouts[kSlotCount];
  std::fill(layouts, layouts + kSlotCount, setLayout_);
  auto setInfo =
      vkStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  setInfo.descriptorPool = descriptorPool_;
  setInfo.descriptorSetCount = kSlotCount;
  setInfo.pSetLayouts = layouts;
  VkDescriptorSet sets[kSlotCount];
  GS_VK_CHECK(vkAllocateDescriptorSets(device, &setInfo, sets));
  for (uint32_t i = 0; i < kSlotCount; ++i)
    slots_[i].set = sets[i];

  VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                            sizeof(gpu::DrawPush)};
  auto pipelineLayoutInfo =
      vkStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  pipelineLayoutInfo.setLayoutCount = 1;
  pipelineLayoutInfo.pSetLayouts = &setLayout_;
  pipelineLayoutInfo.pushConstantRangeCount = 1;
  pipelineLayoutInfo.pPushConstantRanges = &range;
  GS_VK_CHECK(vkCreatePipelineLayout(device, &pipelineLayoutInfo, nullptr, &pipelineLayout_));

  struct Modules {
    VkDevice device;
    VkShaderModule meshVertex, meshFragment, overlayVertex, overlayFragment;
    ~Modules() {
      for (VkShaderModule m : {meshVertex, meshFragment, overlayVertex, overlayFragment})
        vkDestroyShaderModule(device, m, nullptr);
    }
  } modules{device, VK_NULL_HANDLE, VK_NULL_HANDLE, VK_NULL_HANDLE, VK_NULL_HANDLE};
  modules.meshVertex = createModule(device, kMeshVertexSpv, sizeof kMeshVertexSpv);
  modules.meshFragment = createModule(device, kMeshFragmentSpv, sizeof kMeshFragmentSpv);
  modules.overlayVertex = createModule(device, kOverlayVertexSpv, sizeof kOverlayVertexSpv);
  modules.overlayFragment = createModule(device, kOverlayFragmentSpv, sizeof kOverlayFragmentSpv);
  meshOpaque_ = createPipeline(modules.meshVertex, modules.meshFragment, true, true, false);
  meshTranslucent_ = createPipeline(modules.meshVertex, modules.meshFragment, true, false, true);
  overlay_ = createPipeline(modules.overlayVertex, modules.overlayFragment, false, false, true);
  ctx_.setName(VK_OBJECT_TYPE_PIPELINE, uint64_t(meshOpaque_), "viewer mesh opaque");
  ctx_.setName(VK_OBJECT_TYPE_PIPELINE, uint64_t(meshTranslucent_), "viewer mesh translucent");
  ctx_.setName(VK_OBJECT_TYPE_PIPELINE, uint64_t(overlay_), "viewer overlay");
}

void Renderer::setMesh(Slot which, const std::vector<DrawVertex>& vertices,
                       const std::vector<uint32_t>& indices) {
  MeshSlot& slot = slots_[uint32_t(which)];
  static const char* const kNames[4] = {"body", "garment 0", "overlay", "text"};
  std::string name = uint32_t(which) < 4 ? kNames[uint32_t(which)]
                                         : "garment " + std::to_string(uint32_t(which) - 3);
  slot.indexCount = uint32_t(indices.size());
  if (indices.empty())
    return;
  uint64_t vertexBytes = vertices.size() * sizeof(DrawVertex);
  uint64_t indexBytes = indices.size() * sizeof(uint32_t);
  bool rebind = false;
  // Grow by half again so that a garment regenerated slightly larger reuses its buffers.
  if (!slot.vertices || slot.vertices.size() < vertexBytes) {
    slot.vertices = ctx_.createBuffer(vertexBytes + vertexBytes / 2, gpu::MemoryKind::DeviceLocal,
                                      std::string("viewer ") + name + " vertices");
    rebind = true;
  }
  if (!slot.indices || slot.indices.size() < indexBytes) {
    slot.indices = ctx_.createBuffer(indexBytes + indexBytes / 2, gpu::MemoryKind::DeviceLocal,
                                     std::string("viewer ") + name + " indices",
                                     VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    rebind = true;
  }
  ctx_.upload(slot.vertices, vertices.data(), vertexBytes);
  ctx_.upload(slot.indices, indices.data(), indexBytes);
  if (rebind) {
    VkDescriptorBufferInfo buffer{slot.vertices.handle(), 0, VK_WHOLE_SIZE};
    auto write = vkStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    write.dstSet = slot.set;
    write.dstBinding = 0;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    write.pBufferInfo = &buffer;
    vkUpdateDescriptorSets(ctx_.vkDevice(), 1, &write, 0, nullptr);
  }
}

void Renderer::record(VkCommandBuffer cmd, uint32_t image, const FrameParams& params,
                      bool screenshot) {
  auto begin = vkStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  GS_VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  VkClearValue clears[2];
  clears[0].color = {
      {params.clearColour.x, params.clearColour.y, params.clearColour.z, params.clearColour.w}};
  clears[1].depthStencil = {1.0f, 0};
  auto pass = vkStruct<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
  pass.renderPass = renderPass_;
  pass.framebuffer = framebuffers_[image];
  pass.renderArea = {{0, 0}, extent_};
  pass.clearValueCount = 2;
  pass.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
  const uint32_t viewWidth =
      params.viewportWidth ? std::min(params.viewportWidth, extent_.width) : extent_.width;
  VkViewport viewport{0.0f, 0.0f, float(viewWidth), float(extent_.height), 0.0f, 1.0f};
  VkRect2D scissor{{0, 0}, {viewWidth, extent_.height}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);

  auto draw = [&](VkPipeline pipeline, Slot which, const glm::mat4& viewProj, glm::vec4 colour) {
    const MeshSlot& slot = slots_[uint32_t(which)];
    if (slot.indexCount == 0)
      return;
    gpu::DrawPush push{viewProj, colour, params.eye};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_, 0, 1, &slot.set,
                            0, nullptr);
    vkCmdPushConstants(cmd, pipelineLayout_,
                       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push,
                       &push);
    vkCmdBindIndexBuffer(cmd, slot.indices.handle(), 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, slot.indexCount, 1, 0, 0, 0);
  };
  if (params.body == BodyMode::Solid)
    draw(meshOpaque_, Slot::Body, params.viewProj, glm::vec4(glm::vec3(params.bodyColour), 1.0f));
  for (uint32_t i = 0; i < kGarmentSlots; ++i)
    draw(meshOpaque_, garmentSlot(i), params.viewProj, params.garmentColours[i]);
  if (params.body == BodyMode::Translucent)
    draw(meshTranslucent_, Slot::Body, params.viewProj, params.bodyColour);
  if (params.drawOverlay)
    draw(overlay_, Slot::Overlay, params.overlayViewProj, glm::vec4(1.0f));
  draw(overlay_, Slot::Text, params.textViewProj, glm::vec4(1.0f));
  if (params.recordUi)
    params.recordUi(cmd);
  vkCmdEndRenderPass(cmd);

  if (screenshot) {
    uint64_t bytes = uint64_t(extent_.width) * extent_.height * 4;
    if (!screenshotBuffer_ || screenshotBuffer_.size() < bytes)
      screenshotBuffer_ =
          ctx_.createBuffer(bytes, gpu::MemoryKind::HostVisible, "viewer screenshot");
    imageBarrier(cmd, images_[image], VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                 VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                 VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                 VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd, images_[image], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           screenshotBuffer_.handle(), 1, &region);
    imageBarrier(cmd, images_[image], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_ACCESS_TRANSFER_READ_BIT, 0,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    auto barrier = vkStruct<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.buffer = screenshotBuffer_.handle();
    barrier.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                         nullptr, 1, &barrier, 0, nullptr);
  }
  GS_VK_CHECK(vkEndCommandBuffer(cmd));
}

bool Renderer::drawFrame(const FrameParams& params, PreviewImage* screenshot) {
  VkDevice device = ctx_.vkDevice();
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  if (swapchainStale_ || w != int(extent_.width) || h != int(extent_.height) || images_.empty()) {
    if (w == 0 || h == 0)
      return false;
    GS_VK_CHECK(vkDeviceWaitIdle(device));
    destroySwapchain();
    createSwapchain();
    swapchainStale_ = false;
    if (images_.empty())
      return false;
  }
  if (screenshot && !canReadBack_)
    throw VulkanError("viewer: this swapchain's images cannot be copied (no TRANSFER_SRC usage), "
                      "so no screenshot can be taken");

  uint32_t image = 0;
  VkResult acquired =
      vkAcquireNextImageKHR(device, swapchain_, UINT64_MAX, imageReady_, VK_NULL_HANDLE, &image);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
    swapchainStale_ = true;
    return false;
  }
  if (acquired != VK_SUBOPTIMAL_KHR)
    GS_VK_CHECK(acquired);

  GS_VK_CHECK(vkResetCommandBuffer(cmd_, 0));
  record(cmd_, image, params, screenshot != nullptr);
  VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  auto submit = vkStruct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  submit.waitSemaphoreCount = 1;
  submit.pWaitSemaphores = &imageReady_;
  submit.pWaitDstStageMask = &waitStage;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  submit.signalSemaphoreCount = 1;
  submit.pSignalSemaphores = &renderDone_[image];
  GS_VK_CHECK(vkResetFences(device, 1, &frameDone_));
  GS_VK_CHECK(vkQueueSubmit(ctx_.queue(), 1, &submit, frameDone_));

  auto present = vkStruct<VkPresentInfoKHR>(VK_STRUCTURE_TYPE_PRESENT_INFO_KHR);
  present.waitSemaphoreCount = 1;
  present.pWaitSemaphores = &renderDone_[image];
  present.swapchainCount = 1;
  present.pSwapchains = &swapchain_;
  present.pImageIndices = &image;
  VkResult presented = vkQueuePresentKHR(ctx_.queue(), &present);
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR ||
      acquired == VK_SUBOPTIMAL_KHR)
    swapchainStale_ = true;
  else
    GS_VK_CHECK(presented);
  GS_VK_CHECK(vkWaitForFences(device, 1, &frameDone_, VK_TRUE, UINT64_MAX));

  if (screenshot) {
    screenshot->width = int(extent_.width);
    screenshot->height = int(extent_.height);
    screenshot->pixelsPerMetre = 0.0f;
    size_t count = size_t(extent_.width) * extent_.height;
    screenshot->rgba.resize(count * 4);
    const uint8_t* src = static_cast<const uint8_t*>(screenshotBuffer_.mapped());
    bool bgra = format_ == VK_FORMAT_B8G8R8A8_SRGB || format_ == VK_FORMAT_B8G8R8A8_UNORM;
    for (size_t i = 0; i < count; ++i) {
      uint8_t* dst = &screenshot->rgba[4 * i];
      dst[0] = src[4 * i + (bgra ? 2 : 0)];
      dst[1] = src[4 * i + 1];
      dst[2] = src[4 * i + (bgra ? 0 : 2)];
      dst[3] = 255; // the window is opaque
    }
  }
  return true;
}

} // namespace gs::viewer
