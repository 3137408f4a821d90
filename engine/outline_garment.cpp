#include "outline_garment.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "error.h"
#include "huge_pages.h"
#include "parallel.h"

namespace gs {

namespace {

// The export mesh by a hash map on (position, uv) pairs, in first-use order: the general case,
// used when some uv index goes with more than one position.
void exportByPairs(const StitchedGarment& garment, ExportMesh& out) {
  std::unordered_map<uint64_t, uint32_t> vertexOf;
  const TriangleMesh& mesh = garment.mesh;
  out.positions.clear();
  out.normals.clear();
  out.uvs.clear();
  out.indices.clear();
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
}

// The geometry of garmentExportMesh into `out`, reusing the storage of out's arrays and of
// `firstIn` (scratch, any contents). With spareUvIndices (which must be &garment.uvIndices) the uv
// index array is swapped with the output's index array and rewritten in place, which saves
// allocating another array of that size (the garment is left with out's old indices instead).
void splitAtUvSeams(const StitchedGarment& garment, std::vector<uint32_t>* spareUvIndices,
                    std::vector<std::vector<uint32_t>>& firstIn, ExportMesh& out) {
  // One output vertex per distinct (position, uv) pair, in first-use order. In a stitched garment
  // each uv index belongs to one panel vertex and so to one position, which makes the uv index
  // alone the key: flat arrays indexed by it replace the hash map, and the first-use order comes
  // from a prefix sum over corner ranges, so all threads share the work. Should a uv index turn
  // up with two positions, the general hash map takes over (same result).
  const TriangleMesh& mesh = garment.mesh;
  const std::vector<uint32_t>& uvIndex = garment.uvIndices;
  const size_t corners = mesh.indices.size(), uvCount = garment.uvs.size();
  constexpr uint32_t kNone = ~0u;
  if (uvIndex.size() != corners)
    throw InputError("garment export: " + std::to_string(uvIndex.size()) + " uv indices for " +
                     std::to_string(corners) + " triangle corners");
  const size_t parts = std::min<size_t>(defaultThreadCount(), std::max<size_t>(1, corners >> 16));
  const size_t partSize = (corners + parts - 1) / parts;
  // firstIn[part][t]: the first corner of that part with uv index t.
  if (firstIn.size() < parts)
    firstIn.resize(parts);
  std::atomic<bool> general{false}, outOfRange{false};
  parallelFor(parts, 1, unsigned(parts), [&](size_t part) {
    std::vector<uint32_t>& first = firstIn[part];
    resizeHuge(first, uvCount);
    std::fill(first.begin(), first.end(), kNone);
    size_t end = std::min(corners, (part + 1) * partSize);
    bool mixed = false;
    for (size_t c = part * partSize; c < end; ++c) {
      uint32_t t = uvIndex[c];
      if (t >= uvCount) {
        outOfRange = true;
        continue;
      }
      if (first[t] == kNone)
        first[t] = uint32_t(c);
      else
        mixed |= mesh.indices[first[t]] != mesh.indices[c];
    }
    if (mixed)
      general = true;
  });
  if (outOfRange)
    throw InputError("garment export: a uv index is not below the " + std::to_string(uvCount) +
                     " uvs");
  // firstIn[0][t] becomes the first corner overall; firstCount[part]: uv indices first used in
  // that part, counted per merging chunk and summed.
  std::vector<std::atomic<size_t>> firstCount(parts);
  parallelForChunks(uvCount, 1 << 16, 0, [&](size_t begin, size_t end) {
    std::vector<size_t> counts(parts, 0);
    bool mixed = false;
    for (size_t t = begin; t < end; ++t) {
      uint32_t f = kNone;
      size_t owner = 0;
      for (size_t part = 0; part < parts; ++part) {
        uint32_t g = firstIn[part][t];
        if (g == kNone)
          continue;
        if (f == kNone)
          f = g, owner = part;
        else
          mixed |= mesh.indices[f] != mesh.indices[g];
      }
      firstIn[0][t] = f;
      if (f != kNone)
        counts[owner]++;
    }
    for (size_t part = 0; part < parts; ++part)
      firstCount[part] += counts[part];
    if (mixed)
      general = true;
  });
  if (general) {
    exportByPairs(garment, out);
    return;
  }
  std::vector<size_t> partStart(parts + 1, 0);
  for (size_t part = 0; part < parts; ++part)
    partStart[part + 1] = partStart[part] + firstCount[part];
  const size_t vertexCount = partStart[parts];
  resizeHuge(out.positions, vertexCount);
  resizeHuge(out.normals, vertexCount);
  resizeHuge(out.uvs, vertexCount);
  if (spareUvIndices)
    out.indices.swap(*spareUvIndices);
  else
    resizeHuge(out.indices, corners);
  const uint32_t* uvOfCorner = spareUvIndices ? out.indices.data() : uvIndex.data();
  // The output vertex of each uv index, in the order of their first corners. It reuses a part's
  // array that is no longer needed; with one part that is `first` itself, which stays correct
  // because each entry is overwritten at its own first corner c with a value at most c, below
  // every later corner it is compared with.
  std::vector<uint32_t>& vertexOf = parts > 1 ? firstIn[1] : firstIn[0];
  const std::vector<uint32_t>& first = firstIn[0];
  parallelFor(parts, 1, unsigned(parts), [&](size_t part) {
    uint32_t next = uint32_t(partStart[part]);
    size_t end = std::min(corners, (part + 1) * partSize);
    std::vector<uint32_t>& target = vertexOf;
    for (size_t c = part * partSize; c < end; ++c) {
      uint32_t t = uvOfCorner[c];
      if (first[t] != uint32_t(c))
        continue;
      uint32_t p = mesh.indices[c];
      out.positions[next] = mesh.positions[p];
      out.normals[next] = garment.normals[p];
      out.uvs[next] = garment.uvs[t];
      target[t] = next++;
    }
  });
  parallelForChunks(corners, 1 << 16, 0, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c)
      out.indices[c] = vertexOf[uvOfCorner[c]];
  });
}

