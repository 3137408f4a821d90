// garmentsketch: the command line. Dispatches to a subcommand and turns its faults into one
// stderr line and an exit code (0 ok, 1 bad input, 2 usage).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.h"
#include "error.h"
#include "vk_context.h"

namespace {

const char* kUsage =
    "usage: garmentsketch <command> [options]\n"
    "\n"
    "Turns strokes into garment meshes fitted to a body.\n"
    "\n"
    "commands:\n"
    "  info        Vulkan devices, their limits, and versions\n"
    "  mannequin   build the built-in mannequin body and export it (.glb, .gltf, .obj)\n"
    "  sdf         the signed distance field of a body, written as NRRD\n"
    "  outline     a garment from an outline sketch (Turquin et al. 2004), front and back\n"
    "  axes        the body and arm axes that profile garments are drawn along\n"
    "  profile     garments from profile strokes along the body's axes (marching cubes)\n"
    "  demo        mannequin, its field on the GPU and the CPU, and the example garments\n"
    "\n"
    "Run 'garmentsketch <command> --help' for a command's options.\n";

} // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::string command = args.front();
  args.erase(args.begin());
  try {
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (command == "--version") {
      std::printf("garmentsketch %s\n", GS_VERSION);
      return 0;
    }
    if (command == "info")
      return gs::cli::runInfo(args);
    if (command == "mannequin")
      return gs::cli::runMannequin(args);
    if (command == "sdf")
      return gs::cli::runSdf(args);
    if (command == "outline")
      return gs::cli::runOutline(args);
    if (command == "axes")
      return gs::cli::runAxes(args);
    if (command == "profile")
      return gs::cli::runProfile(args);
    if (command == "demo")
      return gs::cli::runDemo(args);
    std::fprintf(stderr, "garmentsketch: unknown command '%s'\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const gs::cli::UsageError& e) {
    std::fprintf(stderr, "garmentsketch: %s\n", e.what());
    return 2;
  } catch (const gs::InputError& e) {
    std::fprintf(stderr, "garmentsketch %s: %s\n", command.c_str(), e.what());
    return 1;
  } catch (const gs::gpu::VulkanError& e) {
    std::fprintf(stderr, "garmentsketch %s: Vulkan failure: %s\n", command.c_str(), e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "garmentsketch %s: out of memory\n", command.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "garmentsketch %s: internal error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
