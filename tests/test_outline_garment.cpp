// The whole outline pipeline (engine/outline_garment.h) on the shipped examples over the
// mannequin: one manifold mesh, the expected open ends, the rim on the drawn strokes, nothing
// inside the body, and an exported file that loads back. Coarse field and pixels keep it fast.
// The export split and the vertex normals are also checked against their plain definitions on
// meshes large enough to be split across threads.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <optional>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "body_io.h"
#include "error.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "test_util.h"

using namespace gs;

namespace {

const Body& mannequinBody() {
  static Body body = buildMannequin();
  return body;
}

OutlineSolver& mannequinSolver() {
  static OutlineSolver solver = [] {
    OutlineSolverOptions options;
    options.field.voxel = 0.015f;
    return OutlineSolver(mannequinBody().mesh, options);
  }();
  return solver;
}

float distanceToPolyline(glm::vec2 p, const Polyline2& loop) {
  float best = std::numeric_limits<float>::max();
  for (size_t i = 0; i < loop.size(); ++i) {
    glm::vec2 a = loop[i], b = loop[(i + 1) % loop.size()];
    glm::vec2 ab = b - a;
    float t = std::clamp(glm::dot(p - a, ab) / std::max(glm::dot(ab, ab), 1e-20f), 0.0f, 1.0f);
    best = std::min(best, glm::length(p - (a + t * ab)));
  }
  return best;
}

// Vertices on boundary edges (edges used by one triangle) of a welded mesh.
std::vector<uint32_t> boundaryVertices(const TriangleMesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      uint32_t a = mesh.indices[t + e], b = mesh.indices[t + (e + 1) % 3];
      uses[std::minmax(a, b)]++;
    }
  std::vector<uint32_t> out;
  for (const auto& [edge, count] : uses)
    if (count == 1) {
      out.push_back(edge.first);
      out.push_back(edge.second);
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

} // namespace

TEST_CASE("outline garment: every example becomes one manifold garment outside the body") {
  struct Expected {
    const char* name;
    size_t openEnds; // boundary loops: waist, hem, neck, cuffs, ...
  };
  // skirt: waist and hem; pullover: neck, hem, two cuffs; trousers: waist and two hems.
  for (Expected e : {Expected{"skirt", 2}, Expected{"skirt_added_corners", 2},
                     Expected{"pullover", 4}, Expected{"trousers", 3}, Expected{"dress", 2}}) {
    CAPTURE(e.name);
    Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + e.name + ".json");
    OutlineGarmentOptions options;
    options.panel.pixel = 0.004f;
    OutlineGarment garment =
        buildOutlineGarment(mannequinSolver(), sketch, nullptr, options, e.name);
    // Manifold as a mesh: every edge in at most two triangles, once in each direction. (Welding
    // by position would join front and back where the garment pinches to zero thickness, which
    // is a known defect of the back panel's solve, not of the mesh.)
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (size_t t = 0; t + 2 < garment.mesh.indices.size(); t += 3)
      for (int k = 0; k < 3; ++k)
        directed[{garment.mesh.indices[t + k], garment.mesh.indices[t + (k + 1) % 3]}]++;
    size_t repeated = 0;
    for (const auto& [edge, count] : directed)
      repeated += count > 1;
    CHECK(repeated == 0);
    CHECK(garment.stats.boundaryLoops == e.openEnds);
    CHECK(garment.stats.unmatchedSeamVertices == 0);
    // Nothing inside the body: at least -0.5 voxel of the body's field.
    CHECK(garment.stats.lowestBodyDistance >= -0.5f * mannequinSolver().field().grid.voxel);

    // The open ends lie on the drawn outline (borders of front and back panels).
    Outline front = replayView(sketch.front, sketch.settings);
    ClosedOutline outline = closedOutlineOrThrow(front, "front");
    Polyline2 backLoop = outline.points;
    if (sketch.back)
      backLoop = backViewOutline(front, *sketch.back, sketch.settings).points;
    size_t near = 0, total = 0;
    float worst = 0.0f;
    for (uint32_t v : boundaryVertices(garment.mesh)) {
      glm::vec2 p(garment.mesh.positions[v].x, garment.mesh.positions[v].y);
      float d = std::min(distanceToPolyline(p, outline.points), distanceToPolyline(p, backLoop));
      worst = std::max(worst, d);
      near += d <= 0.25f * options.panel.pixel;
      total++;
    }
    CAPTURE(worst, near, total);
    CHECK(total > 0);
    // Vertices the body pushed out of itself may leave the stroke; all others sit on it.
    CHECK(total - near <= garment.stats.projectedVertices);
  }
}

