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
#include "field_sample.h"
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
// `firstIn` (scratch, any contents).
void splitAtUvSeams(const StitchedGarment& garment, std::vector<std::vector<uint32_t>>& firstIn,
                    ExportMesh& out) {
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
  resizeHuge(out.indices, corners);
  const uint32_t* uvOfCorner = uvIndex.data();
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
  splitAtUvSeams(garment, firstIn, out);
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

// pushOut's moves, for a vertex p closer than minGap (d, its sample): the rare case, kept out of
// line so that the common one (a single sample) stays small enough for the field sample's set-up
// to be inlined into the AVX2 kernel (out of line, the baseline build's float floor costs dozens
// of instructions per vertex).
[[gnu::noinline]] void pushOutSteps(const ScalarField& field, glm::vec3& p, float minGap, float h,
                                    float& d) {
  for (int step = 0; step < 4 && d < minGap; ++step) {
    glm::vec3 g(sampleFieldInline(field, p + glm::vec3(h, 0, 0)) -
                    sampleFieldInline(field, p - glm::vec3(h, 0, 0)),
                sampleFieldInline(field, p + glm::vec3(0, h, 0)) -
                    sampleFieldInline(field, p - glm::vec3(0, h, 0)),
                sampleFieldInline(field, p + glm::vec3(0, 0, h)) -
                    sampleFieldInline(field, p - glm::vec3(0, 0, h)));
    float length = glm::length(g);
    if (!(length > 0.0f))
      break;
    p += (minGap - d + 1e-4f * field.grid.voxel) * (g / length);
    d = sampleFieldInline(field, p);
  }
}

// One vertex of pushOutOfBody; returns whether it was closer than minGap. `d` is left as the
// field's sample at the final p (pushOutSteps samples after each move).
[[gnu::always_inline]] inline bool pushOut(const ScalarField& field, glm::vec3& p, float minGap,
                                           float h, float& d) {
  d = sampleFieldInline(field, p);
  if (d >= minGap)
    return false;
  pushOutSteps(field, p, minGap, h, d);
  return true;
}

// pushOutRange one vertex at a time (CPUs without AVX2, and the AVX2 kernel's last vertices).
GS_AVX2_CLONE size_t pushOutRangeScalar(const ScalarField& field, glm::vec3* positions,
                                        size_t begin, size_t end, const uint8_t* skip, float minGap,
                                        float& lowest) {
  const float h = 0.5f * field.grid.voxel;
  size_t moved = 0;
  float here = lowest;
  for (size_t v = begin; v < end; ++v) {
    if (skip && skip[v])
      continue;
    float d;
    moved += pushOut(field, positions[v], minGap, h, d);
    here = std::min(here, d);
  }
  lowest = here;
  return moved;
}

#if GS_FIELD_SAMPLE_AVX2
// pushOutRange's first samples 8 vertices at a time (sampleField8: the same bits); the few
// vertices closer than minGap take pushOutSteps one by one. The running minimum is kept per lane
// and reduced at the end: a min is exact, so only a tie of -0 and +0 could come out differently.
__attribute__((target("avx2"))) size_t pushOutRangeAvx2(const ScalarField& field,
                                                        glm::vec3* positions, size_t begin,
                                                        size_t end, const uint8_t* skip,
                                                        float minGap, float& lowest) {
  const float h = 0.5f * field.grid.voxel;
  size_t moved = 0;
  __m256 here = _mm256_set1_ps(lowest);
  const __m256 gap = _mm256_set1_ps(minGap);
  const __m256i stride = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
  size_t v = begin;
  for (; v + 8 <= end; v += 8) {
    const float* p = &positions[v].x;
    int live = 0xff;
    if (skip)
      for (int q = 0; q < 8; ++q)
        live &= ~(int(skip[v + size_t(q)] != 0) << q);
    if (live == 0)
      continue;
    const __m256 d =
        sampleField8(field, _mm256_i32gather_ps(p, stride, 4),
                     _mm256_i32gather_ps(p + 1, stride, 4), _mm256_i32gather_ps(p + 2, stride, 4));
    alignas(32) float dLanes[8];
    _mm256_store_ps(dLanes, d);
    int close = live & _mm256_movemask_ps(_mm256_cmp_ps(d, gap, _CMP_NGE_UQ)); // !(d >= minGap)
    for (; close; close &= close - 1) {
      const int q = __builtin_ctz(unsigned(close));
      pushOutSteps(field, positions[v + size_t(q)], minGap, h, dLanes[q]);
      ++moved;
    }
    const __m256i liveMask = laneMask(live);
    here =
        _mm256_blendv_ps(here, minOf(here, _mm256_load_ps(dLanes)), _mm256_castsi256_ps(liveMask));
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, here);
  float low = lanes[0];
  for (int q = 1; q < 8; ++q)
    low = std::min(low, lanes[q]);
  moved += pushOutRangeScalar(field, positions, v, end, skip, minGap, low);
  lowest = low;
  return moved;
}
#endif

// pushOut on positions[begin, end), except where skip (when given) is non-zero: returns how many
// moved; `lowest` gets the min of itself and their final distances.
size_t pushOutRange(const ScalarField& field, glm::vec3* positions, size_t begin, size_t end,
                    const uint8_t* skip, float minGap, float& lowest) {
#if GS_FIELD_SAMPLE_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && field.values.size() < (size_t(1) << 31))
    return pushOutRangeAvx2(field, positions, begin, end, skip, minGap, lowest);
#endif
  return pushOutRangeScalar(field, positions, begin, end, skip, minGap, lowest);
}

constexpr uint32_t kUnused = ~0u;
constexpr uint8_t kSeamVertex = 2, kNearSeam = 1;

// A panel's share of the garment, on the panel's own thread right after its mesh, so that both
// panels' passes over their millions of corners run side by side:
//  - pushes its vertices out of the body, all but the seam rim vertices (where they end up is
//    known only after the weld);
//  - area-weighted normals over its own triangles, as computeVertexNormals sums them; they are the
//    garment's except at the corners of triangles that touch a seam rim vertex (those triangles
//    change with the weld), which are flagged and whose triangles are listed for the redo;
//  - the export order: each vertex's rank among the panel's vertices by first corner (the
//    garment's triangles run the front's, then the back's, so this is garmentExportMesh's order).
GS_AVX2_CLONE void preparePanel(const ScalarField& field, float minGap, PanelMesh& panel,
                                OutlineGarmentScratch::PanelExtras& extras) {
  const size_t vertexCount = panel.mesh.positions.size();
  const std::vector<uint32_t>& indices = panel.mesh.indices;
  const size_t corners = indices.size() / 3 * 3;
  std::vector<uint8_t>& near = extras.nearSeam;
  resizeHuge(near, vertexCount);
  std::fill(near.begin(), near.end(), uint8_t(0));
  for (size_t k = 0; k < panel.rimVertices.size(); ++k)
    if (panel.rimSeam[k])
      near[panel.rimVertices[k]] = kSeamVertex;
  extras.lowest = std::numeric_limits<float>::max();
  extras.moved = pushOutRange(field, panel.mesh.positions.data(), 0, vertexCount, near.data(),
                              minGap, extras.lowest);
  const uint32_t* index = indices.data();
  // Seam vertices are rim vertices, which only the band's triangles use: the grid's triangles
  // come first and join grid vertices only (engine/outline_mesh.h).
  const size_t bandCorners = std::min(corners, panel.stats.gridCells * 6);
  for (size_t t = bandCorners; t < corners; t += 3) {
    uint32_t a = index[t], b = index[t + 1], c = index[t + 2];
    if ((near[a] | near[b] | near[c]) & kSeamVertex) {
      near[a] |= kNearSeam;
      near[b] |= kNearSeam;
      near[c] |= kNearSeam;
    }
  }
  resizeHuge(extras.normals, vertexCount);
  resizeHuge(extras.firstUse, vertexCount);
  glm::vec3* out = extras.normals.data();
  uint32_t* rank = extras.firstUse.data();
  std::fill(out, out + vertexCount, glm::vec3(0.0f));
  std::fill(rank, rank + vertexCount, kUnused);
  extras.seamTriangles.clear();
  const glm::vec3* p = panel.mesh.positions.data();
  uint32_t next = 0;
  for (size_t t = 0; t < corners; t += 3) {
    uint32_t a = index[t], b = index[t + 1], c = index[t + 2];
    glm::vec3 n = glm::cross(p[b] - p[a], p[c] - p[a]);
    out[a] += n;
    out[b] += n;
    out[c] += n;
    if (near[a] | near[b] | near[c])
      extras.seamTriangles.push_back(uint32_t(t));
    for (uint32_t v : {a, b, c})
      if (rank[v] == kUnused)
        rank[v] = next++;
  }
  for (size_t c = corners; c < indices.size(); ++c)
    if (rank[index[c]] == kUnused)
      rank[index[c]] = next++;
  extras.used = next;
  for (size_t v = 0; v < vertexCount; ++v) {
    float length = glm::length(out[v]);
    out[v] = length > 0.0f ? out[v] / length : glm::vec3(0.0f);
  }
}

// The garment from two prepared panels, into `garment` (mesh, normals, export mesh, stats): the
// same arrays as stitchPanels, pushOutOfBody, computeVertexNormals and garmentExportMesh give in a
// row, bit for bit, each written once at its final place.
void assembleGarment(const ScalarField& field, float minGap, OutlineGarmentScratch& scratch,
                     OutlineGarment& garment) {
  const PanelMesh& front = scratch.front;
  const PanelMesh& back = scratch.back;
  const OutlineGarmentScratch::PanelExtras& fx = scratch.frontExtras;
  const OutlineGarmentScratch::PanelExtras& bx = scratch.backExtras;
  SeamWeld& weld = scratch.weld;
  weldSeams(front, back, weld);
  const std::vector<uint32_t>& remap = weld.remap;
  const size_t frontCount = front.mesh.positions.size(), backCount = back.mesh.positions.size();
  const size_t total = frontCount + weld.keptBackVertices;
  constexpr size_t kGrain = size_t(1) << 16;

  // Positions: the front's, then the back's kept ones; welded z the mean (in welds order).
  std::vector<glm::vec3>& positions = garment.mesh.positions;
  resizeHuge(positions, total);
  std::vector<glm::vec3>& normals = garment.normals;
  resizeHuge(normals, total);
  parallelForChunks(frontCount, kGrain, 0, [&](size_t begin, size_t end) {
    std::copy(front.mesh.positions.begin() + ptrdiff_t(begin),
              front.mesh.positions.begin() + ptrdiff_t(end), positions.begin() + ptrdiff_t(begin));
    std::copy(fx.normals.begin() + ptrdiff_t(begin), fx.normals.begin() + ptrdiff_t(end),
              normals.begin() + ptrdiff_t(begin));
  });
  parallelForChunks(backCount, kGrain, 0, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v)
      if (remap[v] >= frontCount) {
        positions[remap[v]] = back.mesh.positions[v];
        normals[remap[v]] = bx.normals[v];
      }
  });
  for (auto [v, f] : weld.welds) {
    glm::vec3& q = positions[f];
    q.z = 0.5f * (q.z + back.mesh.positions[v].z);
  }
  // The seam rim vertices left out by the panels' pushes, each once where it ended up.
  size_t moved = fx.moved + bx.moved;
  float lowest = std::min(fx.lowest, bx.lowest);
  const float h = 0.5f * field.grid.voxel;
  for (const PanelMesh* panel : {&front, &back})
    for (size_t k = 0; k < panel->rimVertices.size(); ++k) {
      uint32_t v = panel->rimVertices[k];
      if (!panel->rimSeam[k] || (panel == &back && remap[v] < frontCount))
        continue;
      float d;
      moved += pushOut(field, positions[panel == &back ? remap[v] : v], minGap, h, d);
      lowest = std::min(lowest, d);
    }
  garment.stats.projectedVertices = moved;
  garment.stats.lowestBodyDistance = lowest;

  // Normals redone where the weld changed a triangle: each flagged vertex sums all its triangles
  // (the listed ones) in garment order, the front's then the back's, with the final positions.
  // Each flagged vertex gets a slot in the order it is first met; slot[v] is 0 for the others
  // (and for every vertex between calls), slot numbers start at 1.
  std::vector<uint32_t>& slot = scratch.normalSlot;
  if (slot.size() < total)
    slot.resize(total, 0);
  std::vector<uint32_t>& flagged = scratch.flaggedVertices;
  std::vector<glm::vec3>& sums = scratch.flaggedSums;
  flagged.clear();
  sums.clear();
  auto addTriangle = [&](uint32_t a, uint32_t b, uint32_t c, bool na, bool nb, bool nc) {
    glm::vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    for (auto [v, isFlagged] : {std::pair{a, na}, std::pair{b, nb}, std::pair{c, nc}}) {
      if (!isFlagged)
        continue;
      if (slot[v] == 0) {
        flagged.push_back(v);
        sums.push_back(glm::vec3(0.0f));
        slot[v] = uint32_t(flagged.size());
      }
      sums[slot[v] - 1] += n;
    }
  };
  for (uint32_t t : fx.seamTriangles) {
    uint32_t a = front.mesh.indices[t], b = front.mesh.indices[t + 1],
             c = front.mesh.indices[t + 2];
    addTriangle(a, b, c, fx.nearSeam[a], fx.nearSeam[b], fx.nearSeam[c]);
  }
  for (uint32_t t : bx.seamTriangles) {
    uint32_t a = back.mesh.indices[t], b = back.mesh.indices[t + 1], c = back.mesh.indices[t + 2];
    addTriangle(remap[a], remap[b], remap[c], bx.nearSeam[a], bx.nearSeam[b], bx.nearSeam[c]);
  }
  for (size_t k = 0; k < flagged.size(); ++k) {
    float length = glm::length(sums[k]);
    normals[flagged[k]] = length > 0.0f ? sums[k] / length : glm::vec3(0.0f);
    slot[flagged[k]] = 0;
  }

  // Triangles: the front's, then the back's through the weld.
  const size_t frontCorners = front.mesh.indices.size(), backCorners = back.mesh.indices.size();
  std::vector<uint32_t>& indices = garment.mesh.indices;
  resizeHuge(indices, frontCorners + backCorners);
  ExportMesh& out = garment.exportMesh;
  resizeHuge(out.indices, frontCorners + backCorners);
  parallelForChunks(frontCorners, kGrain, 0, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c) {
      uint32_t v = front.mesh.indices[c];
      indices[c] = v;
      out.indices[c] = fx.firstUse[v];
    }
  });
  parallelForChunks(backCorners, kGrain, 0, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c) {
      uint32_t v = back.mesh.indices[c];
      indices[frontCorners + c] = remap[v];
      out.indices[frontCorners + c] = fx.used + bx.firstUse[v];
    }
  });
  // The export mesh: a vertex per panel vertex (seam vertices have a uv on each panel), in the
  // order of first corners.
  const size_t exportCount = size_t(fx.used) + size_t(bx.used);
  resizeHuge(out.positions, exportCount);
  resizeHuge(out.normals, exportCount);
  resizeHuge(out.uvs, exportCount);
  parallelForChunks(frontCount, kGrain, 0, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      uint32_t e = fx.firstUse[v];
      if (e == kUnused)
        continue;
      out.positions[e] = positions[v];
      out.normals[e] = normals[v];
      out.uvs[e] = front.uvs[v];
    }
  });
  parallelForChunks(backCount, kGrain, 0, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      if (bx.firstUse[v] == kUnused)
        continue;
      size_t e = size_t(fx.used) + bx.firstUse[v];
      out.positions[e] = positions[remap[v]];
      out.normals[e] = normals[remap[v]];
      out.uvs[e] = back.uvs[v];
    }
  });
  garment.stats.boundaryLoops = stitchedBoundaryLoops(front, back, remap);
  garment.stats.unmatchedSeamVertices = weld.unmatchedSeamVertices;
}

} // namespace

