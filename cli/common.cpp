#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <unistd.h>

#include "body_io.h"
#include "commands.h"
#include "error.h"
#include "file_util.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "preview.h"
#include "vk_context.h"

namespace gs::cli {

std::vector<OptionSpec> pathOptions() {
  return {{"--gpu", "", "run the Vulkan path even on a software device (lavapipe)"},
          {"--cpu", "", "run the CPU reference path"},
          {"--device", "NAME|INDEX", "Vulkan device to use (or env GARMENTSKETCH_DEVICE)"}};
}

ComputePath::ComputePath() = default;
ComputePath::ComputePath(ComputePath&&) noexcept = default;
ComputePath::~ComputePath() = default;

ComputePath chooseComputePath(const Args& args) {
  ComputePath path;
  bool forceGpu = args.flag("--gpu") || args.value("--device").has_value();
  if (forceGpu && args.flag("--cpu"))
    throw UsageError("--cpu cannot be combined with --gpu or --device");
  if (args.flag("--cpu")) {
    path.description = "CPU (--cpu)";
    return path;
  }
  gpu::ContextOptions options;
  options.allowSoftware = forceGpu;
  options.device = args.valueOr("--device", "");
  std::string whyNot;
  path.gpu = gpu::Context::create(options, &whyNot);
  if (path.gpu) {
    const gpu::DeviceInfo& device = path.gpu->device();
    path.description = "GPU, Vulkan on " + device.name + " (" + device.type + ")";
  } else if (forceGpu) {
    throw InputError("cannot run the Vulkan path: " + whyNot);
  } else {
    path.description = "CPU (" + whyNot + ")";
  }
  return path;
}

bool runGpuStage(ComputePath& path, const char* stage, const std::function<void()>& work) {
  try {
    if (const char* fake = std::getenv("GARMENTSKETCH_FAKE_GPU_ERROR")) {
      if (std::strcmp(fake, "device-lost") == 0)
        throw gpu::VulkanError(
            "VK_ERROR_DEVICE_LOST injected by GARMENTSKETCH_FAKE_GPU_ERROR=device-lost",
            VK_ERROR_DEVICE_LOST);
      if (std::strcmp(fake, "out-of-device-memory") == 0)
        throw gpu::VulkanError("VK_ERROR_OUT_OF_DEVICE_MEMORY injected by "
                               "GARMENTSKETCH_FAKE_GPU_ERROR=out-of-device-memory",
                               VK_ERROR_OUT_OF_DEVICE_MEMORY);
    }
    work();
    return true;
  } catch (const gpu::VulkanError& error) {
    if (error.result() != VK_ERROR_DEVICE_LOST && error.result() != VK_ERROR_OUT_OF_DEVICE_MEMORY)
      throw;
    std::fprintf(stderr, "warning: the GPU stage '%s' failed (%s); running it on the CPU instead\n",
                 stage, error.what());
    path.gpu.reset(); // a lost device is not used again; the next stages take the CPU path
    path.description = "CPU (after a GPU failure)";
    return false;
  }
}

OptionSpec bodyOption() {
  return {"--body", "FILE", "body mesh (.glb, .gltf, .obj); default: the built-in mannequin"};
}

Body loadBodyOrMannequin(const Args& args) {
  if (auto file = args.value("--body"))
    return loadBody(*file);
  Body body = buildMannequin();
  body.name = "mannequin";
  return body;
}

void checkGarmentOutputs(const Args& args, const std::string& out) {
  checkOutputFile(out, "glTF", {".glb", ".gltf"});
  if (auto obj = args.value("--obj"))
    checkOutputFile(*obj, "OBJ", {".obj"});
  if (auto png = args.value("--png"))
    checkOutputFile(*png, "PNG", {".png"});
}

void writeGarmentFiles(const Args& args, ExportScene scene, const Body& body,
                       const std::string& out) {
  bool withBody = args.flag("--with-body");
  if (withBody)
    scene.meshes.push_back(bodyExportMesh(body));
  saveGltf(scene, out);
  std::printf("wrote %s\n", out.c_str());
  if (auto obj = args.value("--obj")) {
    saveObj(scene, *obj);
    std::printf("wrote %s\n", obj->c_str());
  }
  if (auto png = args.value("--png")) {
    if (!withBody)
      scene.meshes.push_back(bodyExportMesh(body));
    PreviewOptions preview;
    preview.bodyMesh = int(scene.meshes.size()) - 1;
    writePng(renderPreview(scene, preview), *png);
    std::printf("wrote %s\n", png->c_str());
  }
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(::isatty(2) != 0) {}

Progress::~Progress() {
  if (tty_ && last_ >= 0)
    std::fprintf(stderr, "\r%*s\r", int(label_.size()) + 6, "");
}

void Progress::operator()(float fraction) {
  int percent = int(fraction * 100.0f);
  if (!tty_ || percent == last_)
    return;
  last_ = percent;
  std::fprintf(stderr, "\r%s %3d%%", label_.c_str(), percent);
  std::fflush(stderr);
}

} // namespace gs::cli
