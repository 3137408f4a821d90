#pragma once
// The marching-cubes case table (after Lorensen & Cline 1987), generated at compile time from one
// rule instead of typed in, so that the CPU mesher and the GPU shader (which receives these very
// bytes in a storage buffer) cannot disagree.
//
// Cube corners are numbered by bits: bit 0 = +x, bit 1 = +y, bit 2 = +z, so corner c sits at
// offset (c & 1, (c >> 1) & 1, (c >> 2) & 1) from the cube's lowest node. A case is the 8-bit mask
// of the corners whose sample lies below the iso value. The 12 cube edges are numbered by axis:
// edge e runs along axis e / 4 from corner kEdgeLowerCorner[e] to that corner plus the axis bit.
//
// The rule. Each face is walked counter-clockwise seen from outside the cube; where the walk
// passes from an above corner to a below one it enters the below region, and it leaves it at the
// next crossing from below to above. Each entry is joined to that next exit by a segment. On an
// ambiguous face (the two below corners diagonal) this keeps the below corners apart and the
// above region connected, and the choice depends only on the face's four signs, so the two cubes
// sharing a face always draw the same segments: meshes from this table are watertight, every
// interior edge used by exactly two triangles with opposite windings. Every cube edge that
// changes sign is an entry on one of its two faces and an exit on the other, so the segments
// chain into closed loops, each triangulated without diagonals lying in a face (see
// triangulateLoop). Segments run so that triangles wind counter-clockwise seen from the above side.
#include <array>
#include <cstdint>

