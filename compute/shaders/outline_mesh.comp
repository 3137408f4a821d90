// The grid part of the panel mesh (Turquin et al. 2004, figure 8; engine/outline_mesh.cpp steps
// 3 to 6 and the grid triangles): kept cells from the rim's row spans and blocked cells, the
// CPU's corner separation passes, boundary loops and the largest part, then vertices and
// triangles numbered by prefix sums over rows, so that the order is the CPU's (row-major).
// Bindings: 0 = span starts per cell row, 1 = spans (first, last cell), 2 = blocked cells,
// 3 = keep, 4 = next, 5 = seen (per pixel), 6 = reached, 7 = stack (per cell), 8 = row flags,
// 9 = info, 10 = row vertex starts, 11 = row cell starts, 12 = depth, 13 = vertex numbers,
// 14 = positions (3 floats), 15 = uvs (2 floats), 16 = indices, 17 = row boundary starts,
// 18 = boundary pixels. Dispatch (specialization
// constant 0 = mode): per cell (cellsX, cellsY); per row (rows, 1); one thread (1, 1); blocked
// (blocked count, 1). Modes with a loops phase (flags.w = 1) return at once unless there was a
// flood.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "outline_mesh_shared.h"

layout(constant_id = 0) const uint kMode = 0u;
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer SpanStart {
  uint spanStart[];
};
layout(std430, binding = 1) readonly buffer Spans {
  uint spans[];
};
layout(std430, binding = 2) readonly buffer Blocked {
  uint blocked[];
};
layout(std430, binding = 3) buffer Keep {
  uint keep[];
};
layout(std430, binding = 4) buffer Next {
  uint next[];
};
layout(std430, binding = 5) buffer Seen {
  uint seen[];
};
layout(std430, binding = 6) buffer Reached {
  uint reached[];
};
layout(std430, binding = 7) buffer Stack {
  uint stack[];
};
layout(std430, binding = 8) buffer RowFlags {
  uint rowFlags[];
};
layout(std430, binding = 9) buffer Info {
  uint info[];
};
layout(std430, binding = 10) buffer RowVertices {
  uint rowVertices[];
};
layout(std430, binding = 11) buffer RowCells {
  uint rowCells[];
};
layout(std430, binding = 12) readonly buffer Depth {
  float depth[];
};
layout(std430, binding = 13) buffer VertexIndex {
  uint vertexIndex[];
};
layout(std430, binding = 14) writeonly buffer Positions {
  float positions[];
};
layout(std430, binding = 15) writeonly buffer Uvs {
  float uvs[];
};
layout(std430, binding = 16) writeonly buffer Indices {
  uint indices[];
};
layout(std430, binding = 17) buffer RowBoundary {
  uint rowBoundary[];
};
layout(std430, binding = 18) buffer BoundaryList {
  uint boundaryList[];
};

int width() {
  return int(pc.size.x);
}
int height() {
  return int(pc.size.y);
}
int cellsX() {
  return int(pc.size.z);
}
int cellsY() {
  return int(pc.size.w);
}
uint cellIndex(int i, int j) {
  return uint(i) + pc.size.z * uint(j);
}
uint vertexId(int i, int j) {
  return uint(i) + pc.size.x * uint(j);
}
bool kept(int i, int j) {
  return i >= 0 && j >= 0 && i < cellsX() && j < cellsY() && keep[cellIndex(i, j)] != 0u;
}
bool used(int i, int j) {
  return kept(i - 1, j - 1) || kept(i, j - 1) || kept(i - 1, j) || kept(i, j);
}

