// Memory checks before allocation (limits.h). The grid's sample counts are estimated with the
// same formula as makeGridSpec (engine/grid.cpp), in double, so that `--res 100000` or
// `--voxel 1e-5` gives a clear refusal instead of an overflow or an allocation failure later.
#include "limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <sys/resource.h>
#include <unistd.h>

#include "error.h"

namespace gs::cli {

uint64_t availableHostBytes() {
  uint64_t bytes = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t value = 0;
  std::string unit;
  while (meminfo >> key >> value >> unit)
    if (key == "MemAvailable:") {
      bytes = value * 1024;
      break;
    }
  if (bytes == 0) {
    long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0)
      bytes = uint64_t(pages) * uint64_t(page);
  }
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit limit{};
    if (::getrlimit(resource, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
      bytes = bytes == 0 ? uint64_t(limit.rlim_cur) : std::min(bytes, uint64_t(limit.rlim_cur));
  }
  return bytes;
}

std::string formatBytes(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int unit = 0;
  while (bytes >= 1024.0 && unit < 6) {
    bytes /= 1024.0;
    ++unit;
  }
  char text[64];
  if (unit == 0)
    std::snprintf(text, sizeof text, "%.0f bytes", bytes);
  else if (bytes >= 1000.0 && unit == 6)
    std::snprintf(text, sizeof text, "%.3g EiB", bytes);
  else
    std::snprintf(text, sizeof text, bytes < 10.0 ? "%.1f %s" : "%.0f %s", bytes, units[unit]);
  return text;
}

namespace {

// The padded extent and the voxel makeGridSpec would use.
void paddedExtent(const Bounds& bounds, const GridOptions& options, double extent[3],
                  double& voxel) {
  double longest = 0.0;
  for (int a = 0; a < 3; ++a) {
    extent[a] = double(bounds.max[a]) - double(bounds.min[a]) + 2.0 * double(options.margin);
    longest = std::max(longest, extent[a]);
  }
  voxel = options.voxel > 0.0f ? double(options.voxel)
                               : longest / double(std::max(options.resolution, 2) - 1);
}

double samplesAt(const double extent[3], double voxel) {
  double samples = 1.0;
  for (int a = 0; a < 3; ++a)
    samples *= std::max(2.0, std::ceil(extent[a] / voxel - 1e-4) + 1.0);
  return samples;
}

// Rounds up to two significant digits, so the advised value really fits.
double roundUp2(double value) {
  if (!(value > 0.0))
    return value;
  double scale = std::pow(10.0, std::floor(std::log10(value)) - 1.0);
  return std::ceil(value / scale - 1e-9) * scale;
}

std::string number(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

} // namespace

void estimateGridDims(const Bounds& bounds, const GridOptions& options, double dims[3]) {
  double extent[3], voxel = 0.0;
  paddedExtent(bounds, options, extent, voxel);
  for (int a = 0; a < 3; ++a)
    dims[a] = std::max(2.0, std::ceil(extent[a] / voxel - 1e-4) + 1.0);
}

void checkGridFits(const std::string& what, const Bounds& bounds, const GridOptions& options,
                   const GridCost& cost, const std::string& option) {
  if (bounds.empty() || !std::isfinite(options.margin) || options.margin < 0.0f ||
      !std::isfinite(options.voxel) || options.voxel < 0.0f)
    return; // makeGridSpec names these faults
  double extent[3], voxel = 0.0;
  paddedExtent(bounds, options, extent, voxel);
  if (!(voxel > 0.0))
    return;
  double samples = samplesAt(extent, voxel);
  struct Side {
    const char* name;
    double perSample;
    uint64_t available;
  };
  for (Side side : {Side{"host", cost.hostBytesPerSample, cost.hostBytes},
                    Side{"device", cost.deviceBytesPerSample, cost.deviceBytes}}) {
    if (side.perSample <= 0.0 || side.available == 0)
      continue;
    double needed = samples * side.perSample;
    if (needed <= double(side.available))
      continue;
    // The finest voxel that fits: samples fall as the voxel grows, so bisect in log space.
    // makeGridSpec also refuses more than 2^31 samples, so the advice stays below that too.
    double budgetSamples = std::min(double(side.available) / side.perSample, 2147483648.0);
    double longest = std::max(extent[0], std::max(extent[1], extent[2]));
    double lo = voxel, hi = longest; // lo does not fit; hi (2 samples an axis) is the coarsest
    for (int i = 0; i < 200 && hi / lo > 1.0 + 1e-9; ++i) {
      double mid = std::sqrt(lo * hi);
      (samplesAt(extent, mid) <= budgetSamples ? hi : lo) = mid;
    }
    std::string advice;
    if (samplesAt(extent, hi) > budgetSamples) {
      advice = "not even the coarsest grid fits";
    } else if (option == "--res") {
      // The resolution whose voxel is at least hi.
      int res = int(std::min(std::floor(longest / hi) + 1.0, 4096.0)); // makeGridSpec's cap
      while (res > 2 && samplesAt(extent, longest / double(res - 1)) > budgetSamples)
        --res;
      advice = "the finest grid that fits is --res " + std::to_string(res) + " (voxel " +
               number("%.2g", longest / double(res - 1) * 1000.0) + " mm)";
    } else {
      double advised = roundUp2(hi);
      advice = option + " " + number("%.2g", advised) + " or larger fits";
    }
    double dims[3];
    estimateGridDims(bounds, options, dims);
    throw InputError(what + ": a " + number("%.0f", dims[0]) + " x " + number("%.0f", dims[1]) +
                     " x " + number("%.0f", dims[2]) + " grid (" + number("%.2g", samples) +
                     " samples) needs " + formatBytes(needed) + " of " + side.name + " memory (" +
                     number("%.0f", side.perSample) + " bytes a sample), but " +
                     formatBytes(double(side.available)) + " is available; " + advice);
  }
}

void checkPixelsFit(const std::string& what, double width, double height, double pixel,
                    double bytesPerPixel, uint64_t hostBytes, size_t maxPixels) {
  if (!(pixel > 0.0))
    return;
  double pixels = width * height;
  double needed = pixels * bytesPerPixel;
  std::string plane = what + ": " + number("%.0f", width) + " x " + number("%.0f", height) +
                      " pixels (" + number("%.2g", pixels) + " pixels at pixel " +
                      number("%.2g", pixel) + " m) ";
  // The pixel count falls with the square of the pixel size; 1% more covers the margin.
  auto advice = [&](double allowedPixels) {
    return "--pixel " + number("%.2g", roundUp2(pixel * std::sqrt(pixels / allowedPixels) * 1.01)) +
           " or larger fits";
  };
  if (maxPixels > 0 && pixels > double(maxPixels))
    throw InputError(plane + "is more than the limit of " + std::to_string(maxPixels) +
                     " pixels; " + advice(double(maxPixels)));
  if (hostBytes > 0 && needed > double(hostBytes))
    throw InputError(plane + "needs " + formatBytes(needed) + " of host memory (" +
                     number("%.0f", bytesPerPixel) + " bytes a pixel), but " +
                     formatBytes(double(hostBytes)) + " is available; " +
                     advice(double(hostBytes) / bytesPerPixel));
}

} // namespace gs::cli