namespace gs::mc {

constexpr int kCorners = 8;
constexpr int kEdges = 12;
constexpr int kCases = 256;

constexpr std::array<uint8_t, kEdges> kEdgeLowerCorner = {0, 2, 4, 6, 0, 1, 4, 5, 0, 1, 2, 3};
constexpr int edgeAxis(int edge) {
  return edge / 4;
}

// The edge between corners a and b, which differ in exactly one bit.
constexpr int edgeBetween(int a, int b) {
  int lower = a < b ? a : b;
  int axis = (a ^ b) == 1 ? 0 : (a ^ b) == 2 ? 1 : 2;
  if (axis == 0)
    return lower >> 1;
  if (axis == 1)
    return 4 + ((lower & 1) | ((lower >> 2) << 1));
  return 8 + lower;
}

// Room for the worst loop structure (12 crossings in one loop make 10 triangles); the cases this
// rule produces use at most kMaxTriangles, checked below.
constexpr int kCapacity = 10;

struct CaseTable {
  std::array<uint8_t, kCases> triangleCount{};
  std::array<uint16_t, kCases> edgeMask{};                           // bit e: edge e crosses
  std::array<std::array<int8_t, 3 * kCapacity>, kCases> triangles{}; // edge triples, -1 padded
  bool complete = true; // false when some loop had no valid triangulation
};

// The two faces an edge lies on, as 2 * axis + side.
constexpr void edgeFaces(int edge, int faces[2]) {
  int axis = edgeAxis(edge), corner = kEdgeLowerCorner[edge], n = 0;
  for (int other = 0; other < 3; ++other)
    if (other != axis)
      faces[n++] = 2 * other + ((corner >> other) & 1);
}

constexpr bool shareFace(int a, int b) {
  int fa[2] = {}, fb[2] = {};
  edgeFaces(a, fa);
  edgeFaces(b, fb);
  return fa[0] == fb[0] || fa[0] == fb[1] || fa[1] == fb[0] || fa[1] == fb[1];
}

// Triangulates the loop (a polygon of cube edges) so that no diagonal joins two edges of one cube
// face: such a diagonal would lie in the face, where the neighbouring cube may draw it too, and
// the mesh would stop being manifold there. Among the valid triangulations the one found first by
// splitting at the lowest vertex is taken, so the table is deterministic. Appends the triangles to
// `out` after `count` of them and returns the new count, or -1 when no valid triangulation exists.
template <size_t N>
constexpr int triangulateLoop(const std::array<int, kEdges>& loop, int n,
                              std::array<int8_t, N>& out, int count) {
  auto chordOk = [&](int i, int j) {
    return j - i == 1 || (i == 0 && j == n - 1) || !shareFace(loop[i], loop[j]);
  };
  // can[i][j]: the sub-polygon i, i+1, ..., j (closed by chord i-j) has a valid triangulation.
  bool can[kEdges][kEdges] = {};
  int split[kEdges][kEdges] = {};
  for (int gap = 1; gap < n; ++gap)
    for (int i = 0; i + gap < n; ++i) {
      int j = i + gap;
      if (gap == 1) {
        can[i][j] = true;
        continue;
      }
      for (int k = i + 1; k < j && !can[i][j]; ++k)
        if (chordOk(i, k) && chordOk(k, j) && can[i][k] && can[k][j]) {
          can[i][j] = true;
          split[i][j] = k;
        }
    }
  if (!can[0][n - 1])
    return -1;
  int stack[2 * kEdges][2] = {};
  int top = 0;
  stack[top][0] = 0;
  stack[top][1] = n - 1;
  ++top;
  while (top > 0) {
    --top;
    int i = stack[top][0], j = stack[top][1];
    if (j - i < 2)
      continue;
    int k = split[i][j];
    out[3 * count + 0] = int8_t(loop[i]);
    out[3 * count + 1] = int8_t(loop[k]);
    out[3 * count + 2] = int8_t(loop[j]);
    ++count;
    stack[top][0] = k;
    stack[top][1] = j;
    ++top;
    stack[top][0] = i;
    stack[top][1] = k;
    ++top;
  }
  return count;
}

constexpr CaseTable makeCaseTable() {
  CaseTable table{};
  for (int c = 0; c < kCases; ++c) {
    std::array<int, kEdges> next{};
    for (int& n : next)
      n = -1;
    for (int axis = 0; axis < 3; ++axis) {
      int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        // Counter-clockwise seen from outside: (u, v) = (0,0), (1,0), (1,1), (0,1) around +axis
        // because u x v = axis; reversed around -axis.
        constexpr int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        std::array<int, 4> corner{};
        for (int q = 0; q < 4; ++q) {
          int slot = side ? q : (4 - q) % 4;
          corner[q] = (side << axis) | (uv[slot][0] << u) | (uv[slot][1] << v);
        }
        std::array<int, 4> edge{}, kind{}; // kind: +1 entry into below, -1 exit, 0 none
        for (int q = 0; q < 4; ++q) {
          int a = corner[q], b = corner[(q + 1) % 4];
          bool belowA = (c >> a) & 1, belowB = (c >> b) & 1;
          edge[q] = edgeBetween(a, b);
          kind[q] = belowA == belowB ? 0 : belowB ? 1 : -1;
        }
        for (int q = 0; q < 4; ++q) {
          if (kind[q] != 1)
            continue;
          for (int step = 1; step < 4; ++step) {
            int r = (q + step) % 4;
            if (kind[r] == -1) {
              next[edge[q]] = edge[r];
              break;
            }
          }
        }
      }
    }
    int count = 0;
    std::array<bool, kEdges> visited{};
    for (int start = 0; start < kEdges; ++start) {
      if (next[start] < 0 || visited[start])
        continue;
      std::array<int, kEdges> loop{};
      int length = 0;
      for (int e = start; !visited[e]; e = next[e]) {
        visited[e] = true;
        loop[length++] = e;
      }
      count = triangulateLoop(loop, length, table.triangles[c], count);
      if (count < 0) {
        table.complete = false;
        return table;
      }
    }
    for (int s = 3 * count; s < 3 * kCapacity; ++s)
      table.triangles[c][s] = -1;
    table.triangleCount[c] = uint8_t(count);
    for (int e = 0; e < kEdges; ++e)
      if (next[e] >= 0)
        table.edgeMask[c] = uint16_t(table.edgeMask[c] | (1u << e));
  }
  return table;
}

inline constexpr CaseTable kCaseTable = makeCaseTable();
static_assert(kCaseTable.complete, "a case's loop has no triangulation free of in-face diagonals");

constexpr int maxTriangles() {
  int most = 0;
  for (int c = 0; c < kCases; ++c)
    most = kCaseTable.triangleCount[c] > most ? kCaseTable.triangleCount[c] : most;
  return most;
}
// The most triangles one cube makes; the GPU stores each case in 16 bytes (15 edges + count).
constexpr int kMaxTriangles = maxTriangles();
static_assert(kMaxTriangles <= 5, "a case needs more than the 15 edge slots the GPU layout has");

} // namespace gs::mc