// One window of the corner separation (engine/outline_mesh.cpp step 4): cells touching only at
// the corner (i, j); the upper one of the pair is dropped. Returns whether a cell was dropped.
bool separate(int i, int j, bool apply) {
  bool c00 = keep[cellIndex(i - 1, j - 1)] != 0u, c10 = keep[cellIndex(i, j - 1)] != 0u;
  bool c01 = keep[cellIndex(i - 1, j)] != 0u, c11 = keep[cellIndex(i, j)] != 0u;
  if (c00 && c11 && !c10 && !c01) {
    if (apply)
      keep[cellIndex(i, j)] = 0u;
    return true;
  }
  if (c10 && c01 && !c00 && !c11) {
    if (apply)
      keep[cellIndex(i - 1, j)] = 0u;
    return true;
  }
  return false;
}

// The CPU's passes (each a row-major scan, repeated until one changes nothing), skipping the rows
// a scan would leave alone: a row's windows read only that row and the one below, and only the
// row's own scans change the row, so a row needs scanning in a pass when it had a touch at the
// start (first pass) or changed in the previous pass, or when the row below changed in this one.
void separateAll() {
  uint dropped = 0u;
  for (;;) {
    bool any = false, belowChanged = false;
    for (int j = 1; j < cellsY(); ++j) {
      bool changed = false;
      if (rowFlags[j] != 0u || belowChanged)
        for (int i = 1; i < cellsX(); ++i)
          if (separate(i, j, true)) {
            changed = true;
            ++dropped;
          }
      rowFlags[j] = changed ? 1u : 0u;
      belowChanged = changed;
      any = any || changed;
    }
    if (!any)
      break;
  }
  info[kOutlineMeshInfoSeparated] = dropped;
}

// findLoops of engine/outline_mesh.cpp: loops in the order of their first pixel, twice their
// signed area (each term u x w of a unit step written as ux (wy - uy) - uy (wx - ux), exact in
// 32 bits), the largest outer loop (first of equal ones), the last outer loop and the holes.
void findLoops(uint phase) {
  if (phase == 1u && info[kOutlineMeshInfoOuter] <= 1u)
    return;
  const uint pixels = pc.size.x * pc.size.y;
  uint outer = 0u, largest = kOutlineMeshNone, innerStart = kOutlineMeshNone, holes = 0u;
  int largestArea = 0;
  // The pixels with a boundary edge, in increasing order (the CPU scans all pixels for them).
  const uint boundary = info[kOutlineMeshInfoBoundary];
  for (uint b = 0u; b < boundary; ++b) {
    const uint v = boundaryList[b];
    if (seen[v] != 0u)
      continue;
    int area = 0;
    uint u = v;
    for (uint steps = 0u; steps <= pixels; ++steps) {
      seen[u] = 1u;
      uint w = next[u];
      if (w == kOutlineMeshNone)
        break; // not a loop (cannot happen once no cells touch at a corner only)
      int ux = int(u % pc.size.x), uy = int(u / pc.size.x);
      int wx = int(w % pc.size.x), wy = int(w / pc.size.x);
      area += ux * (wy - uy) - uy * (wx - ux);
      u = w;
      if (u == v)
        break;
    }
    if (area > 0) {
      ++outer;
      if (largest == kOutlineMeshNone || area > largestArea) {
        largest = v;
        largestArea = area;
      }
      innerStart = v;
    } else {
      ++holes;
    }
  }
  if (phase == 0u) {
    info[kOutlineMeshInfoOuter] = outer;
    info[kOutlineMeshInfoLargest] = largest;
    info[kOutlineMeshInfoLargestArea] = uint(largestArea);
  }
  info[kOutlineMeshInfoInnerStart] = innerStart;
  info[kOutlineMeshInfoHoles] = holes;
}

