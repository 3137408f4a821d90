#include "ui.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>
#include <string>
#include <utility>

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "app.h"
#include "design.h"
#include "error.h"
#include "renderer.h"
#include "session.h"
#include "vk_context.h"

namespace gs::viewer {

namespace {

constexpr float kPanelWidth = 176.0f; // window pixels at a UI scale of 1
constexpr float kFontSize = 13.0f;    // pixels at a UI scale of 1

// The panel's font: DejaVu Sans (Debian's fonts-dejavu-core, which scripts/install-deps.sh
// installs) where it is, for the characters a layer's name may have beyond ASCII; else ImGui's
// built-in font, ASCII only (other characters show as '?', and the name is kept as typed).
constexpr const char* kFontFile = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
// Latin with its supplements and extensions, Greek, Cyrillic, punctuation and currency signs.
constexpr ImWchar kGlyphRanges[] = {0x0020, 0x024F, 0x0370, 0x03FF, 0x0400, 0x052F, 0x1E00,
                                    0x1EFF, 0x2000, 0x206F, 0x20A0, 0x20CF, 0};

void addFont(ImGuiIO& io, float scale) {
  if (FILE* f = std::fopen(kFontFile, "rb")) {
    std::fclose(f);
    if (io.Fonts->AddFontFromFileTTF(kFontFile, std::round(kFontSize * scale), nullptr,
                                     kGlyphRanges))
      return;
  }
  ImFontConfig config;
  config.SizePixels = std::round(kFontSize * scale);
  io.Fonts->AddFontDefault(&config);
}

void checkVk(VkResult result) {
  if (result != VK_SUCCESS)
    throw gpu::VulkanError("viewer panel: an ImGui Vulkan call failed with VkResult " +
                           std::to_string(int(result)));
}

InputEvent keyEvent(int key, int mods = 0) {
  InputEvent e;
  e.type = EventType::Key;
  e.key = key;
  e.mods = mods;
  return e;
}

} // namespace

Ui::Ui(gpu::Context& ctx, Renderer& renderer, float scale)
    : ctx_(ctx), scale_(std::clamp(std::isfinite(scale) ? scale : 1.0f, 1.0f, 4.0f)) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr; // no imgui.ini beside the user's files
  io.ConfigFlags |= ImGuiConfigFlags_NoMouseCursorChange;
  // The keys a text field edits with, as GLFW codes (InputEvent::key).
  const std::pair<ImGuiKey, int> keys[] = {{ImGuiKey_Tab, GLFW_KEY_TAB},
                                           {ImGuiKey_LeftArrow, GLFW_KEY_LEFT},
                                           {ImGuiKey_RightArrow, GLFW_KEY_RIGHT},
                                           {ImGuiKey_UpArrow, GLFW_KEY_UP},
                                           {ImGuiKey_DownArrow, GLFW_KEY_DOWN},
                                           {ImGuiKey_Home, GLFW_KEY_HOME},
                                           {ImGuiKey_End, GLFW_KEY_END},
                                           {ImGuiKey_Delete, GLFW_KEY_DELETE},
                                           {ImGuiKey_Backspace, GLFW_KEY_BACKSPACE},
                                           {ImGuiKey_Enter, GLFW_KEY_ENTER},
                                           {ImGuiKey_Escape, GLFW_KEY_ESCAPE},
                                           {ImGuiKey_KeyPadEnter, GLFW_KEY_KP_ENTER},
                                           {ImGuiKey_A, GLFW_KEY_A},
                                           {ImGuiKey_C, GLFW_KEY_C},
                                           {ImGuiKey_V, GLFW_KEY_V},
                                           {ImGuiKey_X, GLFW_KEY_X},
                                           {ImGuiKey_Y, GLFW_KEY_Y},
                                           {ImGuiKey_Z, GLFW_KEY_Z}};
  for (auto [imgui, glfw] : keys)
    io.KeyMap[imgui] = glfw;
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 4.0f;
  style.ScaleAllSizes(scale_);
  addFont(io, scale_);
  // The swapchain is sRGB (the shaders write linear colour): the style's sRGB colours to linear.
  // Greys only: blue and orange are the strokes' classes (silhouettes, borders), and the panel
  // must not look like part of the sketch.
  for (ImVec4& c : style.Colors) {
    float grey = std::pow(0.30f * c.x + 0.55f * c.y + 0.15f * c.z, 2.2f);
    c = ImVec4(grey, grey, grey, c.w);
  }

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  VkDescriptorPoolCreateInfo poolInfo{};
  poolInfo.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  poolInfo.maxSets = 1;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  GS_VK_CHECK(vkCreateDescriptorPool(ctx.vkDevice(), &poolInfo, nullptr, &pool_));

  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = ctx.vkInstance();
  info.PhysicalDevice = ctx.vkPhysicalDevice();
  info.Device = ctx.vkDevice();
  info.QueueFamily = ctx.queueFamily();
  info.Queue = ctx.queue();
  info.DescriptorPool = pool_;
  info.Subpass = 0;
  info.MinImageCount = 2;
  info.ImageCount = std::max(2u, renderer.imageCount());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = checkVk;
  if (!ImGui_ImplVulkan_Init(&info, renderer.renderPass()))
    throw gpu::VulkanError("viewer panel: ImGui_ImplVulkan_Init failed");

