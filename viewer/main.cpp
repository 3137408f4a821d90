// garmentsketch-viewer: the interactive viewer (docs/viewer.md). Sets up the window, the Vulkan
// context, the session and the renderer, then runs the event loop: live GLFW input and --replay
// events both go through App::handle.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include "app.h"
#include "body_io.h"
#include "error.h"
#include "file_util.h"
#include "mannequin.h"
#include "replay.h"
#include "session_file.h"
#include "ui.h"
#include "vk_context.h"

namespace {

using namespace gs;
using namespace gs::viewer;

const char* const kHelp =
    "usage: garmentsketch-viewer [options]\n"
    "Draw an outline over the body's front view and see the garment regenerate (docs/viewer.md).\n"
    "  --body FILE         body mesh (.glb, .gltf, .obj); default: the built-in mannequin\n"
    "  --sketch FILE.json  start with this sketch's strokes in the first layer\n"
    "  --pixel M           pixel size of the sketch plane, metres (default 0.002)\n"
    "  --voxel M           voxel of the body's distance field, metres (default 0.01)\n"
    "  --export FILE       where Ctrl+E writes the garment, .glb/.gltf/.obj (default garment.glb)\n"
    "  --save FILE.json    where Ctrl+S saves the active outline layer as a sketch file\n"
    "                      (default sketch.json)\n"
    "  --session DIR       where Ctrl+Shift+S saves the session folder: session.json, a sketch\n"
    "                      file per outline layer, design.json for the profile layers\n"
    "                      (default ./session)\n"
    "  --open PATH         start with a saved session (its folder or session.json)\n"
    "  --overwrite         let exports and saves replace an existing file without asking\n"
    "  --with-body         export the body with the garment\n"
    "  --replay EVENTS     play recorded input events (docs/viewer-events.md), then exit\n"
    "  --screenshot PNG    after the replay (or for F12), save the frame there\n"
    "  --keep-open         stay open after the replay\n"
    "  --no-panel          no panel (its buttons are keys; F1 hides and shows it)\n"
    "  --window WxH        window size in pixels (default 1024x768)\n"
    "  --autosave FILE     autosave the session there after every edit (default\n"
    "                      $XDG_STATE_HOME/garmentsketch/autosave.json; off for --replay)\n"
    "  --no-autosave       do not autosave\n"
    "  --restore           restore a crashed session at start (else Ctrl+R)\n"
    "  --display-triangles N  draw garments over N triangles from a coarser display mesh,\n"
    "                      and the body simplified to N/5 (default 50000 on a software\n"
    "                      device, 0 = full meshes, the default on a hardware GPU); export\n"
    "                      always writes the full garment\n"
    "  --print-frames      print each drawn frame's time (drawFrame: record, submit, present)\n"
    "  --measure           with --replay: do not wait for regenerations; after each edit draw\n"
    "                      continuously until its garment is on screen and complete (full\n"
    "                      meshes made) and print a 'measure:' line (latency to the screen and\n"
    "                      to completion, frames while regenerating); garmentsketch-bench viewer\n"
    "  --validation        enable the Vulkan validation layer; exit 3 if it reports anything\n"
    "  --cpu | --gpu       regenerate on the CPU reference / the Vulkan path (default: Vulkan\n"
    "                      on a hardware GPU, the CPU on a software device such as lavapipe)\n"
    "  --device NAME|N     Vulkan device (or env GARMENTSKETCH_DEVICE)\n";

struct Options {
  std::optional<std::string> body, sketch, replay, screenshot, device, open;
  std::string exportPath = "garment.glb", savePath = "sketch.json", sessionDir = "session";
  float pixel = 0.002f, voxel = 0.01f;
  int width = 1024, height = 768;
  bool overwrite = false, withBody = false, keepOpen = false, validation = false;
  bool noPanel = false;
  bool printFrames = false, measure = false;
  std::optional<size_t> displayTriangles;
  std::optional<std::string> autosave;
  bool noAutosave = false, restore = false;
  bool cpu = false, gpu = false;
};

float parseFloat(const std::string& flag, const std::string& text, float lo, float hi) {
  char* end = nullptr;
  float v = std::strtof(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= lo && v <= hi))
    throw InputError(flag + " " + text + ": expected a number in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return v;
}

Options parseArgs(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
        throw InputError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      std::exit(0);
    } else if (a == "--body") {
      o.body = value();
    } else if (a == "--sketch") {
      o.sketch = value();
    } else if (a == "--replay") {
      o.replay = value();
    } else if (a == "--screenshot") {
      o.screenshot = value();
    } else if (a == "--export") {
      o.exportPath = value();
    } else if (a == "--save") {
      o.savePath = value();
    } else if (a == "--session") {
      o.sessionDir = value();
    } else if (a == "--open") {
      o.open = value();
    } else if (a == "--device") {
      o.device = value();
    } else if (a == "--pixel") {
      o.pixel = parseFloat(a, value(), 0.0002f, 0.05f);
    } else if (a == "--voxel") {
      o.voxel = parseFloat(a, value(), 0.001f, 0.1f);
    } else if (a == "--window") {
      std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 64 ||
          o.height < 64 || o.width > 8192 || o.height > 8192)
        throw InputError("--window " + v + ": expected WxH, each in [64, 8192]");
    } else if (a == "--overwrite") {
      o.overwrite = true;
    } else if (a == "--with-body") {
      o.withBody = true;
    } else if (a == "--keep-open") {
      o.keepOpen = true;
    } else if (a == "--no-panel") {
      o.noPanel = true;
    } else if (a == "--print-frames") {
      o.printFrames = true;
    } else if (a == "--measure") {
      o.measure = true;
    } else if (a == "--autosave") {
      o.autosave = value();
    } else if (a == "--no-autosave") {
      o.noAutosave = true;
    } else if (a == "--restore") {
      o.restore = true;
    } else if (a == "--display-triangles") {
      std::string v = value();
      char* end = nullptr;
      unsigned long long n = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end || v[0] == '-' || n > 100000000ull)
        throw InputError("--display-triangles " + v + ": expected a whole number in [0, 1e8]");
      o.displayTriangles = size_t(n);
    } else if (a == "--validation") {
      o.validation = true;
    } else if (a == "--cpu") {
      o.cpu = true;
    } else if (a == "--gpu") {
      o.gpu = true;
    } else {
      throw InputError("unknown option " + a + " (see --help)");
    }
  }
  if (o.cpu && (o.gpu || o.device))
    throw InputError("--cpu cannot be combined with --gpu or --device");
  if (o.measure && !o.replay)
    throw InputError("--measure needs --replay EVENTS.json");
  if (o.noAutosave && (o.autosave || o.restore))
    throw InputError("--no-autosave cannot be combined with --autosave or --restore");
  return o;
}