// Keeps only the cells edge-connected to the cell on the inner side of the largest loop's first
// edge (the CPU's flood), when there is more than one outer loop.
void flood() {
  if (info[kOutlineMeshInfoOuter] <= 1u)
    return;
  uint v = info[kOutlineMeshInfoLargest], w = next[v];
  int vi = int(v % pc.size.x), vj = int(v / pc.size.x);
  int wi = int(w % pc.size.x), wj = int(w / pc.size.x);
  int ci = wi > vi ? vi : wj > vj ? vi - 1 : wi < vi ? vi - 1 : vi;
  int cj = wi > vi ? vj : wj > vj ? vj : wi < vi ? vj - 1 : vj - 1;
  uint top = 0u;
  stack[top++] = cellIndex(ci, cj);
  reached[cellIndex(ci, cj)] = 1u;
  while (top > 0u) {
    uint c = stack[--top];
    int i = int(c % pc.size.z), j = int(c / pc.size.z);
    for (int d = 0; d < 4; ++d) {
      int a = i + (d == 0 ? 1 : d == 1 ? -1 : 0), b = j + (d == 2 ? 1 : d == 3 ? -1 : 0);
      if (kept(a, b) && reached[cellIndex(a, b)] == 0u) {
        reached[cellIndex(a, b)] = 1u;
        stack[top++] = cellIndex(a, b);
      }
    }
  }
  uint dropped = 0u;
  const uint cells = pc.size.z * pc.size.w;
  for (uint c = 0u; c < cells; ++c) {
    dropped += keep[c] != 0u && reached[c] == 0u ? 1u : 0u;
    keep[c] = reached[c];
  }
  info[kOutlineMeshInfoDropped] = dropped;
}