TEST_CASE("outline garment: the exported glTF loads back with the same triangles") {
  test::TempFolder folder;
  Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  OutlineGarmentOptions options;
  options.panel.pixel = 0.004f;
  OutlineGarment garment =
      buildOutlineGarment(mannequinSolver(), sketch, nullptr, options, "skirt");
  ExportScene scene;
  scene.meshes.push_back(garment.exportMesh);
  saveGltf(scene, folder.file("skirt.glb"));
  Body back = loadGltf(folder.file("skirt.glb"));
  CHECK(back.mesh.triangleCount() == garment.mesh.triangleCount());
  CHECK(garment.exportMesh.uvs.size() == garment.exportMesh.positions.size());
  CHECK(garment.exportMesh.normals.size() == garment.exportMesh.positions.size());
}

TEST_CASE("outline garment: solving then meshing is the whole build, bit for bit") {
  OutlineGarmentOptions options;
  options.panel.pixel = 0.004f;
  for (const char* name : {"skirt", "pullover"}) {
    CAPTURE(name);
    Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
    for (bool frontOnly : {false, true}) {
      CAPTURE(frontOnly);
      options.frontOnly = frontOnly;
      OutlineGarment whole = buildOutlineGarment(mannequinSolver(), sketch, nullptr, options, name);
      // Into a garment that holds another one (as the viewer's do), whose mesh the solve keeps.
      OutlineGarment halves = buildOutlineGarment(
          mannequinSolver(), readSketch(std::string(GS_SOURCE_DIR) + "/examples/trousers.json"),
          nullptr, options, "trousers");
      size_t heldTriangles = halves.mesh.triangleCount();
      OutlineGarmentScratch& scratch = *mannequinSolver().garmentScratch();
      OutlinePanelSolver panels = panelSolverOf(mannequinSolver(), scratch);
      solveOutlineGarment(panels, sketch, nullptr, options, name, halves);
      CHECK(halves.mesh.triangleCount() == heldTriangles);
      CHECK(halves.panels.front.depth.values.size() == whole.panels.front.depth.values.size());
      CHECK(halves.panels.back.rim.empty() == frontOnly);
      meshOutlineGarment(panels, options, outlineGarmentName(sketch), halves);
      CHECK(halves.mesh.positions == whole.mesh.positions);
      CHECK(halves.mesh.indices == whole.mesh.indices);
      CHECK(halves.normals == whole.normals);
      CHECK(halves.exportMesh.positions == whole.exportMesh.positions);
      CHECK(halves.exportMesh.uvs == whole.exportMesh.uvs);
      CHECK(halves.exportMesh.name == whole.exportMesh.name);
      CHECK(halves.stats.boundaryLoops == whole.stats.boundaryLoops);
      CHECK(halves.stats.projectedVertices == whole.stats.projectedVertices);
    }
  }
}

TEST_CASE("outline garment: bad sketches are refused with what and where") {
  Sketch open;
  open.front.strokes.push_back({{-0.1f, 1.0f}, {0.1f, 1.0f}, {0.1f, 0.8f}});
  CHECK_THROWS_WITH(buildOutlineGarment(mannequinSolver(), open, nullptr, {}, "open.json"),
                    Catch::Contains("open.json") && Catch::Contains("open"));
  Sketch offBody;
  offBody.front.strokes.push_back(
      {{1.5f, 1.5f}, {1.8f, 1.5f}, {1.8f, 1.8f}, {1.5f, 1.8f}, {1.5f, 1.5f}});
  CHECK_THROWS_WITH(buildOutlineGarment(mannequinSolver(), offBody, nullptr, {}, "off.json"),
                    Catch::Contains("off.json") && Catch::Contains("over the body"));
}