ExportMesh garmentShell(const std::string& name, glm::vec4 baseColor) {
  ExportMesh out;
  out.name = name;
  out.baseColor = baseColor;
  out.roughness = 0.85f;
  out.doubleSided = true; // open garments show their inside at hems and necklines
  return out;
}

// Resets out's material and name to garmentShell's, keeping its arrays' storage.
void resetToShell(ExportMesh& out, const std::string& name, glm::vec4 baseColor) {
  ExportMesh shell = garmentShell(name, baseColor);
  shell.positions.swap(out.positions);
  shell.normals.swap(out.normals);
  shell.uvs.swap(out.uvs);
  shell.indices.swap(out.indices);
  out = std::move(shell);
}

template <typename T>
void copyInto(std::vector<T>& dst, const std::vector<T>& src) {
  resizeHuge(dst, src.size());
  std::copy(src.begin(), src.end(), dst.begin());
}

} // namespace

ExportMesh garmentExportMesh(const StitchedGarment& garment, const std::string& name,
                             glm::vec4 baseColor) {
  ExportMesh out = garmentShell(name, baseColor);
  std::vector<std::vector<uint32_t>> firstIn;
  splitAtUvSeams(garment, nullptr, firstIn, out);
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

} // namespace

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

namespace {

// One vertex of pushOutOfBody; returns whether it was closer than minGap. `d` is left as the
// field's sample at the final p (the loop below samples after each move).
bool pushOut(const ScalarField& field, glm::vec3& p, float minGap, float h, float& d) {
  d = field.sample(p);
  if (d >= minGap)
    return false;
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
  return true;
}

} // namespace

size_t pushOutOfBody(const ScalarField& field, TriangleMesh& mesh, float minGap, float& lowest) {
  std::atomic<size_t> moved{0};
  std::mutex mutex;
  lowest = std::numeric_limits<float>::max();
  float h = 0.5f * field.grid.voxel;
  parallelForChunks(mesh.positions.size(), 1 << 14, 0, [&](size_t begin, size_t end) {
    size_t movedHere = 0;
    float here = std::numeric_limits<float>::max();
    for (size_t v = begin; v < end; ++v) {
      float d;
      movedHere += pushOut(field, mesh.positions[v], minGap, h, d);
      here = std::min(here, d);
    }
    moved += movedHere;
    std::lock_guard<std::mutex> lock(mutex);
    lowest = std::min(lowest, here);
  });
  return moved;
}

OutlineGarment buildOutlineGarment(OutlineSolver& solver, const Sketch& sketch,
                                   const Sketch* backSketch, const OutlineGarmentOptions& options,
                                   const std::string& source) {
  OutlineGarment garment;
  buildOutlineGarment(solver, sketch, backSketch, options, source, garment);
  return garment;
}

void buildOutlineGarment(OutlineSolver& solver, const Sketch& sketch, const Sketch* backSketch,
                         const OutlineGarmentOptions& options, const std::string& source,
                         OutlineGarment& garment) {
  if (!solver.garmentScratch())
    solver.garmentScratch() = std::make_shared<OutlineGarmentScratch>();
  buildOutlineGarment(panelSolverOf(solver, *solver.garmentScratch()), sketch, backSketch, options,
                      source, garment);
}