size_t pushOutOfBody(const ScalarField& field, TriangleMesh& mesh, float minGap, float& lowest) {
  std::atomic<size_t> moved{0};
  std::mutex mutex;
  lowest = std::numeric_limits<float>::max();
  parallelForChunks(mesh.positions.size(), 1 << 14, 0, [&](size_t begin, size_t end) {
    float here = std::numeric_limits<float>::max();
    moved += pushOutRange(field, mesh.positions.data(), begin, end, nullptr, minGap, here);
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

void solveOutlineGarment(const OutlinePanelSolver& solver, const Sketch& sketch,
                         const Sketch* backSketch, const OutlineGarmentOptions& options,
                         const std::string& source, OutlineGarment& garment) {
  auto start = std::chrono::steady_clock::now();
  garment.stats = {};
  Outline front = replayView(sketch.front, sketch.settings);
  ClosedOutline frontOutline = closedOutlineOrThrow(front, source + ": front outline");

  // A back view redraws parts of the front outline (a higher neckline): backViewOutline splices
  // its strokes into the front outline.
  const SketchView* backView = nullptr;
  const SketchSettings* backSettings = &sketch.settings;
  if (backSketch) {
    backView = backSketch->back ? &*backSketch->back : &backSketch->front;
    backSettings = &backSketch->settings;
  } else if (sketch.back && !sketch.back->strokes.empty()) {
    backView = &*sketch.back;
  }
  // Both panels: the front's depth and tension beside the back's solve (solveGarment). A back
  // solve's error waits for the front mesh: a serial build used to meet that one first.
  std::exception_ptr backError;
  if (options.frontOnly) {
    garment.panels.front =
        solver.solveFront(frontOutline, options.panel, source + ": front outline");
  } else {
    garment.panels = solver.solveGarment(
        frontOutline,
        [&]() -> std::optional<ClosedOutline> {
          if (backView && !backView->strokes.empty())
            return backViewOutline(front, *backView, *backSettings, source + ": back outline");
          return std::nullopt;
        },
        options.panel, source + ": front outline", source + ": back outline", backError);
  }
  if (backError) {
    // The front mesh's error (an outline too small for the pixel) is the one a serial build
    // meets first: it wins over the back's.
    PanelMeshOptions frontOptions;
    frontOptions.side = PanelSide::Front;
    buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                   panelRim(garment.panels.front), frontOptions, solver.scratch->front);
    std::rethrow_exception(backError);
  }
  if (options.frontOnly)
    garment.panels.back = Panel();
  garment.stats.front = garment.panels.front.stats;
  garment.stats.back = garment.panels.back.stats;
  garment.stats.totalMs = msSince(start);
}

void meshOutlineGarment(const OutlinePanelSolver& solver, const OutlineGarmentOptions& options,
                        const std::string& name, OutlineGarment& garment) {
  auto meshStart = std::chrono::steady_clock::now();
  OutlineGarmentScratch& scratch = *solver.scratch;
  PanelMeshOptions frontOptions;
  frontOptions.side = PanelSide::Front;
  PanelMesh& frontMesh = scratch.front;
  // The results are swapped out of the scratch (rather than moved), so that both keep storage.
  if (options.frontOnly) {
    buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                   panelRim(garment.panels.front), frontOptions, frontMesh);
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
    PanelMeshOptions backOptions;
    backOptions.side = PanelSide::Back;
    PanelMesh& backMesh = scratch.back;
    // Both panel meshes at once, one thread each: much of a panel's meshing is serial (loop
    // tracing, the band's zip), so two single-threaded builds side by side keep both cores busy
    // where two multi-threaded builds in a row leave one idle. A panel mesh does not depend on
    // the thread count. Each thread then prepares its panel's share of the garment (pushes,
    // normals, export order: preparePanel). The front's error, the one a serial build would meet
    // first, wins.
    frontOptions.threads = backOptions.threads = 1;
    const ScalarField& field = *solver.field;
    std::exception_ptr frontError;
    std::thread frontThread([&] {
      try {
        buildPanelMesh(garment.panels.front.grid, garment.panels.front.depth,
                       panelRim(garment.panels.front), frontOptions, frontMesh);
        preparePanel(field, options.minGap, frontMesh, scratch.frontExtras);
      } catch (...) {
        frontError = std::current_exception();
      }
    });
    std::exception_ptr backMeshError;
    try {
      buildPanelMesh(garment.panels.back.grid, garment.panels.back.depth,
                     panelRim(garment.panels.back), backOptions, backMesh);
      preparePanel(field, options.minGap, backMesh, scratch.backExtras);
    } catch (...) {
      backMeshError = std::current_exception();
    }
    frontThread.join();
    if (frontError)
      std::rethrow_exception(frontError);
    if (backMeshError)
      std::rethrow_exception(backMeshError);
    // The same as stitchPanels, pushOutOfBody, computeVertexNormals when anything moved, and
    // garmentExportMesh in a row, in one pass.
    resetToShell(garment.exportMesh, name, kGarmentColour);
    assembleGarment(field, options.minGap, scratch, garment);
  }
  garment.stats.meshMs = msSince(meshStart);
  garment.stats.totalMs += garment.stats.meshMs;
}

void buildOutlineGarment(const OutlinePanelSolver& solver, const Sketch& sketch,
                         const Sketch* backSketch, const OutlineGarmentOptions& options,
                         const std::string& source, OutlineGarment& garment) {
  solveOutlineGarment(solver, sketch, backSketch, options, source, garment);
  meshOutlineGarment(solver, options, outlineGarmentName(sketch), garment);
}

std::string outlineGarmentName(const Sketch& sketch) {
  return sketch.name.empty() ? "garment" : sketch.name;
}

} // namespace gs
