#include "outline_garment.h"

#include <algorithm>

#include <chrono>
#include <glm/geometric.hpp>
#include <limits>
#include <optional>
#include <unordered_map>

namespace gs {

ExportMesh garmentExportMesh(const StitchedGarment& garment, const std::string& name,
                             glm::vec4 baseColor) {
  ExportMesh out;
  out.name = name;
  out.baseColor = baseColor;
  out.roughness = 0.85f;
  out.doubleSided = true; // open garments show their inside at hems and necklines
  // One output vertex per distinct (position, uv) pair, in first-use order.
  std::unordered_map<uint64_t, uint32_t> vertexOf;
  const TriangleMesh& mesh = garment.mesh;
  out.indices.reserve(mesh.indices.size());
  for (size_t corner = 0; corner < mesh.indices.size(); ++corner) {
    uint32_t p = mesh.indices[corner], t = garment.uvIndices[corner];
    auto [it, inserted] =
        vertexOf.try_emplace(uint64_t(p) << 32 | t, uint32_t(out.positions.size()));
    if (inserted) {
      out.positions.push_back(mesh.positions[p]);
      out.normals.push_back(garment.normals[p]);
      out.uvs.push_back(garment.uvs[t]);
    }
    out.indices.push_back(it->second);
  }
  return out;
}

ExportMesh panelExportMesh(const PanelMesh& panel, const std::string& name, glm::vec4 baseColor) {
  ExportMesh out;
  out.name = name;
  out.baseColor = baseColor;
  out.roughness = 0.85f;
  out.doubleSided = true;
  out.positions = panel.mesh.positions;
  out.indices = panel.mesh.indices;
  out.normals = computeVertexNormals(panel.mesh);
  out.uvs = panel.uvs;
  return out;
}

ExportMesh bodyExportMesh(const Body& body) {
  ExportMesh out;
  out.name = body.name.empty() ? "body" : body.name;
  out.positions = body.mesh.positions;
  out.indices = body.mesh.indices;
  out.normals = computeVertexNormals(body.mesh);
  out.baseColor = {0.80f, 0.62f, 0.52f, 1.0f};
  out.roughness = 0.6f;
  return out;
}

} // namespace gs

namespace gs {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

PanelRim panelRim(const Panel& panel) {
  PanelRim rim;
  rim.points.reserve(panel.rim.size());
  rim.z.reserve(panel.rim.size());
  for (const glm::vec3& p : panel.rim) {
    rim.points.push_back({p.x, p.y});
    rim.z.push_back(p.z);
  }
  for (const OutlineRimPiece& piece : panel.pieces)
    rim.pieces.push_back({piece.begin, piece.seam ? RimKind::Seam : RimKind::Open});
  std::sort(rim.pieces.begin(), rim.pieces.end(),
            [](const RimPiece& a, const RimPiece& b) { return a.start < b.start; });
  return rim;
}

// Moves every vertex closer to the body than minGap out along the field's gradient until it is
// minGap away (a few Newton steps on the trilinear field). Returns how many moved. The panels'
// depth solve keeps nearly all vertices outside already; this catches the rest (rim vertices
// interpolated between breakpoints, zipped band triangles, averaged seams).
size_t pushOutOfBody(const ScalarField& field, TriangleMesh& mesh, float minGap) {
  size_t moved = 0;
  float h = 0.5f * field.grid.voxel;
  for (glm::vec3& p : mesh.positions) {
    float d = field.sample(p);
    if (d >= minGap)
      continue;
    moved++;
    for (int step = 0; step < 4 && d < minGap; ++step) {
      glm::vec3 g(field.sample(p + glm::vec3(h, 0, 0)) - field.sample(p - glm::vec3(h, 0, 0)),
                  field.sample(p + glm::vec3(0, h, 0)) - field.sample(p - glm::vec3(0, h, 0)),
                  field.sample(p + glm::vec3(0, 0, h)) - field.sample(p - glm::vec3(0, 0, h)));
      float length = glm::length(g);
      if (!(length > 0.0f))
        break;
      p += (minGap - d + 1e-4f * field.grid.voxel) * (g / length);
      d = field.sample(p);
    }
  }
  return moved;
}

} // namespace