struct Glfw {
  Glfw() {
    if (!glfwInit())
      throw InputError("cannot open a window: glfwInit failed (is DISPLAY set?)");
  }
  ~Glfw() { glfwTerminate(); }
};

// Routes GLFW's callbacks into App::handle, and keeps the last cursor position so that replayed
// sketch positions can be turned into window pixels.
struct Loop {
  App* app = nullptr;
  GLFWwindow* window = nullptr;
  bool dirty = true;
  // Called before a key that writes a file (Ctrl+E export, Ctrl+S and Ctrl+Shift+S save), so
  // that a distance field still being built is finished and what is written is its garment.
  std::function<void()> beforeWrite;

  glm::vec2 windowSize() const {
    int w = 0, h = 0;
    glfwGetWindowSize(window, &w, &h);
    return {float(std::max(w, 1)), float(std::max(h, 1))};
  }
  // The panel (ui.h) sees each event first; what it does not take goes to the app, and the keys
  // its buttons send follow the same path as typed ones.
  Ui* ui = nullptr;

  // The views' part of the window: all of it but the panel's strip at the right.
  glm::vec2 viewSize() const {
    glm::vec2 size = windowSize();
    return {std::max(size.x - (ui ? ui->width() : 0.0f), 1.0f), size.y};
  }