  // The font texture, uploaded once.
  ctx.submitNow([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

Ui::~Ui() {
  vkDeviceWaitIdle(ctx_.vkDevice());
  ImGui_ImplVulkan_Shutdown();
  ImGui::DestroyContext();
  vkDestroyDescriptorPool(ctx_.vkDevice(), pool_, nullptr);
}

bool Ui::handle(const InputEvent& event, glm::vec2 windowSize, App& app,
                std::vector<InputEvent>& actions) {
  const int b = int(event.button);
  switch (event.type) {
  case EventType::Move: {
    cursor_ = glm::vec2(event.position);
    const bool held = down_[0] || down_[1] || down_[2];
    if (held)
      run(windowSize, app, actions, false); // a slider or a colour being dragged
    return held;
  }
  case EventType::Press: {
    run(windowSize, app, actions, false); // the hover at the cursor, before the press
    if (!ImGui::GetIO().WantCaptureMouse)
      return false;
    down_[b] = true;
    run(windowSize, app, actions, false);
    return true;
  }
  case EventType::Release: {
    if (!down_[b])
      return false;
    down_[b] = false;
    run(windowSize, app, actions, false); // a button fires on its release
    return true;
  }
  case EventType::Scroll: {
    run(windowSize, app, actions, false);
    if (!ImGui::GetIO().WantCaptureMouse)
      return false;
    wheel_ = float(event.scroll.y);
    run(windowSize, app, actions, false);
    wheel_ = 0.0f;
    return true;
  }
  case EventType::Key:
    if (ImGui::GetIO().WantTextInput && event.key >= 0 &&
        event.key < int(std::size(ImGui::GetIO().KeysDown))) {
      // A text field has the keyboard: the key goes down for one frame and up for the next
      // (events are presses only), and no shortcut sees it.
      ImGuiIO& io = ImGui::GetIO();
      io.KeyCtrl = (event.mods & GLFW_MOD_CONTROL) != 0;
      io.KeyShift = (event.mods & GLFW_MOD_SHIFT) != 0;
      io.KeyAlt = (event.mods & GLFW_MOD_ALT) != 0;
      io.KeysDown[event.key] = true;
      run(windowSize, app, actions, false);
      io.KeysDown[event.key] = false;
      io.KeyCtrl = io.KeyShift = io.KeyAlt = false;
      run(windowSize, app, actions, false);
      return true;
    }
    if (event.key == GLFW_KEY_F1 && event.mods == 0) {
      shown_ = !shown_;
      // A window that appears is laid out in its first frame: settle it now, so that the next
      // click finds its buttons where they are drawn.
      run(windowSize, app, actions, false);
      return true;
    }
    return false;
  case EventType::Text:
    if (!ImGui::GetIO().WantTextInput)
      return false;
    ImGui::GetIO().AddInputCharactersUTF8(event.text.c_str());
    run(windowSize, app, actions, false);
    return true;
  default:
    return false;
  }
}

void Ui::frame(glm::vec2 windowSize, App& app, std::vector<InputEvent>& actions) {
  run(windowSize, app, actions, true);
}

float Ui::width() const {
  return shown_ ? std::round(kPanelWidth * scale_) : 0.0f;
}

void Ui::record(VkCommandBuffer cmd) {
  if (drawn_)
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
}

void Ui::run(glm::vec2 windowSize, App& app, std::vector<InputEvent>& actions, bool draw) {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(windowSize.x, windowSize.y);
  io.DeltaTime = 1.0f / 60.0f;
  io.MousePos = cursor_.x < 0.0f ? ImVec2(-FLT_MAX, -FLT_MAX) : ImVec2(cursor_.x, cursor_.y);
  for (int i = 0; i < 3; ++i)
    io.MouseDown[i] = down_[i];
  io.MouseWheel = wheel_;
  ImGui_ImplVulkan_NewFrame();
  ImGui::NewFrame();
  build(app, actions);
  if (draw) {
    ImGui::Render();
    drawn_ = true;
  } else {
    ImGui::EndFrame();
    drawn_ = false;
  }
}

void Ui::keyButton(const char* label, const char* keyName, int key, int mods,
                   std::vector<InputEvent>& actions, bool enabled) {
  if (!enabled)
    ImGui::BeginDisabled();
  if (ImGui::Button(label))
    actions.push_back(keyEvent(key, mods));
  if (!enabled)
    ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip("%s", keyName);
  keepCentre(label);
}

void Ui::keepCentre(const char* label) {
  ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
  buttons_[label] = glm::vec2(0.5f * (lo.x + hi.x), 0.5f * (lo.y + hi.y));
}

std::optional<glm::vec2> Ui::buttonCentre(const std::string& label) const {
  auto it = buttons_.find(label);
  if (it == buttons_.end())
    return std::nullopt;
  return it->second;
}

void Ui::build(App& app, std::vector<InputEvent>& actions) {
  Session& session = app.session();
  buttons_.clear();
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  if (!shown_) {
    if (picking_) { // hidden while picking: the colour is dropped
      picking_ = false;
      app.setColourPreview(std::nullopt);
    }
    return;
  }
  // Docked at the right, the whole height: the views keep the rest of the window (width()).
  const float panelWidth = width();
  ImGui::SetNextWindowPos(ImVec2(display.x - panelWidth, 0.0f), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(panelWidth, display.y), ImGuiCond_Always);
  constexpr ImGuiWindowFlags kDocked = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                       ImGuiWindowFlags_NoCollapse |
                                       ImGuiWindowFlags_NoFocusOnAppearing;
  if (!ImGui::Begin("garmentsketch (F1 hides)", nullptr, kDocked)) {
    ImGui::End();
    return;
  }
  ImGui::PushItemWidth(-1.0f);

  // Mode and view.
  const Mode mode = app.mode();
  const char* modeName = mode == Mode::Orbit     ? "orbit"
                         : mode == Mode::Profile ? "profile"
                                                 : "outline";
  ImGui::Text("mode: %s", modeName);
  keyButton(mode == Mode::Orbit ? "draw" : "orbit", "Tab", GLFW_KEY_TAB, 0, actions);
  ImGui::SameLine();
  keyButton("front", "F or Home: reset the view", GLFW_KEY_F, 0, actions);
  if (mode == Mode::Outline) {
    ImGui::SameLine();
    keyButton("back", "V: draw over the back view", GLFW_KEY_V, 0, actions);
  }
  const BodyMode body = app.bodyMode();
  const char* bodyName = body == BodyMode::Solid         ? "body: solid"
                         : body == BodyMode::Translucent ? "body: translucent"
                                                         : "body: hidden";
  keyButton(bodyName, "B", GLFW_KEY_B, 0, actions);

  // Layers, outermost first as they are worn.
  ImGui::Separator();
  ImGui::TextUnformatted("layers");
  const std::vector<Layer>& layers = session.layers();
  for (size_t k = layers.size(); k-- > 0;) {
    const Layer& layer = layers[k];
    ImGui::PushID(int(k));
    bool visible = layer.visible;
    if (ImGui::Checkbox("##visible", &visible) && k < 8) {
      if (k != session.activeIndex())
        actions.push_back(keyEvent(GLFW_KEY_1 + int(k)));
      actions.push_back(keyEvent(GLFW_KEY_H));
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("H: hide or show");
    ImGui::SameLine();
    std::string label = layer.name + (layer.kind == LayerKind::Profile ? " (profile)" : "");
    if (ImGui::Selectable(label.c_str(), k == session.activeIndex()) && k < 8)
      actions.push_back(keyEvent(GLFW_KEY_1 + int(k)));
    ImGui::PopID();
  }
  // The active layer's name, edited in place: Enter (or a click elsewhere) renames it, Escape
  // drops the edit.
  if (!nameActive_)
    std::snprintf(name_, sizeof name_, "%s", session.active().name.c_str());
  ImGui::InputText("##name", name_, sizeof name_);
  nameActive_ = ImGui::IsItemActive();
  keepCentre("##name");
  if (ImGui::IsItemDeactivatedAfterEdit() && session.active().name != name_) {
    session.renameLayer(name_);
    app.report(session.status());
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("the active layer's name (or F2, then type)");
  if (const std::optional<std::string>& typed = app.renaming())
    ImGui::Text("name: %s_", typed->c_str());
  keyButton("+ outline", "N: a new outline layer above", GLFW_KEY_N, 0, actions);
  ImGui::SameLine();
  keyButton("+ profile", "Shift+N: a new profile layer above", GLFW_KEY_N, GLFW_MOD_SHIFT, actions);
  keyButton("out", "Shift+PageUp: move outwards", GLFW_KEY_PAGE_UP, GLFW_MOD_SHIFT, actions);
  ImGui::SameLine();
  keyButton("in", "Shift+PageDown: move inwards", GLFW_KEY_PAGE_DOWN, GLFW_MOD_SHIFT, actions);
  ImGui::SameLine();
  keyButton("rename", "F2, then type; Enter keeps, Escape drops", GLFW_KEY_F2, 0, actions);
  keyButton("delete", "Delete", GLFW_KEY_DELETE, 0, actions, layers.size() > 1);

  // The active layer's look. The colour is set once the picker lets go (one undoable edit).
  const Layer& active = session.active();
  const Material shown = active.material ? *active.material : *materialPreset("cotton");
  int preset = active.material ? 0 : -1;
  for (int i = 0; i < int(std::size(kMaterialPresets)); ++i)
    if (active.material && active.material->preset == kMaterialPresets[i])
      preset = i;
  const char* presetName = preset < 0 ? "default red" : kMaterialPresets[preset];
  if (ImGui::BeginCombo("##material", presetName)) {
    if (active.kind == LayerKind::Outline && ImGui::Selectable("default red", preset < 0)) {
      session.setMaterial(std::nullopt);
      app.report(session.status());
    }
    for (int i = 0; i < int(std::size(kMaterialPresets)); ++i)
      if (ImGui::Selectable(kMaterialPresets[i], i == preset)) {
        session.setMaterial(materialPreset(kMaterialPresets[i]));
        app.report(session.status());
      }
    ImGui::EndCombo();
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("material preset (M cycles)");
  // The colour: the C key's palette, one click one edit; or any colour from the picker, one
  // edit when it closes. The default red becomes cotton in that colour, as with C.
  auto setColour = [&](glm::vec3 colour) {
    Material material = shown;
    material.baseColor = glm::vec4(colour, 1.0f);
    session.setMaterial(material);
    app.report(session.status());
  };
  ImGui::TextUnformatted("colour");
  ImGui::SameLine();
  // The layer's colour as drawn: its material's, or the outline command's default red.
  const glm::vec3 current =
      active.material ? glm::vec3(active.material->baseColor) : glm::vec3(kDefaultGarmentColour);
  if (ImGui::ColorButton("##current", ImVec4(current.x, current.y, current.z, 1.0f),
                         ImGuiColorEditFlags_NoTooltip, ImVec2(30.0f, 13.0f))) {
    picked_ = current;
    ImGui::OpenPopup("picker");
  }
  keepCentre("##current");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("any colour (linear RGB)");
  if (ImGui::BeginPopup("picker")) {
    picking_ = true;
    ImGui::ColorPicker3("##picker", &picked_.x,
                        ImGuiColorEditFlags_Float | ImGuiColorEditFlags_NoSidePreview |
                            ImGuiColorEditFlags_PickerHueBar | ImGuiColorEditFlags_InputRGB);
    app.setColourPreview(picked_); // the garment follows the picker
    ImGui::EndPopup();
  } else if (picking_) {
    picking_ = false;
    app.setColourPreview(std::nullopt);
    if (picked_ != current)
      setColour(picked_);
  }
  for (size_t i = 0; i < std::size(kLayerPalette); ++i) {
    const glm::vec3 c = kLayerPalette[i];
    ImGui::PushID(int(i) + 100);
    if (i % 4 != 0)
      ImGui::SameLine();
    if (ImGui::ColorButton("##swatch", ImVec4(c.x, c.y, c.z, 1.0f),
                           ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoBorder,
                           ImVec2(30.0f, 13.0f)))
      setColour(c);
    ImGui::PopID();
  }

  // Resolution.
  ImGui::Separator();
  ImGui::Text("pixel %s", millimetres(session.pixel()).c_str());
  ImGui::SameLine();
  keyButton("-##pixel", "[: a finer pixel", GLFW_KEY_LEFT_BRACKET, 0, actions);
  ImGui::SameLine();
  keyButton("+##pixel", "]: a coarser pixel", GLFW_KEY_RIGHT_BRACKET, 0, actions);
  ImGui::Text("voxel %s", millimetres(session.voxel()).c_str());
  ImGui::SameLine();
  keyButton("-##voxel", "Shift+[: a finer voxel (rebuilds the field)", GLFW_KEY_LEFT_BRACKET,
            GLFW_MOD_SHIFT, actions);
  ImGui::SameLine();
  keyButton("+##voxel", "Shift+]: a coarser voxel (rebuilds the field)", GLFW_KEY_RIGHT_BRACKET,
            GLFW_MOD_SHIFT, actions);

  // History and files.
  ImGui::Separator();
  keyButton("undo", "Ctrl+Z", GLFW_KEY_Z, GLFW_MOD_CONTROL, actions, session.canUndo());
  ImGui::SameLine();
  keyButton("redo", "Ctrl+Y", GLFW_KEY_Y, GLFW_MOD_CONTROL, actions, session.canRedo());
  keyButton("export", "Ctrl+E: every visible layer (again to overwrite)", GLFW_KEY_E,
            GLFW_MOD_CONTROL, actions, session.hasGarment());
  ImGui::SameLine();
  keyButton("save", "Ctrl+Shift+S: the session folder (again to overwrite)", GLFW_KEY_S,
            GLFW_MOD_CONTROL | GLFW_MOD_SHIFT, actions);
  ImGui::SameLine();
  keyButton("shot", "F12: a screenshot", GLFW_KEY_F12, 0, actions);

  ImGui::Separator();
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + width() - 16.0f * scale_);
  ImGui::TextUnformatted(session.status().c_str());
  ImGui::PopTextWrapPos();
  ImGui::PopItemWidth();
  ImGui::End();
}

} // namespace gs::viewer