OutlineGarment buildOutlineGarment(OutlineSolver& solver, const Sketch& sketch,
                                   const Sketch* backSketch, const OutlineGarmentOptions& options,
                                   const std::string& source) {
  auto start = std::chrono::steady_clock::now();
  OutlineGarment garment;
  Outline front = replayView(sketch.front, sketch.settings);
  ClosedOutline frontOutline = closedOutlineOrThrow(front, source + ": front outline");
  garment.panels.front = solver.solveFront(frontOutline, options.panel, source + ": front outline");

  // A back view redraws parts of the front outline (a higher neckline): backViewOutline splices
  // its strokes into the front outline.
  std::optional<ClosedOutline> backOutline;
  const SketchView* backView = nullptr;
  const SketchSettings* backSettings = &sketch.settings;
  if (backSketch) {
    backView = backSketch->back ? &*backSketch->back : &backSketch->front;
    backSettings = &backSketch->settings;
  } else if (sketch.back && !sketch.back->strokes.empty()) {
    backView = &*sketch.back;
  }
  if (!options.frontOnly && backView && !backView->strokes.empty())
    backOutline = backViewOutline(front, *backView, *backSettings, source + ": back outline");

  auto meshStart = std::chrono::steady_clock::now();
  PanelMeshOptions frontOptions;
  frontOptions.side = PanelSide::Front;
  PanelMesh frontMesh = buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                                       panelRim(garment.panels.front), frontOptions);
  std::string name = sketch.name.empty() ? "garment" : sketch.name;
  if (options.frontOnly) {
    garment.stats.projectedVertices = pushOutOfBody(solver.field(), frontMesh.mesh, options.minGap);
    garment.mesh = frontMesh.mesh;
    garment.normals = computeVertexNormals(frontMesh.mesh);
    garment.exportMesh = panelExportMesh(frontMesh, name);
    garment.stats.boundaryLoops = countBoundaryLoops(frontMesh.mesh);
  } else {
    auto backStart = std::chrono::steady_clock::now();
    garment.panels.back =
        solver.solveBack(frontOutline, garment.panels.front, backOutline ? &*backOutline : nullptr,
                         options.panel, source + ": back outline");
    double backMs = msSince(backStart);
    PanelMeshOptions backOptions;
    backOptions.side = PanelSide::Back;
    PanelMesh backMesh = buildPanelMesh(garment.panels.back.grid, garment.panels.back.depth,
                                        panelRim(garment.panels.back), backOptions);
    StitchedGarment stitched = stitchPanels(frontMesh, backMesh);
    garment.stats.projectedVertices = pushOutOfBody(solver.field(), stitched.mesh, options.minGap);
    if (garment.stats.projectedVertices)
      stitched.normals = computeVertexNormals(stitched.mesh);
    garment.mesh = stitched.mesh;
    garment.normals = stitched.normals;
    garment.exportMesh = garmentExportMesh(stitched, name);
    garment.stats.boundaryLoops = stitched.boundaryLoops;
    garment.stats.unmatchedSeamVertices = stitched.unmatchedSeamVertices;
    garment.stats.meshMs -= backMs;
  }
  garment.stats.meshMs += msSince(meshStart);
  garment.stats.front = garment.panels.front.stats;
  garment.stats.back = garment.panels.back.stats;
  float lowest = std::numeric_limits<float>::max();
  for (const glm::vec3& p : garment.mesh.positions)
    lowest = std::min(lowest, solver.field().sample(p));
  garment.stats.lowestBodyDistance = lowest;
  garment.stats.totalMs = msSince(start);
  return garment;
}

} // namespace gs
