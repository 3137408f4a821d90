// garmentsketch info: Vulkan devices and limits, which path commands would take, versions, and
// optionally a body's report.
#include <cstdio>

#include "body_io.h"
#include "body_report.h"
#include "commands.h"
#include "vk_context.h"

namespace gs::cli {

int runInfo(const std::vector<std::string>& argv) {
  CommandSpec spec{
      "info",
      "Lists Vulkan devices with their limits, says which path commands take "
      "by default, and prints versions. With --body, also reports the body.",
      {{"--body", "FILE", "also report this body's triangles, bounds, closure, joints"}}};
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  std::printf("garmentsketch %s (C++%ld, Vulkan headers 1.%d.%d, tinygltf %s)\n", GS_VERSION,
              __cplusplus / 100 % 100, VK_API_VERSION_MINOR(VK_HEADER_VERSION_COMPLETE),
              VK_API_VERSION_PATCH(VK_HEADER_VERSION_COMPLETE), GS_TINYGLTF_VERSION);
  std::string error;
  std::vector<gpu::DeviceInfo> devices = gpu::listDevices(&error);
  if (devices.empty()) {
    std::printf("Vulkan: %s\n", error.empty() ? "no devices" : error.c_str());
  } else {
    for (const gpu::DeviceInfo& d : devices) {
      std::printf("device %u: %s (%s), Vulkan %s, driver %s\n", d.index, d.name.c_str(),
                  d.type.c_str(), d.apiVersion.c_str(), d.driverVersion.c_str());
      std::printf("  max storage buffer range %s MiB, max allocation %s MiB, device-local %s MiB\n",
                  withThousands(d.maxStorageBufferRange >> 20).c_str(),
                  withThousands(d.maxAllocationSize >> 20).c_str(),
                  withThousands(d.deviceLocalBytes >> 20).c_str());
      std::printf("  workgroup invocations %u, subgroup %u, timestamps %s (%.3g ns a tick)\n",
                  d.maxComputeWorkGroupInvocations, d.subgroupSize, d.timestamps ? "yes" : "no",
                  d.timestampPeriodNs);
    }
  }
  std::string whyNot;
  auto context = gpu::Context::create({}, &whyNot);
  if (context)
    std::printf("default path: GPU, Vulkan on %s\n", context->device().name.c_str());
  else
    std::printf("default path: CPU (%s)\n", whyNot.c_str());
  if (auto file = args.value("--body"))
    std::printf("%s\n", describeBody(loadBody(*file)).c_str());
  return 0;
}

} // namespace gs::cli
