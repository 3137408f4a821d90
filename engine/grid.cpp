#include "grid.h"

#include "field_sample.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "error.h"
#include "file_util.h"
#include "shared/gs_shared.h"

namespace gs {

GridSpec makeGridSpec(const Bounds& bounds, const GridOptions& options) {
  if (bounds.empty())
    throw InputError("grid: the body has no geometry, so there is nothing to cover");
  if (!std::isfinite(options.margin) || options.margin < 0.0f)
    throw InputError("grid: margin " + std::to_string(options.margin) +
                     " m must be finite and not negative");
  glm::vec3 lo = bounds.min - options.margin, hi = bounds.max + options.margin;
  glm::vec3 extent = hi - lo;
  float longest = std::max(extent.x, std::max(extent.y, extent.z));
  float voxel = options.voxel;
  if (voxel != 0.0f) {
    if (!std::isfinite(voxel) || voxel <= 0.0f)
      throw InputError("grid: voxel size " + std::to_string(voxel) + " m must be positive");
  } else {
    if (options.resolution < 2 || options.resolution > 4096)
      throw InputError("grid: resolution " + std::to_string(options.resolution) +
                       " is outside [2, 4096]");
    voxel = longest / float(options.resolution - 1);
  }
  if (!(voxel > 0.0f))
    throw InputError("grid: the body and margin have zero size");
  GridSpec grid;
  grid.voxel = voxel;
  // Centre the samples on the padded box so the margin is the same on both sides.
  for (int a = 0; a < 3; ++a) {
    double count = std::ceil(double(extent[a]) / voxel - 1e-4) + 1.0;
    if (count > 65536.0)
      throw InputError("grid: " + std::to_string(size_t(count)) + " samples along axis " +
                       "xyz"[a] + " exceed the limit of 65536; use a larger voxel");
    grid.dims[a] = std::max(2, int(count));
    float covered = voxel * float(grid.dims[a] - 1);
    grid.origin[a] = lo[a] - 0.5f * (covered - extent[a]);
  }
  double samples = double(grid.dims.x) * grid.dims.y * grid.dims.z;
  if (samples > double(1u << 31))
    throw InputError("grid: " + std::to_string(grid.dims.x) + "x" + std::to_string(grid.dims.y) +
                     "x" + std::to_string(grid.dims.z) +
                     " samples exceed the limit of 2^31; use a larger voxel");
  return grid;
}

float ScalarField::sample(glm::vec3 p) const {
  return sampleFieldInline(*this, p);
}

void writeNrrd(const ScalarField& field, const std::string& path) {
  const GridSpec& g = field.grid;
  std::ostringstream header;
  header.precision(9);
  header << "NRRD0004\n"
         << "# garmentsketch signed distance field, metres, negative inside the body\n"
         << "type: float\n"
         << "dimension: 3\n"
         << "space dimension: 3\n"
         << "sizes: " << g.dims.x << ' ' << g.dims.y << ' ' << g.dims.z << '\n'
         << "space origin: (" << g.origin.x << ',' << g.origin.y << ',' << g.origin.z << ")\n"
         << "space directions: (" << g.voxel << ",0,0) (0," << g.voxel << ",0) (0,0," << g.voxel
         << ")\n"
         << "centers: node node node\n"
         << "space units: \"m\" \"m\" \"m\"\n"
         << "endian: little\n"
         << "encoding: raw\n\n";
  std::string text = header.str();
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(text.data(), std::streamsize(text.size()));
    out.write(reinterpret_cast<const char*>(field.values.data()),
              std::streamsize(field.values.size() * sizeof(float)));
  });
}

ScalarField readNrrd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path + ": cannot open for reading");
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD000", 0) != 0)
    throw InputError(path + ": not a NRRD file (no NRRD000x magic)");
  ScalarField field;
  bool haveSizes = false, haveOrigin = false, haveDirections = false;
  while (std::getline(in, line) && !line.empty()) {
    if (line[0] == '#')
      continue;
    size_t colon = line.find(": ");
    if (colon == std::string::npos)
      continue;
    std::string key = line.substr(0, colon), value = line.substr(colon + 2);
    auto fault = [&](const std::string& what) {
      return InputError(path + ": field '" + key + "': " + what);
    };
    if (key == "type" && value != "float")
      throw fault("type " + value + " is not supported, only float");
    if (key == "dimension" && value != "3")
      throw fault("dimension " + value + " is not 3");
    if (key == "encoding" && value != "raw")
      throw fault("encoding " + value + " is not supported, only raw");
    if (key == "endian" && value != "little")
      throw fault("endian " + value + " is not supported, only little");
    if (key == "sizes") {
      std::istringstream s(value);
      if (!(s >> field.grid.dims.x >> field.grid.dims.y >> field.grid.dims.z) ||
          glm::any(glm::lessThan(field.grid.dims, glm::ivec3(2))))
        throw fault("'" + value + "' is not three sizes of at least 2");
      haveSizes = true;
    } else if (key == "space origin") {
      if (std::sscanf(value.c_str(), "(%f,%f,%f)", &field.grid.origin.x, &field.grid.origin.y,
                      &field.grid.origin.z) != 3)
        throw fault("'" + value + "' is not (x,y,z)");
      haveOrigin = true;
    } else if (key == "space directions") {
      float d[9];
      if (std::sscanf(value.c_str(), "(%f,%f,%f) (%f,%f,%f) (%f,%f,%f)", &d[0], &d[1], &d[2], &d[3],
                      &d[4], &d[5], &d[6], &d[7], &d[8]) != 9 ||
          d[0] <= 0.0f || d[1] != 0.0f || d[2] != 0.0f || d[3] != 0.0f ||
          std::abs(d[4] - d[0]) > 1e-6f * d[0] || d[5] != 0.0f || d[6] != 0.0f || d[7] != 0.0f ||
          std::abs(d[8] - d[0]) > 1e-6f * d[0])
        throw fault("'" + value + "' is not an axis-aligned isotropic spacing");
      field.grid.voxel = d[0];
      haveDirections = true;
    }
  }
  if (!haveSizes || !haveOrigin || !haveDirections)
    throw InputError(path + ": header lacks " +
                     std::string(!haveSizes    ? "sizes"
                                 : !haveOrigin ? "space origin"
                                               : "space directions"));
  field.values.resize(field.grid.sampleCount());
  in.read(reinterpret_cast<char*>(field.values.data()),
          std::streamsize(field.values.size() * sizeof(float)));
  if (size_t(in.gcount()) != field.values.size() * sizeof(float))
    throw InputError(path + ": truncated: " + std::to_string(in.gcount()) + " data bytes of " +
                     std::to_string(field.values.size() * sizeof(float)));
  return field;
}

} // namespace gs