void main() {
  const uvec2 id = gl_GlobalInvocationID.xy;
  if (kMode == kOutlineMeshSeparate || kMode == kOutlineMeshLoops || kMode == kOutlineMeshFlood ||
      kMode == kOutlineMeshScan || kMode == kOutlineMeshBoundaryScan) {
    if (id.x != 0u || id.y != 0u)
      return;
    if (kMode == kOutlineMeshSeparate) {
      separateAll();
    } else if (kMode == kOutlineMeshLoops) {
      findLoops(pc.flags.w);
    } else if (kMode == kOutlineMeshFlood) {
      flood();
    } else if (kMode == kOutlineMeshBoundaryScan) {
      if (pc.flags.w == 1u && info[kOutlineMeshInfoOuter] <= 1u)
        return;
      rowBoundary[0] = 0u;
      for (int j = 0; j < height(); ++j)
        rowBoundary[j + 1] += rowBoundary[j];
      info[kOutlineMeshInfoBoundary] = rowBoundary[height()];
    } else {
      rowVertices[0] = 0u;
      for (int j = 0; j < height(); ++j)
        rowVertices[j + 1] += rowVertices[j];
      rowCells[0] = 0u;
      for (int j = 0; j < cellsY(); ++j)
        rowCells[j + 1] += rowCells[j];
      info[kOutlineMeshInfoVertices] = rowVertices[height()];
      info[kOutlineMeshInfoCells] = rowCells[cellsY()];
    }
    return;
  }
  if (kMode == kOutlineMeshBlock) {
    if (id.x < pc.flags.z)
      keep[blocked[id.x]] = 0u;
    return;
  }
  if (kMode == kOutlineMeshCells || kMode == kOutlineMeshTrace) {
    const int i = int(id.x), j = int(id.y);
    if (i >= cellsX() || j >= cellsY())
      return;
    if (kMode == kOutlineMeshCells) {
      uint inside = 0u;
      for (uint s = spanStart[j]; s < spanStart[j + 1]; ++s)
        inside |= uint(i) >= spans[2u * s] && uint(i) <= spans[2u * s + 1u] ? 1u : 0u;
      keep[cellIndex(i, j)] = inside;
      return;
    }
    // Trace: in the first phase always, in the second only after a flood.
    if (pc.flags.w == 1u && info[kOutlineMeshInfoOuter] <= 1u)
      return;
    if (keep[cellIndex(i, j)] == 0u)
      return;
    if (!kept(i, j - 1))
      next[vertexId(i, j)] = vertexId(i + 1, j);
    if (!kept(i + 1, j))
      next[vertexId(i + 1, j)] = vertexId(i + 1, j + 1);
    if (!kept(i, j + 1))
      next[vertexId(i + 1, j + 1)] = vertexId(i, j + 1);
    if (!kept(i - 1, j))
      next[vertexId(i, j + 1)] = vertexId(i, j);
    return;
  }
  // Per-row modes.
  const int j = int(id.x);
  if (id.y != 0u)
    return;
  if (kMode == kOutlineMeshRowPattern) {
    if (j >= cellsY())
      return;
    bool touch = false;
    if (j >= 1)
      for (int i = 1; i < cellsX() && !touch; ++i)
        touch = separate(i, j, false);
    rowFlags[j] = touch ? 1u : 0u;
  } else if (kMode == kOutlineMeshRowBoundary || kMode == kOutlineMeshBoundaryList) {
    if (j >= height() || (pc.flags.w == 1u && info[kOutlineMeshInfoOuter] <= 1u))
      return;
    const uint row = uint(j) * pc.size.x;
    uint at = kMode == kOutlineMeshBoundaryList ? rowBoundary[j] : 0u;
    for (uint i = 0u; i < pc.size.x; ++i)
      if (next[row + i] != kOutlineMeshNone) {
        if (kMode == kOutlineMeshBoundaryList)
          boundaryList[at] = row + i;
        ++at;
      }
    if (kMode == kOutlineMeshRowBoundary)
      rowBoundary[j + 1] = at;
  } else if (kMode == kOutlineMeshRowCounts) {
    if (j >= height())
      return;
    uint count = 0u, cells = 0u;
    for (int i = 0; i < width(); ++i)
      count += used(i, j) ? 1u : 0u;
    rowVertices[j + 1] = count;
    if (j < cellsY()) {
      for (int i = 0; i < cellsX(); ++i)
        cells += keep[cellIndex(i, j)];
      rowCells[j + 1] = cells;
    }
  } else if (kMode == kOutlineMeshVertices) {
    if (j >= height())
      return;
    uint index = rowVertices[j];
    for (int i = 0; i < width(); ++i) {
      const uint pixel = vertexId(i, j);
      if (!used(i, j)) {
        vertexIndex[pixel] = kOutlineMeshNone;
        continue;
      }
      vertexIndex[pixel] = index;
      const vec2 p = pc.grid.xy + pc.grid.z * vec2(i, j);
      positions[3u * index] = p.x;
      positions[3u * index + 1u] = p.y;
      positions[3u * index + 2u] = depth[pixel];
      vec2 t = (p - pc.uvBox.xy) / pc.uvBox.zw;
      if (pc.flags.x != 0u)
        t.x = 1.0 - t.x;
      const vec2 uv = pc.uvRect.xy + t * (pc.uvRect.zw - pc.uvRect.xy);
      uvs[2u * index] = uv.x;
      uvs[2u * index + 1u] = uv.y;
      ++index;
    }
  } else if (kMode == kOutlineMeshTriangles) {
    if (j >= cellsY())
      return;
    uint at = rowCells[j] * 6u;
    const bool back = pc.flags.y != 0u;
    for (int i = 0; i < cellsX(); ++i) {
      if (keep[cellIndex(i, j)] == 0u)
        continue;
      uint v00 = vertexIndex[vertexId(i, j)], v10 = vertexIndex[vertexId(i + 1, j)];
      uint v01 = vertexIndex[vertexId(i, j + 1)], v11 = vertexIndex[vertexId(i + 1, j + 1)];
      if (back) {
        indices[at] = v00, indices[at + 1u] = v11, indices[at + 2u] = v10;
        indices[at + 3u] = v00, indices[at + 4u] = v01, indices[at + 5u] = v11;
      } else {
        indices[at] = v00, indices[at + 1u] = v10, indices[at + 2u] = v11;
        indices[at + 3u] = v00, indices[at + 4u] = v11, indices[at + 5u] = v01;
      }
      at += 6u;
    }
  }
}
