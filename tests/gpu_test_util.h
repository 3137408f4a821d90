#pragma once
// Helpers for the GPU tests: a validated Context on any device (lavapipe included), or a warned
// skip when the machine has no Vulkan device at all; the outline stages' shared set-up.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "mannequin.h"
#include "outline.h"
#include "vk_context.h"

namespace gs::test {

// A Context with allowSoftware and validation on, or null after WARN("skipped: no Vulkan device")
// when there is no loader, driver or device. Any other refusal (e.g. the validation layer is
// missing) fails the test: CI must run these tests validated.
inline std::unique_ptr<gpu::Context> makeTestContext() {
  gpu::ContextOptions options;
  options.allowSoftware = true;
  options.validation = true;
  std::string whyNot;
  std::unique_ptr<gpu::Context> ctx = gpu::Context::create(options, &whyNot);
  if (!ctx) {
    if (whyNot.rfind("no Vulkan", 0) == 0) {
      WARN("skipped: no Vulkan device (" << whyNot << ")");
      return nullptr;
    }
    FAIL("cannot create a Vulkan context: " << whyNot);
  }
  return ctx;
}

// Checks that the validation layer said nothing since the context was made (or last cleared).
inline void checkValidationClean(const gpu::Context& ctx) {
  std::vector<std::string> messages = ctx.validationMessages();
  for (const std::string& m : messages)
    UNSCOPED_INFO(m);
  CHECK(messages.empty());
}

// Creates the context for one test case and checks validation when the case ends, also when it
// throws. Usage: `GpuTestContext gpu; if (!gpu) return; gpu->...`.
struct GpuTestContext {
  std::unique_ptr<gpu::Context> ctx = makeTestContext();
  ~GpuTestContext() {
    if (ctx)
      checkValidationClean(*ctx);
  }
  explicit operator bool() const { return ctx != nullptr; }
  gpu::Context* operator->() const { return ctx.get(); }
  gpu::Context& operator*() const { return *ctx; }
};

// The outline GPU tests' body: the procedural mannequin, built once per test program.
inline const Body& mannequin() {
  static Body body = buildMannequin();
  return body;
}

// The outline tests' solver options: a coarse field (15 mm) keeps the tests fast, and both paths
// see the same field.
inline OutlineSolverOptions outlineSolverOptions() {
  OutlineSolverOptions options;
  options.field.voxel = 0.015f;
  return options;
}

// The CPU reference solver over mannequin() with outlineSolverOptions(), made once per program.
inline OutlineSolver& outlineCpuSolver() {
  static OutlineSolver solver(mannequin().mesh, outlineSolverOptions());
  return solver;
}

// The shipped example sketches (examples/*.json), by name without the extension, sorted.
inline std::vector<std::string> exampleNames() {
  std::vector<std::string> names;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(GS_SOURCE_DIR) + "/examples"))
    if (entry.path().extension() == ".json")
      names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

} // namespace gs::test