namespace {

// The export mesh by its definition: one vertex per distinct (position, uv) pair, numbered in
// the order of first use over the triangle corners.
ExportMesh referenceExport(const StitchedGarment& garment) {
  ExportMesh out;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> vertexOf;
  for (size_t c = 0; c < garment.mesh.indices.size(); ++c) {
    uint32_t p = garment.mesh.indices[c], t = garment.uvIndices[c];
    auto [it, inserted] = vertexOf.try_emplace({p, t}, uint32_t(out.positions.size()));
    if (inserted) {
      out.positions.push_back(garment.mesh.positions[p]);
      out.normals.push_back(garment.normals[p]);
      out.uvs.push_back(garment.uvs[t]);
    }
    out.indices.push_back(it->second);
  }
  return out;
}

// A strip of n x n quads, two triangles each, whose corners take uv indices from `uvOf`
// (position, corner) -> uv index; positions and uvs are distinct values so that any mix-up shows.
StitchedGarment stripGarment(int n, const std::function<uint32_t(uint32_t, size_t)>& uvOf,
                             size_t uvCount) {
  StitchedGarment g;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      g.mesh.positions.push_back({float(i), float(j), 0.01f * float(i * j)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t v00 = uint32_t(i + (n + 1) * j), v10 = v00 + 1, v01 = v00 + uint32_t(n + 1);
      uint32_t v11 = v01 + 1;
      g.mesh.indices.insert(g.mesh.indices.end(), {v00, v10, v11, v00, v11, v01});
    }
  for (size_t c = 0; c < g.mesh.indices.size(); ++c)
    g.uvIndices.push_back(uvOf(g.mesh.indices[c], c));
  for (size_t t = 0; t < uvCount; ++t)
    g.uvs.push_back({float(t), -float(t)});
  g.normals = computeVertexNormals(g.mesh);
  return g;
}

void checkSameExport(const ExportMesh& a, const ExportMesh& b) {
  CHECK(a.positions == b.positions);
  CHECK(a.normals == b.normals);
  CHECK(a.uvs == b.uvs);
  CHECK(a.indices == b.indices);
}

} // namespace

TEST_CASE(
    "outline garment: the export split matches its definition, on the fast and general path") {
  // 300 x 300 quads (540,000 corners, enough for every thread to take part).
  const int n = 300;
  const uint32_t positions = uint32_t((n + 1) * (n + 1));
  SECTION("each uv index belongs to one position (stitched garments), some positions have two") {
    // Positions in every seventh column get a second uv on the corners of odd triangles, and uv
    // indices are a shuffled numbering, so first use and index order differ.
    auto uvOf = [&](uint32_t p, size_t c) {
      uint32_t t = (p * 7919u) % positions;
      return (p % 7 == 0 && (c / 3) % 2 == 1) ? positions + t : t;
    };
    StitchedGarment g = stripGarment(n, uvOf, 2 * positions);
    ExportMesh out = garmentExportMesh(g, "strip");
    checkSameExport(out, referenceExport(g));
    CHECK(out.positions.size() > positions);
  }
  SECTION("a uv index shared by two positions (the general path)") {
    auto uvOf = [&](uint32_t p, size_t) { return p == positions - 1 ? 0u : p; };
    StitchedGarment g = stripGarment(n, uvOf, positions);
    ExportMesh out = garmentExportMesh(g, "strip");
    checkSameExport(out, referenceExport(g));
    CHECK(out.positions.size() == positions);
  }
  SECTION("a tiny garment") {
    StitchedGarment g = stripGarment(
        1, [](uint32_t p, size_t c) { return c == 5 ? 4u : p; }, 5);
    checkSameExport(garmentExportMesh(g, "quad"), referenceExport(g));
  }
  SECTION("a uv index out of range is refused") {
    StitchedGarment g = stripGarment(
        2, [](uint32_t p, size_t) { return p; }, 3);
    CHECK_THROWS_AS(garmentExportMesh(g, "bad"), InputError);
  }
}

TEST_CASE("outline garment: vertex normals sum each vertex's triangles in order, any mesh size") {
  // The parallel sum must equal the plain serial one bit for bit, on meshes big enough to be
  // split across threads, with vertices shared across the split and a repeated-corner triangle.
  for (int n : {3, 400}) {
    CAPTURE(n);
    StitchedGarment g = stripGarment(
        n, [](uint32_t p, size_t) { return p; }, size_t(n + 1) * (n + 1));
    TriangleMesh& mesh = g.mesh;
    for (glm::vec3& p : mesh.positions)
      p.z = std::sin(3.0f * p.x) * std::cos(2.0f * p.y);
    // Triangles joining the first and last vertices, so that they are shared far apart.
    uint32_t last = uint32_t(mesh.positions.size() - 1);
    mesh.indices.insert(mesh.indices.end(), {0, last, last / 2, 0, 0, last});
    std::vector<glm::vec3> reference(mesh.positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
      glm::vec3 normal =
          glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
      reference[a] += normal;
      reference[b] += normal;
      reference[c] += normal;
    }
    for (glm::vec3& v : reference) {
      float length = glm::length(v);
      v = length > 0.0f ? v / length : glm::vec3(0.0f);
    }
    CHECK(computeVertexNormals(mesh) == reference);
  }
}

namespace {

void checkSameGarment(const OutlineGarment& a, const OutlineGarment& b) {
  CHECK(a.mesh.positions == b.mesh.positions);
  CHECK(a.mesh.indices == b.mesh.indices);
  CHECK(a.normals == b.normals);
  checkSameExport(a.exportMesh, b.exportMesh);
  CHECK(a.exportMesh.name == b.exportMesh.name);
  CHECK(a.exportMesh.baseColor == b.exportMesh.baseColor);
  CHECK(a.exportMesh.roughness == b.exportMesh.roughness);
  CHECK(a.exportMesh.doubleSided == b.exportMesh.doubleSided);
  CHECK(a.panels.front.grid.pixelCount() == b.panels.front.grid.pixelCount());
  CHECK(a.panels.back.grid.pixelCount() == b.panels.back.grid.pixelCount());
  CHECK(a.panels.back.rim.size() == b.panels.back.rim.size());
  CHECK(a.stats.boundaryLoops == b.stats.boundaryLoops);
  CHECK(a.stats.unmatchedSeamVertices == b.stats.unmatchedSeamVertices);
  CHECK(a.stats.projectedVertices == b.stats.projectedVertices);
  CHECK(a.stats.lowestBodyDistance == b.stats.lowestBodyDistance);
}

} // namespace

TEST_CASE("outline garment: regenerating into the same garment gives a fresh build's result") {
  // One solver and one garment regenerate a sequence of different garments (larger and smaller
  // meshes, front-only and stitched, with and without pushing vertices out); each result must be
  // exactly that of a fresh build on a fresh solver (same field), so no stale memory leaks in.
  struct Step {
    const char* name;
    bool frontOnly;
    float minGap;
  };
  OutlineSolver solver(mannequinBody().mesh, mannequinSolver().field());
  OutlineGarment garment;
  for (Step step :
       {Step{"skirt", false, 0.0f}, Step{"skirt", false, 0.0f}, Step{"pullover", false, 0.01f},
        Step{"skirt", false, 0.0f}, Step{"trousers", true, 0.0f}, Step{"dress", false, 0.0f}}) {
    CAPTURE(step.name, step.frontOnly, step.minGap);
    Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + step.name + ".json");
    OutlineGarmentOptions options;
    options.panel.pixel = 0.004f;
    options.frontOnly = step.frontOnly;
    options.minGap = step.minGap;
    buildOutlineGarment(solver, sketch, nullptr, options, step.name, garment);
    OutlineSolver freshSolver(mannequinBody().mesh, mannequinSolver().field());
    OutlineGarment fresh = buildOutlineGarment(freshSolver, sketch, nullptr, options, step.name);
    CHECK(fresh.mesh.triangleCount() > 0);
    checkSameGarment(garment, fresh);
    if (step.minGap > 0.0f)
      CHECK(fresh.stats.projectedVertices > 0);
  }
}

