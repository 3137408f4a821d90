// The Vulkan runtime on whatever device is here (lavapipe in CI), validation layer on.
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "builtin_programs.h"
#include "gpu_test_util.h"
#include "vk_context.h"
#include "vk_program.h"

using namespace gs;
using namespace gs::gpu;

TEST_CASE("listDevices reports each device with its limits", "[vulkan]") {
  std::string error;
  std::vector<DeviceInfo> devices = listDevices(&error);
  if (devices.empty()) {
    WARN("skipped: no Vulkan device (" << error << ")");
    return;
  }
  for (size_t i = 0; i < devices.size(); ++i) {
    const DeviceInfo& d = devices[i];
    CAPTURE(i, d.name, d.type);
    CHECK(d.index == i);
    CHECK(!d.name.empty());
    CHECK((d.type == "discrete" || d.type == "integrated" || d.type == "virtual" ||
           d.type == "cpu" || d.type == "other"));
    CHECK(d.maxStorageBufferRange >= (1u << 27) - 1); // Vulkan requires 2^27 bytes
    CHECK(d.maxComputeWorkGroupInvocations >= 128);
  }
}

TEST_CASE("an explicit device that matches nothing is refused with a reason", "[vulkan]") {
  ContextOptions options;
  options.device = "no-such-device-name";
  std::string whyNot;
  std::unique_ptr<Context> ctx = Context::create(options, &whyNot);
  CHECK(!ctx);
  CAPTURE(whyNot);
  bool noVulkan = whyNot.rfind("no Vulkan", 0) == 0;
  CHECK((noVulkan || whyNot.find("no-such-device-name") != std::string::npos));
}

TEST_CASE("a software device is refused unless allowed", "[vulkan]") {
  std::vector<DeviceInfo> devices = listDevices(nullptr);
  bool hardware = false;
  for (const DeviceInfo& d : devices)
    hardware = hardware || d.type == "discrete" || d.type == "integrated";
  if (devices.empty() || hardware || std::getenv("GARMENTSKETCH_DEVICE"))
    return; // nothing to show here (or the environment names a device, overriding the rules)
  std::string whyNot;
  CHECK(!Context::create(ContextOptions{}, &whyNot));
  CAPTURE(whyNot);
  CHECK(whyNot.rfind("no hardware GPU: ", 0) == 0);
  CHECK(whyNot.find(devices[0].name) != std::string::npos);
}

TEST_CASE("buffers round-trip through device-local and host-visible memory", "[vulkan]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  for (MemoryKind kind : {MemoryKind::DeviceLocal, MemoryKind::HostVisible}) {
    std::vector<uint32_t> data(1000);
    std::iota(data.begin(), data.end(), 7u);
    Buffer buffer = gpu->createBuffer(data.size() * 4, kind, "round trip");
    CHECK(buffer.size() == 4000);
    gpu->upload(buffer, data.data(), data.size() * 4);
    std::vector<uint32_t> back(data.size(), 0);
    gpu->readback(buffer, back.data(), back.size() * 4);
    CHECK(back == data);
    // A sub-range lands where asked.
    uint32_t patch[2] = {111, 222};
    gpu->upload(buffer, patch, 8, 40);
    uint32_t out[3] = {};
    gpu->readback(buffer, out, 12, 36);
    CHECK(out[0] == data[9]);
    CHECK(out[1] == 111);
    CHECK(out[2] == 222);
  }
  Buffer moved = gpu->createBuffer(16, MemoryKind::DeviceLocal, "moved");
  Buffer target = std::move(moved);
  CHECK(!moved);
  CHECK(target);
  CHECK_THROWS_AS(gpu->createBuffer(0, MemoryKind::DeviceLocal, "empty"), VulkanError);
  uint32_t tooMuch[8] = {};
  CHECK_THROWS_AS(gpu->upload(target, tooMuch, sizeof(tooMuch), 0), VulkanError);
}

// 1000 threads is not a multiple of the local size 64: the last workgroup's 24 extra invocations
// must be dropped by the shader's guard, leaving the sentinel past the end untouched.
TEST_CASE("a dispatch covers a thread count that is not a multiple of the workgroup", "[vulkan]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  Program program(*gpu, fillSequenceProgram());
  CHECK(program.localSize() == glm::uvec3(64, 1, 1));
  for (uint32_t count : {1u, 63u, 64u, 65u, 1000u}) {
    CAPTURE(count);
    const uint32_t capacity = 1100, sentinel = 0xDEADBEEF;
    Buffer values = gpu->createBuffer(capacity * 4, MemoryKind::DeviceLocal, "values");
    CommandBatch batch(*gpu);
    batch.beginStage("fill");
    batch.fill(values, sentinel);
    batch.endStage();
    batch.barrier();
    batch.beginStage("nothing"); // records no command: not reported
    batch.endStage();
    batch.beginStage("sequence");
    FillSequencePush push{count, 3, 5, 0};
    batch.dispatch(program, {{values}}, push, glm::uvec3(count, 1, 1));
    batch.endStage();
    batch.submit();
    std::vector<uint32_t> out(capacity);
    gpu->readback(values, out.data(), capacity * 4);
    for (uint32_t i = 0; i < capacity; ++i) {
      CAPTURE(i);
      REQUIRE(out[i] == (i < count ? 3 * i + 5 : sentinel));
    }
    std::vector<StageTime> stages = batch.stageTimes();
    REQUIRE(stages.size() == 2);
    CHECK(stages[0].name == "fill");
    CHECK(stages[1].name == "sequence");
    CHECK(stages[1].ms >= 0.0);
  }
}

