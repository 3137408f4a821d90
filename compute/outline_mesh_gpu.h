#pragma once
// The grid part of a garment panel's mesh (Turquin, Cani, Hughes, SBIM 2004, figure 8) on the
// GPU: the same kept cells, grid vertices and grid triangles, in the same order, as
// gs::buildPanelMesh (engine/outline_mesh.h) puts first in its PanelMesh, from a depth image that
// lives on the device. Checked against buildPanelMesh on every shipped example
// (tests/test_outline_mesh_gpu.cpp).
//
// What runs where: the host samples the rim (sampleRimPiece) and turns it into the blocked cells
// (those within rimMargin pixels of a rim edge) and, per row of cell centres, the spans inside
// the rim: work per rim vertex, not per pixel. The GPU does the per-cell and per-pixel work:
// kept cells, the corner separation, the boundary loops and the largest part, the vertex and
// triangle numbering (prefix sums over rows: row-major order, the CPU's), positions and uvs.
//
// Not here: the band between the grid part and the rim (buildPanelMesh step 7, a sequential
// least-cost zip over the boundary loops), so the panel's whole mesh still comes from the CPU.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "outline_mesh.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

// Frame and units as PanelMesh's (metres, the sketch plane, z from the depth image).
struct PanelGridMesh {
  std::vector<glm::vec3> positions; // PanelMesh::mesh.positions[0, gridVertices)
  std::vector<glm::vec2> uvs;       // PanelMesh::uvs[0, gridVertices)
  std::vector<uint32_t> indices;    // PanelMesh::mesh.indices[0, 6 * gridCells)
  size_t gridCells = 0, droppedComponents = 0, droppedCells = 0, holes = 0;
  size_t separatedCells = 0; // cells dropped because they touched others at a corner only
  uint32_t innerStart = 0;   // pixel index where the kept cells' outer boundary loop starts
};

struct OutlineMeshGpuTimings {
  std::vector<StageTime> stages;
  double hostMs = 0.0;     // rim samples, blocked cells, spans
  double transferMs = 0.0; // their upload; the info, vertex and index readbacks
};

// Holds the pipelines and the buffers of the last panel size. Not thread-safe; one per thread.
class OutlineMeshGpu {
public:
  explicit OutlineMeshGpu(Context& ctx);

  // depth: grid.pixelCount() floats on the device (PixelGrid layout). Same rim and options rules
  // as buildPanelMesh; throws InputError where it does for a malformed rim (sizes, fewer than 3
  // points or rim vertices, a zero-length piece) and when no cell is kept.
  PanelGridMesh extract(const PixelGrid& grid, const Buffer& depth, const PanelRim& rim,
                        const PanelMeshOptions& options = {},
                        OutlineMeshGpuTimings* timings = nullptr);

private:
  Context& ctx_;
  std::vector<Program> programs_; // by mode (outline_mesh_shared.h)
  Buffer spanStart_, spans_, blocked_, keep_, next_, seen_, reached_, stack_, rowFlags_, info_,
      rowVertices_, rowCells_, vertexIndex_, positions_, uvs_, indices_, rowBoundary_,
      boundaryList_;
};

} // namespace gs::gpu
