#include "body_report.h"

#include <cstdio>

namespace gs::cli {

std::string withThousands(size_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i && (digits.size() - i) % 3 == 0)
      out += ',';
    out += digits[i];
  }
  return out;
}

static std::string vec(glm::vec3 v) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", v.x, v.y, v.z);
  return text;
}

std::string describeBody(const Body& body) {
  Bounds bounds = computeBounds(body.mesh);
  MeshTopology topology = analyzeTopology(body.mesh);
  std::string text =
      "body: " + body.name + ", " + withThousands(body.mesh.triangleCount()) + " triangles, ";
  if (topology.closed())
    text += "closed";
  else
    text += "not closed (" + withThousands(topology.boundaryEdges) + " boundary edges, " +
            withThousands(topology.nonManifoldEdges) + " non-manifold edges)";
  text += ", " + withThousands(topology.components) + " component" +
          (topology.components == 1 ? "" : "s") + "\n";
  text += "  bounds " + vec(bounds.min) + " to " + vec(bounds.max) + " m\n";
  text += "  " + std::to_string(body.joints.size()) + " joints";
  for (size_t i = 0; i < body.joints.size(); ++i) {
    if (i == 12 && body.joints.size() > 14) {
      text += ", ... (" + std::to_string(body.joints.size() - 12) + " more)";
      break;
    }
    text += (i ? ", " : ": ") + body.joints[i].name;
  }
  return text;
}

std::string describeGrid(const GridSpec& grid) {
  char text[200];
  std::snprintf(text, sizeof text, "%d x %d x %d = %s samples, voxel %.2f mm, origin %s m",
                grid.dims.x, grid.dims.y, grid.dims.z, withThousands(grid.sampleCount()).c_str(),
                grid.voxel * 1000.0f, vec(grid.origin).c_str());
  return "grid: " + std::string(text);
}

} // namespace gs::cli