TEST_CASE("dispatch checks push-constant size and binding count", "[vulkan]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  Program program(*gpu, fillSequenceProgram());
  Buffer values = gpu->createBuffer(64, MemoryKind::DeviceLocal, "values");
  CommandBatch batch(*gpu);
  FillSequencePush push{16, 1, 0, 0};
  uint32_t shortPush = 0;
  CHECK_THROWS_AS(batch.dispatch(program, {{values}}, shortPush, glm::uvec3(16, 1, 1)),
                  VulkanError);
  CHECK_THROWS_AS(batch.dispatch(program, {}, push, glm::uvec3(16, 1, 1)), VulkanError);
  CHECK_THROWS_AS(batch.dispatch(program, {{values, values}}, push, glm::uvec3(16, 1, 1)),
                  VulkanError);
  CHECK_THROWS_AS(batch.dispatch(program, {{values}}, push, glm::uvec3(1u << 31, 1, 1)),
                  VulkanError);
  // A declared layout that disagrees with the shader is refused when the program is made.
  ProgramDesc wrong = fillSequenceProgram();
  wrong.bindings = {1, 1};
  CHECK_THROWS_AS(Program(*gpu, wrong), VulkanError);
  wrong = fillSequenceProgram();
  wrong.pushConstantBytes = 8;
  CHECK_THROWS_AS(Program(*gpu, wrong), VulkanError);
}

TEST_CASE("reflection reads local size, bindings and push-constant size", "[vulkan]") {
  ProgramDesc desc = fillSequenceProgram();
  ShaderReflection r = reflectSpirv(desc.spirv, desc.spirvBytes, desc.name);
  CHECK(r.localSize == glm::uvec3(64, 1, 1));
  CHECK(r.bindings == std::vector<uint32_t>{1});
  CHECK(r.pushConstantBytes == 16);
  uint32_t garbage[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK_THROWS_AS(reflectSpirv(garbage, sizeof(garbage), "garbage"), VulkanError);
}

TEST_CASE("a failed VkResult names the call, the place and the result", "[vulkan]") {
  try {
    GS_VK_CHECK(VK_ERROR_OUT_OF_DEVICE_MEMORY);
    FAIL("no throw");
  } catch (const VulkanError& e) {
    std::string what = e.what();
    CAPTURE(what);
    CHECK(what.find("VK_ERROR_OUT_OF_DEVICE_MEMORY") != std::string::npos);
    CHECK(what.find("test_vulkan_gpu.cpp:") != std::string::npos);
    CHECK(e.result() == VK_ERROR_OUT_OF_DEVICE_MEMORY);
  }
  CHECK(vkResultName(VK_ERROR_DEVICE_LOST) == "VK_ERROR_DEVICE_LOST");
  CHECK(vkResultName(VkResult(-123456)) == "VkResult(-123456)");
  CHECK_NOTHROW(GS_VK_CHECK(VK_SUCCESS));
}

TEST_CASE("a buffer past the allocation limit is refused", "[vulkan]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  // Refused with a VulkanError naming the buffer and the limit, before Vulkan is asked.
  if (gpu->device().maxAllocationSize)
    CHECK_THROWS_AS(
        gpu->createBuffer(gpu->device().maxAllocationSize + 1, MemoryKind::DeviceLocal, "too big"),
        VulkanError);
}

TEST_CASE("the validation layer reports misuse and the helper sees it", "[vulkan]") {
  test::GpuTestContext gpu; // this case's own context stays clean
  if (!gpu)
    return;
  std::unique_ptr<Context> other = test::makeTestContext();
  REQUIRE(other);
  // Provoke a message the layer always reports: a buffer with zero usage flags.
  auto info = vkStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = 64;
  info.usage = 0;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkResult result = vkCreateBuffer(other->vkDevice(), &info, nullptr, &buffer);
  if (result == VK_SUCCESS)
    vkDestroyBuffer(other->vkDevice(), buffer, nullptr);
  CHECK(!other->validationMessages().empty());
  other->clearValidationMessages();
  CHECK(other->validationMessages().empty());
}

TEST_CASE("synchronization validation reports a missing barrier", "[vulkan]") {
#if defined(__SANITIZE_ADDRESS__)
  WARN("skipped: the AddressSanitizer build runs core validation only (compute/vk_context.cpp)");
  return;
#endif
  test::GpuTestContext gpu; // this case's own context stays clean
  if (!gpu)
    return;
  std::unique_ptr<Context> other = test::makeTestContext();
  REQUIRE(other);
  // A fill and a dispatch writing the same buffer with no barrier between them: a write after
  // write hazard that only synchronization validation sees.
  Program program(*other, fillSequenceProgram());
  Buffer values = other->createBuffer(256 * 4, MemoryKind::DeviceLocal, "values");
  CommandBatch batch(*other);
  batch.fill(values, 0u);
  FillSequencePush push{256, 1, 0, 0};
  batch.dispatch(program, {{values}}, push, glm::uvec3(256, 1, 1));
  batch.submit();
  std::vector<std::string> messages = other->validationMessages();
  bool hazard = false;
  for (const std::string& m : messages)
    hazard |= m.find("SYNC-HAZARD") != std::string::npos;
  CAPTURE(messages.size());
  CHECK(hazard);
  other->clearValidationMessages();
}
