#pragma once
// Memory limits of the command line: a grid or pixel size whose buffers would not fit the host's
// (or the device's) memory is refused before anything is allocated, with a message giving the
// memory it would need, what is available, and the finest size that fits. The per-sample costs
// are the stages' own allocations (see limits.cpp), so the check is an estimate from above.
#include <cstdint>
#include <string>

#include "grid.h"

namespace gs::cli {

// Bytes the host can give this process now: MemAvailable of /proc/meminfo, else the physical
// memory; the lower of that and RLIMIT_AS / RLIMIT_DATA when those are set.
uint64_t availableHostBytes();

// "1.5 GiB", "820 MiB", "3.2 PiB".
std::string formatBytes(double bytes);

// What one grid sample costs on each side, and what there is. deviceBytes = 0: no device used.
struct GridCost {
  double hostBytesPerSample = 0.0;
  double deviceBytesPerSample = 0.0;
  uint64_t hostBytes = 0;   // available host memory
  uint64_t deviceBytes = 0; // device-local memory of the device the stage runs on
};

// The sample counts along x, y, z that makeGridSpec would choose for these options, computed in
// floating point without makeGridSpec's limits (so a huge request cannot overflow).
void estimateGridDims(const Bounds& bounds, const GridOptions& options, double dims[3]);

// Throws InputError when the grid's buffers would not fit: "<what>: a 100000 x 93284 x 38056
// grid (3.6e+14 samples) needs 2.8 PiB of host memory (9 bytes a sample), but 22 GiB is
// available; the finest grid that fits is --res 1821 (voxel 1.4 mm)" (or "--voxel 0.0013 or
// larger fits"). `option` is the one the user sets ("--res" or "--voxel"), so the advice names
// it; the advice also stays within makeGridSpec's 2^31 samples.
void checkGridFits(const std::string& what, const Bounds& bounds, const GridOptions& options,
                   const GridCost& cost, const std::string& option);

// Throws InputError when a width x height pixel grid at `pixel` metres has more than maxPixels
// pixels (0: no such limit) or needs more host memory than hostBytes (0: unchecked):
// "<what>: 599527 x 683817 pixels (4.1e+11 pixels at pixel 1e-06 m) is more than the limit of
// 67108864 pixels; --pixel 7.9e-05 or larger fits", or "... needs 250 TiB of host memory (1024
// bytes a pixel), but 22 GiB is available; --pixel 0.0011 or larger fits".
void checkPixelsFit(const std::string& what, double width, double height, double pixel,
                    double bytesPerPixel, uint64_t hostBytes, size_t maxPixels);

} // namespace gs::cli