TEST_CASE("outline garment: the one-pass assembly equals stitch, push, normals and export") {
  // buildOutlineGarment assembles the stitched garment in one pass from the two panels (each
  // pushed out of the body, with its normals and export order, on its own thread). Its arrays must
  // be bit for bit those of the stage functions run one after the other on the same panels:
  // stitchPanels, pushOutOfBody, computeVertexNormals (when anything moved), garmentExportMesh.
  // With minGap > 0 vertices move (seam vertices among them, on some examples), which changes
  // positions and normals on both sides of the seams.
  OutlineSolver& solver = mannequinSolver();
  for (const char* name : {"skirt", "pullover", "poncho", "dress"})
    for (float minGap : {0.0f, 0.01f, 0.03f}) {
      CAPTURE(name, minGap);
      Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
      OutlineGarmentOptions options;
      options.panel.pixel = 0.004f;
      options.minGap = minGap;
      OutlineGarment garment = buildOutlineGarment(solver, sketch, nullptr, options, name);

      PanelMeshOptions frontOptions, backOptions;
      backOptions.side = PanelSide::Back;
      PanelMesh front = buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                                       panelRim(garment.panels.front), frontOptions);
      PanelMesh back = buildPanelMesh(garment.panels.back.grid, garment.panels.back.depth,
                                      panelRim(garment.panels.back), backOptions);
      StitchedGarment stitched = stitchPanels(front, back);
      float lowest = 0.0f;
      size_t moved = pushOutOfBody(solver.field(), stitched.mesh, minGap, lowest);
      if (moved)
        computeVertexNormals(stitched.mesh, stitched.normals);
      ExportMesh exported = garmentExportMesh(stitched, name);
      if (minGap >= 0.03f)
        CHECK(moved > 0);
      CHECK(garment.mesh.positions == stitched.mesh.positions);
      CHECK(garment.mesh.indices == stitched.mesh.indices);
      CHECK(garment.normals == stitched.normals);
      checkSameExport(garment.exportMesh, exported);
      CHECK(garment.stats.projectedVertices == moved);
      CHECK(garment.stats.lowestBodyDistance == lowest);
      CHECK(garment.stats.boundaryLoops == stitched.boundaryLoops);
      CHECK(garment.stats.unmatchedSeamVertices == stitched.unmatchedSeamVertices);
    }
}

