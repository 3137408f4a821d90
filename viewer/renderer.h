#pragma once
// The viewer's Vulkan drawing: a swapchain on the window's surface, one render pass with depth,
// and three pipelines (shaded meshes opaque and translucent, and a flat overlay), all on the
// project's runtime (compute/vk_context.h: the Context's device, queue and buffers).
//
// Meshes live in slots (body, one per garment layer, overlay, status text), each two storage
// buffers that the vertex shaders pull from (shaders/viewer_shared.h). Frames are drawn
// synchronously: drawFrame submits, presents and waits for the frame's fence, so slot contents may
// be replaced between any two frames and a screenshot is read back from the frame just drawn. On
// lavapipe the "GPU" is the same two CPU cores, so overlapping frames would buy nothing there.
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "preview.h"
#include "vk_context.h"

struct GLFWwindow;

namespace gs::viewer {

// One vertex as the shaders read it: mesh (position, normal), overlay (position, linear RGBA).
struct DrawVertex {
  glm::vec4 a{0.0f};
  glm::vec4 b{0.0f};
};

// Overlay: in world metres, drawn with overlayViewProj; Text: in window pixels, with textViewProj.
// Garment layer i draws from garmentSlot(i): Garment for the first, then the slots after Text.
enum class Slot : uint32_t { Body = 0, Garment = 1, Overlay = 2, Text = 3 };
constexpr uint32_t kGarmentSlots = 8;
constexpr uint32_t kSlotCount = 4 + kGarmentSlots - 1;
inline Slot garmentSlot(uint32_t layer) {
  return layer == 0 ? Slot::Garment : Slot(uint32_t(Slot::Text) + layer);
}

enum class BodyMode : uint8_t { Solid, Translucent, Hidden };

struct FrameParams {
  glm::mat4 viewProj{1.0f};              // scene camera
  glm::vec4 eye{0.0f, 0.0f, 1.0f, 0.0f}; // DrawPush::eye
  glm::mat4 overlayViewProj{1.0f};       // overlay camera (the front view)
  bool drawOverlay = false;
  glm::mat4 textViewProj{1.0f}; // window pixels (origin top left, y down) to clip space
  BodyMode body = BodyMode::Solid;
  glm::vec4 bodyColour{0.80f, 0.62f, 0.50f, 1.0f}; // linear RGB; alpha used when translucent
  // Linear RGBA of each garment slot (garmentSlot(i)); the outline command's default red.
  glm::vec4 garmentColours[kGarmentSlots] = {
      {0.55f, 0.18f, 0.20f, 1.0f}, {0.55f, 0.18f, 0.20f, 1.0f}, {0.55f, 0.18f, 0.20f, 1.0f},
      {0.55f, 0.18f, 0.20f, 1.0f}, {0.55f, 0.18f, 0.20f, 1.0f}, {0.55f, 0.18f, 0.20f, 1.0f},
      {0.55f, 0.18f, 0.20f, 1.0f}, {0.55f, 0.18f, 0.20f, 1.0f}};
  glm::vec4 clearColour{0.72f, 0.76f, 0.80f, 1.0f}; // linear RGBA
  // The views are drawn in the framebuffer's first viewportWidth columns (0: all of them); the
  // panel (ui.h) docks in the rest.
  uint32_t viewportWidth = 0;
  // Records the last draws of the render pass (the panel, ui.h), when set.
  std::function<void(VkCommandBuffer)> recordUi;
};

class Renderer {
public:
  // Creates the window's surface and swapchain on `ctx`, which must have been created with the
  // window system's instance extensions, VK_KHR_swapchain and options.graphics. Throws VulkanError
  // when the queue cannot present to the surface or a call fails.
  Renderer(gpu::Context& ctx, GLFWwindow* window);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Replaces a slot's mesh; `indices` (3 per triangle, each < vertices.size()) may be empty.
  void setMesh(Slot slot, const std::vector<DrawVertex>& vertices,
               const std::vector<uint32_t>& indices);
  // Draws, presents and waits for one frame. When `screenshot` is given it receives the frame as
  // sRGB RGBA, row 0 at the top (VulkanError when the swapchain cannot be read back). Returns
  // false when nothing could be drawn (a minimised window).
  bool drawFrame(const FrameParams& params, PreviewImage* screenshot = nullptr);
  // The swapchain's size in pixels (the framebuffer, which may differ from window coordinates).
  glm::uvec2 extent() const { return {extent_.width, extent_.height}; }
  // The one render pass every frame is drawn in (kept across swapchain rebuilds), and the
  // swapchain's image count, for the panel's pipeline (ui.h).
  VkRenderPass renderPass() const { return renderPass_; }
  uint32_t imageCount() const { return uint32_t(images_.size()); }

private:
  struct MeshSlot {
    gpu::Buffer vertices, indices;
    uint32_t indexCount = 0;
    VkDescriptorSet set = VK_NULL_HANDLE;
  };
  void createSwapchain();
  void destroySwapchain();
  void createPipelines();
  VkPipeline createPipeline(VkShaderModule vertex, VkShaderModule fragment, bool depthTest,
                            bool depthWrite, bool blend) const;
  void record(VkCommandBuffer cmd, uint32_t image, const FrameParams& params, bool screenshot);
  uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags flags) const;

  gpu::Context& ctx_;
  GLFWwindow* window_ = nullptr;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{0, 0};
  bool canReadBack_ = false;
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkFramebuffer> framebuffers_;
  std::vector<VkSemaphore> renderDone_; // one per swapchain image
  VkImage depthImage_ = VK_NULL_HANDLE;
  VkDeviceMemory depthMemory_ = VK_NULL_HANDLE;
  VkImageView depthView_ = VK_NULL_HANDLE;
  VkRenderPass renderPass_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool_ = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout_ = VK_NULL_HANDLE;
  VkPipeline meshOpaque_ = VK_NULL_HANDLE, meshTranslucent_ = VK_NULL_HANDLE,
             overlay_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkSemaphore imageReady_ = VK_NULL_HANDLE;
  VkFence frameDone_ = VK_NULL_HANDLE;
  gpu::Buffer screenshotBuffer_;
  MeshSlot slots_[kSlotCount];
  bool swapchainStale_ = false;
};

} // namespace gs::viewer