  void handle(const InputEvent& e) {
    dirty = true;
    if (ui) {
      std::vector<InputEvent> actions;
      bool taken = ui->handle(e, windowSize(), *app, actions);
      for (const InputEvent& a : actions)
        dispatch(a);
      if (taken)
        return;
    }
    dispatch(e);
  }
  // The panel built for the frame about to be drawn; the keys its buttons send are handled.
  void panelFrame() {
    if (!ui)
      return;
    std::vector<InputEvent> actions;
    ui->frame(windowSize(), *app, actions);
    for (const InputEvent& a : actions)
      dispatch(a);
  }
  void dispatch(const InputEvent& e) {
    bool writes = e.type == EventType::Key && (e.mods & GLFW_MOD_CONTROL) &&
                  (e.key == GLFW_KEY_E || e.key == GLFW_KEY_S);
    if (writes && beforeWrite)
      beforeWrite();
    app->handle(e, viewSize());
  }
};

Loop* loopOf(GLFWwindow* window) {
  return static_cast<Loop*>(glfwGetWindowUserPointer(window));
}

void installCallbacks(GLFWwindow* window) {
  glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
    InputEvent e;
    e.type = EventType::Move;
    e.position = {x, y};
    loopOf(w)->handle(e);
  });
  glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int mods) {
    if (button > GLFW_MOUSE_BUTTON_MIDDLE)
      return;
    InputEvent e;
    e.type = action == GLFW_PRESS ? EventType::Press : EventType::Release;
    e.button = button == GLFW_MOUSE_BUTTON_LEFT    ? MouseButton::Left
               : button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::Right
                                                   : MouseButton::Middle;
    e.mods = mods;
    loopOf(w)->handle(e);
  });
  glfwSetScrollCallback(window, [](GLFWwindow* w, double dx, double dy) {
    InputEvent e;
    e.type = EventType::Scroll;
    e.scroll = {dx, dy};
    loopOf(w)->handle(e);
  });
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT)
      return;
    InputEvent e;
    e.type = EventType::Key;
    e.key = key;
    e.mods = mods;
    loopOf(w)->handle(e);
  });
  glfwSetCharCallback(window, [](GLFWwindow* w, unsigned codepoint) {
    InputEvent e;
    e.type = EventType::Text;
    char text[5];
    e.text = ImTextCharToUtf8(text, codepoint); // as UTF-8 (InputEvent::text)
    loopOf(w)->handle(e);
  });
  glfwSetFramebufferSizeCallback(window, [](GLFWwindow* w, int, int) { loopOf(w)->dirty = true; });
  glfwSetWindowRefreshCallback(window, [](GLFWwindow* w) { loopOf(w)->dirty = true; });
  glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
    InputEvent e;
    e.type = EventType::Drop;
    for (int i = 0; i < count; ++i)
      e.files.push_back(paths[i]);
    loopOf(w)->handle(e);
  });
}

// A replayed event ends a batch (one drawn frame) when it completes an action: a stroke, a key,
// a scroll or a screenshot. Moves in between are handled without drawing, as fast input would be.
bool endsBatch(const InputEvent& e) {
  return e.type != EventType::Move && e.type != EventType::Press;
}

void printMessages(App& app) {
  for (const std::string& m : app.takeMessages())
    std::printf("%s\n", m.c_str());
  std::fflush(stdout);
}