TEST_CASE("outline garment: both panels side by side equal solveFront then solveBack") {
  // OutlineSolver::solveGarment runs the front panel's depth and tension on a thread of their own
  // while the back panel is solved, each stage with one thread; every array of both panels must
  // be bit for bit what solveFront and solveBack give in a row with all threads. The pullover has
  // a back view of its own (a redrawn neckline), the others reuse the front outline.
  auto same = [](const Panel& a, const Panel& b) {
    CHECK(a.grid.width == b.grid.width);
    CHECK(a.grid.height == b.grid.height);
    CHECK(a.classes == b.classes);
    CHECK(a.inside == b.inside);
    CHECK(std::memcmp(a.depth.values.data(), b.depth.values.data(),
                      std::min(a.depth.values.size(), b.depth.values.size()) * sizeof(float)) == 0);
    CHECK(std::memcmp(a.distance.values.data(), b.distance.values.data(),
                      std::min(a.distance.values.size(), b.distance.values.size()) *
                          sizeof(float)) == 0);
    CHECK(a.bridged == b.bridged);
    CHECK(a.rim == b.rim);
    CHECK(a.rimDistance == b.rimDistance);
    CHECK(a.pieces.size() == b.pieces.size());
  };
  for (const char* name : {"skirt", "pullover", "poncho", "trousers"}) {
    CAPTURE(name);
    Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
    PanelOptions options;
    options.pixel = 0.004f;
    Outline front = replayView(sketch.front, sketch.settings);
    ClosedOutline frontOutline = closedOutlineOrThrow(front, name);
    std::optional<ClosedOutline> backOutline;
    if (sketch.back && !sketch.back->strokes.empty())
      backOutline = backViewOutline(front, *sketch.back, sketch.settings);
    OutlineSolver serialSolver(mannequinBody().mesh, mannequinSolver().field());
    Panel serialFront = serialSolver.solveFront(frontOutline, options);
    Panel serialBack = serialSolver.solveBack(frontOutline, serialFront,
                                              backOutline ? &*backOutline : nullptr, options);
    OutlineSolver solver(mannequinBody().mesh, mannequinSolver().field());
    std::exception_ptr backError;
    Garment garment = solver.solveGarment(
        frontOutline, [&] { return backOutline; }, options, "front", "back", backError);
    REQUIRE(!backError);
    CHECK(garment.back.grid.pixelCount() > 0);
    same(garment.front, serialFront);
    same(garment.back, serialBack);
  }
}