void buildOutlineGarment(const OutlinePanelSolver& solver, const Sketch& sketch,
                         const Sketch* backSketch, const OutlineGarmentOptions& options,
                         const std::string& source, OutlineGarment& garment) {
  auto start = std::chrono::steady_clock::now();
  OutlineGarmentScratch& scratch = *solver.scratch;
  garment.stats = {};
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

  PanelMeshOptions frontOptions;
  frontOptions.side = PanelSide::Front;
  PanelMesh& frontMesh = scratch.front;
  std::string name = sketch.name.empty() ? "garment" : sketch.name;
  auto meshStart = std::chrono::steady_clock::now();
  // The results are swapped out of the scratch (rather than moved), so that both keep storage.
  if (options.frontOnly) {
    buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                   panelRim(garment.panels.front), frontOptions, frontMesh);
    garment.panels.back = Panel();
    garment.stats.projectedVertices = pushOutOfBody(*solver.field, frontMesh.mesh, options.minGap,
                                                    garment.stats.lowestBodyDistance);
    computeVertexNormals(frontMesh.mesh, garment.normals);
    // As panelExportMesh(frontMesh, name).
    resetToShell(garment.exportMesh, name, kGarmentColour);
    copyInto(garment.exportMesh.positions, frontMesh.mesh.positions);
    copyInto(garment.exportMesh.indices, frontMesh.mesh.indices);
    copyInto(garment.exportMesh.normals, garment.normals);
    copyInto(garment.exportMesh.uvs, frontMesh.uvs);
    garment.stats.boundaryLoops = countBoundaryLoops(frontMesh.mesh);
    garment.mesh.positions.swap(frontMesh.mesh.positions);
    garment.mesh.indices.swap(frontMesh.mesh.indices);
  } else {
    auto backStart = std::chrono::steady_clock::now();
    try {
      garment.panels.back = solver.solveBack(frontOutline, garment.panels.front,
                                             backOutline ? &*backOutline : nullptr, options.panel,
                                             source + ": back outline");
    } catch (...) {
      // The front mesh is built after the back solve (below, beside the back mesh); a serial
      // build used to meet its error first, so that error still wins.
      buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                     panelRim(garment.panels.front), frontOptions, frontMesh);
      throw;
    }
    double backMs = msSince(backStart);
    PanelMeshOptions backOptions;
    backOptions.side = PanelSide::Back;
    PanelMesh& backMesh = scratch.back;
    // Both panel meshes at once, one thread each: much of a panel's meshing is serial (loop
    // tracing, the band's zip), so two single-threaded builds side by side keep both cores busy
    // where two multi-threaded builds in a row leave one idle. A panel mesh does not depend on
    // the thread count. The front's error, the one a serial build would meet first, wins.
    frontOptions.threads = backOptions.threads = 1;
    std::exception_ptr frontError;
    std::thread frontThread([&] {
      try {
        buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                       panelRim(garment.panels.front), frontOptions, frontMesh);
      } catch (...) {
        frontError = std::current_exception();
      }
    });
    std::exception_ptr backError;
    try {
      buildPanelMesh(garment.panels.back.grid, garment.panels.back.depth,
                     panelRim(garment.panels.back), backOptions, backMesh);
    } catch (...) {
      backError = std::current_exception();
    }
    frontThread.join();
    if (frontError)
      std::rethrow_exception(frontError);
    if (backError)
      std::rethrow_exception(backError);
    StitchedGarment& stitched = scratch.stitched;
    stitchPanels(frontMesh, backMesh, stitched);
    garment.stats.projectedVertices = pushOutOfBody(*solver.field, stitched.mesh, options.minGap,
                                                    garment.stats.lowestBodyDistance);
    if (garment.stats.projectedVertices)
      computeVertexNormals(stitched.mesh, stitched.normals);
    // The same as garmentExportMesh(stitched, name), reusing the uv index array.
    resetToShell(garment.exportMesh, name, kGarmentColour);
    splitAtUvSeams(stitched, &stitched.uvIndices, scratch.firstUse, garment.exportMesh);
    garment.mesh.positions.swap(stitched.mesh.positions);
    garment.mesh.indices.swap(stitched.mesh.indices);
    garment.normals.swap(stitched.normals);
    garment.stats.boundaryLoops = stitched.boundaryLoops;
    garment.stats.unmatchedSeamVertices = stitched.unmatchedSeamVertices;
    garment.stats.meshMs -= backMs;
  }
  garment.stats.meshMs += msSince(meshStart);
  garment.stats.front = garment.panels.front.stats;
  garment.stats.back = garment.panels.back.stats;
  garment.stats.totalMs = msSince(start);
}

} // namespace gs