std::unique_ptr<Session> openSession(Body body, const SessionOptions& options,
                                     std::shared_ptr<ComputeDevice> compute) {
  auto start = std::chrono::steady_clock::now();
  std::string name = body.name;
  size_t triangles = body.mesh.triangleCount();
  auto session = std::make_unique<Session>(std::move(body), options, std::move(compute));
  std::printf(
      "body '%s': %zu triangles, distance field in %.0f ms\n", name.c_str(), triangles,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  std::fflush(stdout);
  return session;
}

int run(int argc, char** argv) {
  Options o = parseArgs(argc, argv);
  std::vector<ReplayEvent> replay;
  if (o.replay)
    replay = readReplay(*o.replay);
  std::optional<Sketch> initial;
  if (o.sketch)
    initial = readSketch(*o.sketch);
  std::optional<Document> opened;
  if (o.open)
    opened = readSession(*o.open);

  Glfw glfw;
  if (!glfwVulkanSupported())
    throw InputError("cannot open a window: GLFW finds no Vulkan loader");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  GLFWwindow* window =
      glfwCreateWindow(o.width, o.height, "garmentsketch-viewer", nullptr, nullptr);
  if (!window)
    throw InputError("cannot open a window: glfwCreateWindow failed");
  struct DestroyWindow {
    GLFWwindow* w;
    ~DestroyWindow() { glfwDestroyWindow(w); }
  } destroyWindow{window};

  gpu::ContextOptions contextOptions;
  contextOptions.allowSoftware = true; // the viewer must draw, on whatever device there is
  contextOptions.validation = o.validation;
  contextOptions.device = o.device.value_or("");
  contextOptions.graphics = true;
  contextOptions.deviceExtensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  uint32_t extensionCount = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&extensionCount);
  if (!extensions)
    throw InputError("cannot open a window: GLFW reports no Vulkan surface extensions");
  for (uint32_t i = 0; i < extensionCount; ++i)
    contextOptions.instanceExtensions.push_back(extensions[i]);
  std::string whyNot;
  std::unique_ptr<gpu::Context> ctx = gpu::Context::create(contextOptions, &whyNot);
  if (!ctx)
    throw InputError("cannot draw: " + whyNot);
  // The same rule as the command line's chooseComputePath: Vulkan compute on a hardware GPU,
  // the CPU reference on a software device unless --gpu or --device asks for it.
  bool hardware = ctx->device().type == "discrete" || ctx->device().type == "integrated";
  bool gpuCompute = !o.cpu && (o.gpu || o.device || hardware);
  std::printf("device: %s (%s); regeneration on the %s\n", ctx->device().name.c_str(),
              ctx->device().type.c_str(), gpuCompute ? "GPU (Vulkan)" : "CPU");
  // The GPU path computes on a context of its own on the same device, so that regeneration runs
  // on the session's worker while this thread draws (session.h, ComputeDevice).
  std::shared_ptr<ComputeDevice> compute;
  if (gpuCompute) {
    gpu::ContextOptions computeOptions;
    computeOptions.allowSoftware = true;
    computeOptions.validation = o.validation;
    computeOptions.device = std::to_string(ctx->device().index);
    compute = std::make_shared<ComputeDevice>();
    compute->context = gpu::Context::create(computeOptions, &whyNot);
    if (!compute->context)
      throw InputError("cannot compute on " + ctx->device().name + ": " + whyNot);
  }

  Body body;
  if (o.body) {
    body = loadBody(*o.body);
  } else {
    body = buildMannequin();
    body.name = "mannequin";
  }
  SessionOptions sessionOptions;
  sessionOptions.solver.field.voxel = o.voxel;
  sessionOptions.garment.panel.pixel = o.pixel;
  sessionOptions.gpuCompute = gpuCompute;
  // A software rasteriser spends a frame on every triangle, and at fine pixels a garment has
  // several per window pixel; a hardware GPU draws the full mesh at no cost worth saving. On
  // lavapipe 50000 (body 10000) against 100000 took the skirt at 1 mm from 78-107 to 74-77 ms on
  // screen and the worst frame from 140-153 to 97-112 ms (bench/RESULTS.md, eighth session), with
  // no difference to see at 800 x 600.
  sessionOptions.displayTriangles = o.displayTriangles.value_or(hardware ? 0 : 50000);
  sessionOptions.bodyDisplayTriangles = sessionOptions.displayTriangles / 5;
  sessionOptions.onResult = [] { glfwPostEmptyEvent(); }; // wakes glfwWaitEvents (thread-safe)
  sessionOptions.warmUp = true;
  if (initial)
    sessionOptions.settings = initial->settings;
  // A live window opens at once: its first session gets a coarse field (a few milliseconds), and
  // the field at the asked-for voxel builds on a thread like a voxel change, with its progress in
  // the status line. Replays build it here.
  constexpr float kStartVoxel = 0.03f;
  const bool fieldLater = !o.replay && o.voxel < kStartVoxel;
  SessionOptions firstOptions = sessionOptions;
  if (fieldLater) {
    firstOptions.solver.field.voxel = kStartVoxel;
    // Replaced once the field it waits for is built: a warm-up would only compete with that
    // build for the cores (and hold up the switch, which waits for the old worker).
    firstOptions.warmUp = false;
  }
  std::unique_ptr<Session> session = openSession(std::move(body), firstOptions, compute);

  AppOptions appOptions;
  appOptions.exportPath = o.exportPath;
  appOptions.savePath = o.savePath;
  appOptions.sessionDir = o.sessionDir;
  appOptions.overwrite = o.overwrite;
  appOptions.exportWithBody = o.withBody;
  if (o.screenshot)
    appOptions.screenshotPath = *o.screenshot;
  // Replays (tests, benchmarks) leave the user's autosave alone unless asked.
  std::string autosavePath = o.noAutosave ? ""
                             : o.autosave ? *o.autosave
                             : o.replay   ? ""
                                          : defaultAutosavePath();
  std::unique_ptr<Autosave> autosave;
  if (!autosavePath.empty()) {
    autosave = std::make_unique<Autosave>(autosavePath);
    if (!autosave->note().empty())
      std::printf("%s\n", autosave->note().c_str());
    appOptions.autosave = autosave.get();
  }
  App app(*session, appOptions);
  if (opened) {
    size_t layers = opened->layers.size();
    session->replaceDocument(std::move(*opened),
                             "opened " + *o.open + ": " + std::to_string(layers) + " layers");
    app.syncMode();
  }
  if (initial)
    session->replaceStrokes(initial->front.strokes, "opened " + *o.sketch,
                            initial->back ? initial->back->strokes : std::vector<Polyline2>{});
  if (o.restore) {
    InputEvent restore;
    restore.type = EventType::Key;
    restore.key = GLFW_KEY_R;
    restore.mods = GLFW_MOD_CONTROL;
    app.handle(restore, glm::vec2(float(o.width), float(o.height)));
  }

  // A dropped body replaces the session (a new distance field) and keeps the layers; a dropped
  // sketch replaces the active layer's strokes, a dropped session file the whole document. Faults
  // become messages. A new body or voxel needs a new Session (a new distance field, seconds at fine
  // voxels). On the CPU path it is built on a thread while the window goes on drawing and editing
  // the current one, with its progress in the status line; the layers as they are when it is ready
  // move over. The Vulkan compute path builds in place (it shares the renderer's queue), and so
  // do replays (the next event waits for it either way).
  struct PendingSession {
    std::future<std::unique_ptr<Session>> session;
    std::shared_ptr<std::atomic<float>> progress;
    std::string edit; // names the change in the new session's first status ("opened FILE")
    bool newBody = true;
  };
  std::optional<PendingSession> pending;
  auto adopt = [&](std::unique_ptr<Session> next, const std::string& edit, bool newBody) {
    // Every layer and the history move over, and the pixel if it was changed meanwhile; the old
    // worker is idle before the session goes.
    if (next->pixel() != session->pixel())
      next->setPixel(session->pixel());
    next->adoptDocument(*session, edit);
    app.setSession(*next, newBody);
    session = std::move(next);
    std::printf("%s\n", session->status().c_str());
  };
  auto replaceSession = [&](Body newBody, SessionOptions options, const std::string& edit,
                            bool sameBody) {
    if (o.replay) {
      adopt(openSession(std::move(newBody), options, compute), edit, !sameBody);
      return;
    }
    auto progress = std::make_shared<std::atomic<float>>(0.0f);
    options.solver.sdf.progress = [progress](float f) {
      progress->store(f);
      glfwPostEmptyEvent(); // wakes the event loop to show it (thread-safe)
    };
    pending = PendingSession{std::async(std::launch::async,
                                        [options, compute, b = std::move(newBody)]() mutable {
                                          return openSession(std::move(b), options, compute);
                                        }),
                             progress, edit, !sameBody};
  };

  if (fieldLater) {
    char edit[64];
    std::snprintf(edit, sizeof edit, "voxel %.1f mm", double(o.voxel) * 1e3);
    std::printf("building the distance field at a %.1f mm voxel...\n", double(o.voxel) * 1e3);
    replaceSession(session->body(), sessionOptions, edit, true);
  }

  // Adopts the pending session once it is built (waiting for it).
  auto finishPending = [&] {
    if (!pending)
      return;
    try {
      adopt(pending->session.get(), pending->edit, pending->newBody);
    } catch (const std::exception& e) {
      std::printf("cannot build the distance field: %s\n", e.what());
    }
    pending.reset();
    app.setBackgroundNote("");
  };

  auto openDropped = [&](const std::string& path) {
    const std::string ext = lowerExtension(path);
    try {
      if (isSessionFile(path)) {
        Document doc = readSession(path);
        size_t layers = doc.layers.size();
        session->replaceDocument(std::move(doc),
                                 "opened " + path + ": " + std::to_string(layers) + " layers");
        app.syncMode();
        std::printf("%s\n", session->status().c_str());
      } else if (ext == ".json") {
        Sketch sketch = readSketch(path);
        session->replaceStrokes(sketch.front.strokes, "opened " + path,
                                sketch.back ? sketch.back->strokes : std::vector<Polyline2>{});
        std::printf("opened %s: %zu strokes\n", path.c_str(), sketch.front.strokes.size());
      } else {
        if (pending) {
          std::printf("cannot open %s: a distance field is still being built\n", path.c_str());
          return;
        }
        sessionOptions.garment.panel.pixel = session->pixel();
        replaceSession(loadBody(path), sessionOptions, "opened " + path, false);
      }
    } catch (const std::exception& e) {
      std::printf("cannot open %s: %s\n", path.c_str(), e.what());
    }
  };

  int status = 0;
  {
    Renderer renderer(*ctx, window);
    std::unique_ptr<Ui> ui;
    if (!o.noPanel) {
      float scaleX = 1.0f, scaleY = 1.0f;
      glfwGetWindowContentScale(window, &scaleX, &scaleY);
      ui = std::make_unique<Ui>(*ctx, renderer, std::max(scaleX, scaleY));
    }
    Loop loop{&app, window, true, {}, ui.get()};
    loop.beforeWrite = finishPending;
    glfwSetWindowUserPointer(window, &loop);
    installCallbacks(window);
    glm::vec2 origin = app.frontOrigin(loop.viewSize());
    std::printf("front view: window %.0fx%.0f, pixel (0, 0) at %.6f %.6f m, %.8f m per pixel\n",
                loop.windowSize().x, loop.windowSize().y, origin.x, origin.y,
                app.frontScale(loop.viewSize()));
    std::fflush(stdout);

    uint64_t shownGarment = session->garmentVersion();
    const Session* shownSession = session.get();
    size_t next = 0;
    bool replaying = o.replay.has_value();
    bool finalShot = false;
    std::string lastTitle;
    // --measure: the edit being measured, from its batch until its garment is on screen, with
    // the intervals between the frames drawn meanwhile (a live window keeps drawing while the
    // worker regenerates: the user may orbit or draw on).
    struct Measure {
      bool active = false;
      uint64_t edit = 0;
      Clock::time_point start, lastFrame;
      std::vector<double> intervals;
    } measure;
    // The first frame that drew the current edit's garments (display meshes, maybe, with the full
    // meshes still being made), and the edit it was.
    Clock::time_point shownAt = Clock::now();
    uint64_t shownAtEdit = ~uint64_t(0);
    int measuredEdits = 0;
    constexpr std::chrono::milliseconds kBusyFrameInterval(40);
    Clock::time_point lastFrameStart = Clock::now();
    while (!glfwWindowShouldClose(window)) {
      // A replay waits for each regeneration before its next event, so that what it shows and
      // exports does not depend on the machine's speed; live input never waits.
      if (replaying && !o.measure)
        session->waitIdle();
      bool unshown = shownGarment != session->garmentVersion() || shownSession != session.get();
      if (measure.active) {
        glfwPollEvents();
        loop.dirty = true;
      } else if (replaying && !o.measure && unshown) {
        // The last edit's garment is drawn (and reported) before the next event is played.
        glfwPollEvents();
        loop.dirty = true;
      } else if (replaying && next < replay.size()) {
        glfwPollEvents();
        while (next < replay.size()) {
          ReplayEvent r = replay[next++];
          if (r.sketchPosition)
            r.event.position = glm::dvec2(app.sketchToWindow(r.sketch, loop.viewSize()));
          if (r.layerPosition)
            r.event.position = glm::dvec2(app.layerRowToWindow(r.layer, r.swatch));
          if (r.panelPosition)
            r.event.position = glm::dvec2(app.panelToWindow(r.panel, r.profile, loop.viewSize()));
          if (!r.panelButton.empty()) {
            std::optional<glm::vec2> at = ui ? ui->buttonCentre(r.panelButton) : std::nullopt;
            if (at)
              r.event.position = glm::dvec2(*at);
            else
              std::printf("replay: event %zu: no panel button '%s' (hidden, or --no-panel?)\n",
                          next - 1, r.panelButton.c_str());
          }
          loop.handle(r.event);
          if (endsBatch(r.event))
            break;
        }
        if (o.measure && session->editVersion() != measure.edit) {
          measure = Measure{true, session->editVersion(), Clock::now(), Clock::now(), {}};
          loop.dirty = true;
        }
      } else if (replaying) {
        if (o.screenshot && !finalShot) {
          InputEvent shot;
          shot.type = EventType::Screenshot;
          shot.file = *o.screenshot;
          loop.handle(shot);
          finalShot = true;
        } else if (!o.keepOpen) {
          break;
        } else {
          replaying = false;
        }
      } else if (!loop.dirty) {
        if (pending)
          glfwWaitEventsTimeout(0.25);
        else
          glfwWaitEvents();
      } else {
        glfwPollEvents();
      }
      for (const std::string& file : app.takeDroppedFiles()) {
        openDropped(file);
        loop.dirty = true;
      }
      if (std::optional<float> voxel = app.takeVoxelRequest(); voxel && !pending) {
        // A new distance field: a new Session on the same body, keeping the layers and pixel.
        std::printf("building the distance field at a %.1f mm voxel...\n", double(*voxel) * 1e3);
        std::fflush(stdout);
        sessionOptions.solver.field.voxel = *voxel;
        sessionOptions.garment.panel.pixel = session->pixel();
        char edit[64];
        std::snprintf(edit, sizeof edit, "voxel %.1f mm", double(*voxel) * 1e3);
        replaceSession(session->body(), sessionOptions, edit, true);
        loop.dirty = true;
      }
      if (pending) {
        if (pending->session.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
          finishPending();
        } else {
          char note[96];
          std::snprintf(note, sizeof note, "building the distance field, %.0f%%",
                        100.0 * double(pending->progress->load()));
          app.setBackgroundNote(note);
        }
        loop.dirty = true;
      }
      if (app.quitRequested())
        glfwSetWindowShouldClose(window, GLFW_TRUE);
      // A software rasteriser draws on the cores the worker regenerates on: while it does, frames
      // are spaced kBusyFrameInterval apart (25 fps, still fluid) and the rest of the time goes
      // to the worker. The wait ends the moment its result is ready, which is then drawn at once.
      if (!hardware && loop.dirty && session->busy())
        session->waitForResult(lastFrameStart + kBusyFrameInterval);
      if (session->poll())
        loop.dirty = true;
      printMessages(app);
      if (!loop.dirty)
        continue;
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(window, &fw, &fh);
      glm::uvec2 framebuffer(uint32_t(std::max(fw, 0)), uint32_t(std::max(fh, 0)));
      loop.panelFrame();
      app.setPanelShown(ui && ui->width() > 0.0f);
      // The views get the framebuffer's columns left of the panel.
      const glm::vec2 viewSize = loop.viewSize();
      framebuffer.x = uint32_t(
          std::lround(double(framebuffer.x) * double(viewSize.x) / double(loop.windowSize().x)));
      FrameParams params = app.frame(renderer, viewSize, framebuffer);
      params.viewportWidth = framebuffer.x;
      if (ui)
        params.recordUi = [&ui](VkCommandBuffer cmd) { ui->record(cmd); };
      std::optional<std::string> shotFile = app.takeScreenshotRequest();
      PreviewImage shot;
      auto frameStart = std::chrono::steady_clock::now();
      lastFrameStart = frameStart;
      bool drawn = renderer.drawFrame(params, shotFile ? &shot : nullptr);
      double frameMs =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frameStart)
              .count();
      if (drawn && measure.active) {
        Clock::time_point now = Clock::now();
        measure.intervals.push_back(
            std::chrono::duration<double, std::milli>(now - measure.lastFrame).count());
        measure.lastFrame = now;
      }
      if (drawn) {
        loop.dirty = false;
        session->framePresented();
        if (session->shown() && shownAtEdit != session->editVersion()) {
          shownAt = Clock::now();
          shownAtEdit = session->editVersion();
        }
        if ((shownGarment != session->garmentVersion() || shownSession != session.get()) &&
            !session->busy()) {
          shownGarment = session->garmentVersion();
          shownSession = session.get();
          if (session->hasGarment())
            std::printf(
                "garment on screen %.0f ms after the edit, complete after %.0f (regeneration %.0f "
                "ms, %.0f ms with full meshes, frame %.0f ms): %zu triangles at a %.2g mm pixel\n",
                std::chrono::duration<double, std::milli>(shownAt - session->garmentEditTime())
                    .count(),
                std::chrono::duration<double, std::milli>(Clock::now() - session->garmentEditTime())
                    .count(),
                session->lastRegenerationMs(), session->lastCompleteMs(), frameMs,
                session->triangleCount(), double(session->pixel()) * 1e3);
        }
        if (measure.active && !session->busy() && shownGarment == session->garmentVersion()) {
          // This edit's result (a garment, or none for an open outline) is on screen.
          measure.active = false;
          if (session->hasGarment()) {
            std::vector<double> sorted = measure.intervals;
            std::sort(sorted.begin(), sorted.end());
            double elapsed =
                std::chrono::duration<double, std::milli>(measure.lastFrame - measure.start)
                    .count();
            auto since = [&](Clock::time_point t) {
              return std::chrono::duration<double, std::milli>(t - session->garmentEditTime())
                  .count();
            };
            std::printf("measure: edit %d: on screen %.1f ms after the edit (regeneration %.1f "
                        "ms), complete after %.1f ms; %zu frames meanwhile, %.1f fps, median "
                        "interval %.1f ms, worst %.1f ms; %zu triangles\n",
                        ++measuredEdits, since(shownAt), session->lastRegenerationMs(),
                        since(measure.lastFrame), sorted.size(),
                        elapsed > 0 ? 1000.0 * double(sorted.size()) / elapsed : 0.0,
                        sorted.empty() ? 0.0 : sorted[sorted.size() / 2],
                        sorted.empty() ? 0.0 : sorted.back(), session->triangleCount());
            std::fflush(stdout);
          }
        }
        if (shotFile) {
          writePng(shot, *shotFile);
          std::printf("wrote %s (%dx%d)\n", shotFile->c_str(), shot.width, shot.height);
        }
      } else if (shotFile) {
        InputEvent again; // not drawn (minimised): keep the request for the next frame
        again.type = EventType::Screenshot;
        again.file = *shotFile;
        app.handle(again, loop.viewSize());
      }
      app.setFrameMs(frameMs);
      if (o.printFrames && drawn)
        std::printf("frame %.1f ms\n", frameMs);
      std::string title = "garmentsketch-viewer | " + app.statusLine();
      if (title != lastTitle) {
        glfwSetWindowTitle(window, title.c_str());
        lastTitle = title;
      }
    }
    printMessages(app);
  }

  // A session being built, then the session, finish their device work and free it before the
  // messages are read (the app is not used again).
  pending.reset();
  session.reset();
  std::vector<std::string> messages = ctx->validationMessages();
  if (compute)
    for (std::string& m : compute->context->validationMessages())
      messages.push_back("compute: " + std::move(m));
  if (!messages.empty()) {
    for (const std::string& m : messages)
      std::fprintf(stderr, "validation: %s\n", m.c_str());
    std::fprintf(stderr, "garmentsketch-viewer: %zu validation messages\n", messages.size());
    status = 3;
  }
  return status;
}

} // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const gs::InputError& e) {
    std::fprintf(stderr, "garmentsketch-viewer: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "garmentsketch-viewer: %s\n", e.what());
    return 4;
  }
}
