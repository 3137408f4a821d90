#include "implicit_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "parallel.h"

namespace gs {

namespace {

// The grid is processed in blocks of kBlock^3 nodes. A block owns its nodes, the three grid edges
// leaving each of them towards +x, +y and +z, and the cubes whose lowest corner is one of them.
constexpr int kBlock = 8;
constexpr int kBlockNodes = kBlock * kBlock * kBlock;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr uint32_t kExtraFlag = 0x80000000u; // marks a block-local loop-centre vertex
// Value of every sample in a block the field reports as outside.
constexpr float kOutsideValue = 1.0f;

// Cube corners are numbered by bits: 1 = +x, 2 = +y, 4 = +z. Face f = 2 * axis + side lists its
// corners counter-clockwise seen from outside the cube.
struct FaceTable {
  int corner[6][4];
};

constexpr FaceTable makeFaceTable() {
  FaceTable table{};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      int u = (axis + 1) % 3, v = (axis + 2) % 3;
      // (u, v, axis) is right-handed, so (0,0) (1,0) (1,1) (0,1) turns counter-clockwise about
      // +axis; the face at side 0 looks along -axis and takes the reverse order.
      const int forward[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      const int reverse[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
      for (int q = 0; q < 4; ++q) {
        const int* uv = side ? forward[q] : reverse[q];
        table.corner[2 * axis + side][q] = (side << axis) | (uv[0] << u) | (uv[1] << v);
      }
    }
  return table;
}

constexpr FaceTable kFaces = makeFaceTable();

// A cube edge as (lower corner, axis), packed as corner * 3 + axis (24 slots, 12 used).
constexpr int cubeEdge(int cornerA, int cornerB) {
  int bit = cornerA ^ cornerB;
  int axis = bit == 1 ? 0 : bit == 2 ? 1 : 2;
  return (cornerA & cornerB) * 3 + axis;
}

struct Block {
  glm::ivec3 firstNode{0};
  std::vector<uint32_t> parts;
  std::vector<float> values;        // kBlockNodes, local index x + kBlock * (y + kBlock * z)
  std::vector<uint32_t> edgeVertex; // 3 * kBlockNodes: vertex of each owned edge, or kNone
  std::vector<glm::vec3> edgePositions;
  std::vector<glm::vec3> extraPositions; // loop centres
  std::vector<uint32_t> triangles;       // vertex ids; kExtraFlag | i names extraPositions[i]
  uint32_t vertexBase = 0;
  uint32_t extraBase = 0;
  int uniformSign = 0; // +1 or -1 when every sample took the centre's value, else 0
  bool quiet = false;  // no owned edge or cube changes sign
};

class Mesher {
public:
  Mesher(const ImplicitField& field, const GridSpec& grid, const ImplicitMeshOptions& options)
      : field_(field), grid_(grid), options_(options) {
    blockDims_ = (grid.dims + glm::ivec3(kBlock - 1)) / kBlock;
    blockSlot_.assign(size_t(blockDims_.x) * blockDims_.y * blockDims_.z, -1);
  }

  TriangleMesh run();

private:
  size_t blockIndex(glm::ivec3 b) const {
    return size_t(b.x) + size_t(blockDims_.x) * (size_t(b.y) + size_t(blockDims_.y) * b.z);
  }
  static int localIndex(glm::ivec3 l) { return l.x + kBlock * (l.y + kBlock * l.z); }

  // Block slot and local index of grid node n (inside the grid); slot -1 for an outside block.
  std::pair<int, int> locate(glm::ivec3 n) const {
    glm::ivec3 b = n / kBlock;
    return {blockSlot_[blockIndex(b)], localIndex(n - b * kBlock)};
  }
  float value(glm::ivec3 n) const {
    auto [slot, local] = locate(n);
    return slot < 0 ? kOutsideValue : blocks_[size_t(slot)].values[size_t(local)];
  }
  // The sample at block-local position l of `block`, which may lie in a neighbouring block.
  float valueNear(const Block& block, glm::ivec3 l) const {
    if (l.x < kBlock && l.y < kBlock && l.z < kBlock)
      return block.values[size_t(localIndex(l))];
    return value(block.firstNode + l);
  }
  bool isQuiet(const Block& block) const;
  uint32_t edgeVertex(glm::ivec3 n, int axis) const {
    auto [slot, local] = locate(n);
    return slot < 0 ? kNone : blocks_[size_t(slot)].edgeVertex[size_t(3 * local + axis)];
  }
  bool onBorder(glm::ivec3 n) const {
    return n.x == 0 || n.y == 0 || n.z == 0 || n.x == grid_.dims.x - 1 || n.y == grid_.dims.y - 1 ||
           n.z == grid_.dims.z - 1;
  }

  glm::vec3 project(glm::vec3 start, const std::vector<uint32_t>& parts) const;
  void evaluateBlock(Block& block) const;
  uint32_t countCrossings(const Block& block) const;
  void placeVertices(Block& block, uint32_t count) const;
  void triangulateBlock(Block& block, const std::vector<glm::vec3>& positions) const;

  const ImplicitField& field_;
  GridSpec grid_;
  ImplicitMeshOptions options_;
  glm::ivec3 blockDims_{0};
  std::vector<int> blockSlot_;
  std::vector<Block> blocks_;
};

// Newton steps p -= f(p) grad f / |grad f|^2 with a forward-difference gradient (its error,
// a step of 2% of a voxel times the curvature, is far below the chord error of the facets). A
// step that would leave the voxel-sized ball around the start is refused, so thin places cannot
// pull a vertex across to another sheet.
glm::vec3 Mesher::project(glm::vec3 start, const std::vector<uint32_t>& parts) const {
  const float h = grid_.voxel * 0.02f;
  glm::vec3 p = start;
  for (int step = 0; step < options_.newtonSteps; ++step) {
    float f = field_.evaluate(p, parts);
    if (f == 0.0f)
      break;
    glm::vec3 g{field_.evaluate(p + glm::vec3(h, 0, 0), parts) - f,
                field_.evaluate(p + glm::vec3(0, h, 0), parts) - f,
                field_.evaluate(p + glm::vec3(0, 0, h), parts) - f};
    g /= h;
    float g2 = glm::dot(g, g);
    if (!(g2 > 1e-12f))
      break;
    glm::vec3 next = p - g * (f / g2);
    if (!(glm::distance(next, start) <= grid_.voxel))
      break;
    p = next;
  }
  return p;
}

void Mesher::evaluateBlock(Block& block) const {
  block.values.assign(kBlockNodes, kOutsideValue);
  if (options_.lipschitz > 0.0f) {
    // Every sample of the block and of the neighbours its cubes and Newton steps reach lies
    // within `radius` of the centre; if the surface is farther, they all share the centre's sign.
    glm::ivec3 last = glm::min(block.firstNode + kBlock - 1, grid_.dims - 1);
    glm::vec3 lo = grid_.position(block.firstNode.x, block.firstNode.y, block.firstNode.z);
    glm::vec3 hi = grid_.position(last.x, last.y, last.z);
    float radius = 0.5f * glm::distance(lo, hi) + 2.0f * grid_.voxel;
    float centre = field_.evaluate(0.5f * (lo + hi), block.parts);
    // An inside block on the grid's border is sampled anyway, as its border samples are outside.
    bool onGridBorder = block.firstNode.x == 0 || block.firstNode.y == 0 ||
                        block.firstNode.z == 0 || last.x == grid_.dims.x - 1 ||
                        last.y == grid_.dims.y - 1 || last.z == grid_.dims.z - 1;
    if (std::abs(centre) > options_.lipschitz * radius && !(centre < 0.0f && onGridBorder)) {
      block.values.assign(kBlockNodes, centre);
      block.uniformSign = centre < 0.0f ? -1 : 1;
      return;
    }
  }
  for (int z = 0; z < kBlock; ++z)
    for (int y = 0; y < kBlock; ++y)
      for (int x = 0; x < kBlock; ++x) {
        glm::ivec3 n = block.firstNode + glm::ivec3(x, y, z);
        if (n.x >= grid_.dims.x || n.y >= grid_.dims.y || n.z >= grid_.dims.z)
          continue;
        float v = field_.evaluate(grid_.position(n.x, n.y, n.z), block.parts);
        // Border samples are outside so that the surface closes; NaN counts as outside too.
        if (onBorder(n) || !(v == v))
          v = std::max(v == v ? v : 0.0f, 1e-6f);
        block.values[size_t(localIndex({x, y, z}))] = v;
      }
}

bool Mesher::isQuiet(const Block& block) const {
  if (block.uniformSign == 0)
    return false;
  glm::ivec3 b = block.firstNode / kBlock;
  for (int c = 1; c < 8; ++c) {
    glm::ivec3 nb = b + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    if (nb.x >= blockDims_.x || nb.y >= blockDims_.y || nb.z >= blockDims_.z)
      continue;
    int slot = blockSlot_[blockIndex(nb)];
    int sign = slot < 0 ? 1 : blocks_[size_t(slot)].uniformSign;
    if (sign != block.uniformSign)
      return false;
  }
  return true;
}

uint32_t Mesher::countCrossings(const Block& block) const {
  if (block.quiet)
    return 0;
  uint32_t count = 0;
  for (int z = 0; z < kBlock; ++z)
    for (int y = 0; y < kBlock; ++y)
      for (int x = 0; x < kBlock; ++x) {
        glm::ivec3 n = block.firstNode + glm::ivec3(x, y, z);
        if (n.x >= grid_.dims.x || n.y >= grid_.dims.y || n.z >= grid_.dims.z)
          continue;
        bool inside = block.values[size_t(localIndex({x, y, z}))] < 0.0f;
        for (int axis = 0; axis < 3; ++axis) {
          glm::ivec3 l{x, y, z};
          l[axis]++;
          if (n[axis] + 1 < grid_.dims[axis] && (valueNear(block, l) < 0.0f) != inside)
            count++;
        }
      }
  return count;
}

void Mesher::placeVertices(Block& block, uint32_t count) const {
  block.edgePositions.clear();
  if (count == 0)
    return;
  block.edgeVertex.assign(3 * kBlockNodes, kNone);
  block.edgePositions.reserve(count);
  for (int z = 0; z < kBlock; ++z)
    for (int y = 0; y < kBlock; ++y)
      for (int x = 0; x < kBlock; ++x) {
        glm::ivec3 n = block.firstNode + glm::ivec3(x, y, z);
        if (n.x >= grid_.dims.x || n.y >= grid_.dims.y || n.z >= grid_.dims.z)
          continue;
        int local = localIndex({x, y, z});
        float a = block.values[size_t(local)];
        for (int axis = 0; axis < 3; ++axis) {
          glm::ivec3 m = n, l{x, y, z};
          m[axis]++;
          l[axis]++;
          if (m[axis] >= grid_.dims[axis])
            continue;
          float b = valueNear(block, l);
          if ((a < 0.0f) == (b < 0.0f))
            continue;
          // Keep off the nodes so that a sample lying on the surface cannot put the vertices of
          // several edges at one point.
          float t = std::clamp(a / (a - b), 0.01f, 0.99f);
          glm::vec3 pa = grid_.position(n.x, n.y, n.z), pb = grid_.position(m.x, m.y, m.z);
          block.edgeVertex[size_t(3 * local + axis)] =
              block.vertexBase + uint32_t(block.edgePositions.size());
          block.edgePositions.push_back(project(pa + (pb - pa) * t, block.parts));
        }
      }
}

void Mesher::triangulateBlock(Block& block, const std::vector<glm::vec3>& positions) const {
  block.triangles.clear();
  block.extraPositions.clear();
  if (block.quiet)
    return;
  auto position = [&](uint32_t id) {
    return (id & kExtraFlag) ? block.extraPositions[id & ~kExtraFlag] : positions[id];
  };
  for (int z = 0; z < kBlock; ++z)
    for (int y = 0; y < kBlock; ++y)
      for (int x = 0; x < kBlock; ++x) {
        glm::ivec3 base = block.firstNode + glm::ivec3(x, y, z);
        if (base.x >= grid_.dims.x - 1 || base.y >= grid_.dims.y - 1 || base.z >= grid_.dims.z - 1)
          continue;
        float v[8];
        int insideMask = 0;
        for (int c = 0; c < 8; ++c) {
          v[c] = valueNear(block, glm::ivec3(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1)));
          insideMask |= (v[c] < 0.0f) << c;
        }
        if (insideMask == 0 || insideMask == 255)
          continue;
        auto inside = [&](int c) { return (insideMask >> c) & 1; };

        // Pair the crossings of each face into segments entry -> exit (walking the face
        // counter-clockwise from outside, an entry goes from an outside to an inside corner).
        std::array<int, 24> next;
        next.fill(-1);
        uint32_t ambiguousFaces[6];
        int ambiguousCount = 0;
        for (const auto& q : kFaces.corner) {
          int crossings = 0;
          for (int i = 0; i < 4; ++i)
            crossings += inside(q[i]) != inside(q[(i + 1) % 4]);
          if (crossings == 2) {
            int entry = -1, exit = -1;
            for (int i = 0; i < 4; ++i) {
              int a = q[i], b = q[(i + 1) % 4];
              if (inside(a) != inside(b))
                (inside(a) ? exit : entry) = cubeEdge(a, b);
            }
            next[size_t(entry)] = exit;
          } else if (crossings == 4) {
            int r = inside(q[0]) ? 0 : 1; // start the walk at an inside corner
            int c0 = q[r], c1 = q[(r + 1) % 4], c2 = q[(r + 2) % 4], c3 = q[(r + 3) % 4];
            int e1 = cubeEdge(c0, c1), e2 = cubeEdge(c1, c2), e3 = cubeEdge(c2, c3),
                e4 = cubeEdge(c3, c0);
            // The bilinear interpolant's saddle is inside exactly when v0 v2 > v1 v3 (the
            // denominator v0 + v2 - v1 - v3 is negative here). The products are symmetric, so the
            // neighbouring cube decides this face the same way.
            bool connected = v[c0] * v[c2] > v[c1] * v[c3];
            if (connected) {
              next[size_t(e2)] = e1;
              next[size_t(e4)] = e3;
            } else {
              next[size_t(e4)] = e1;
              next[size_t(e2)] = e3;
            }
            ambiguousFaces[ambiguousCount++] = 1u << e1 | 1u << e2 | 1u << e3 | 1u << e4;
          }
        }
        // Two vertices on one ambiguous face must not be joined by a diagonal: the cube across
        // that face might draw the same diagonal, and the edge would have four triangles.
        auto risky = [&](int a, int b) {
          uint32_t pair = 1u << a | 1u << b;
          for (int f = 0; f < ambiguousCount; ++f)
            if ((ambiguousFaces[f] & pair) == pair)
              return true;
          return false;
        };

        std::array<bool, 24> visited{};
        for (int startEdge = 0; startEdge < 24; ++startEdge) {
          if (next[size_t(startEdge)] < 0 || visited[size_t(startEdge)])
            continue;
          int loop[12], loopEdges[12], n = 0;
          for (int e = startEdge; !visited[size_t(e)]; e = next[size_t(e)]) {
            visited[size_t(e)] = true;
            glm::ivec3 node =
                base + glm::ivec3((e / 3) & 1, ((e / 3) >> 1) & 1, ((e / 3) >> 2) & 1);
            loopEdges[n] = e;
            loop[n++] = int(edgeVertex(node, e % 3));
          }
          auto id = [&](int i) { return uint32_t(loop[i % n]); };
          if (n == 3) {
            block.triangles.insert(block.triangles.end(), {id(0), id(1), id(2)});
            continue;
          }
          // Fan from the apex with the shortest diagonals among those that are safe.
          int bestApex = -1;
          float bestLength = std::numeric_limits<float>::max();
          for (int s = 0; s < n; ++s) {
            float length = 0.0f;
            bool safe = true;
            for (int k = 2; k <= n - 2 && safe; ++k) {
              safe = !risky(loopEdges[s], loopEdges[(s + k) % n]);
              length += glm::distance(position(id(s)), position(id(s + k)));
            }
            if (safe && length < bestLength) {
              bestLength = length;
              bestApex = s;
            }
          }
          if (bestApex >= 0) {
            for (int k = 1; k + 1 < n; ++k)
              block.triangles.insert(block.triangles.end(),
                                     {id(bestApex), id(bestApex + k), id(bestApex + k + 1)});
            continue;
          }
          glm::vec3 centre{0.0f};
          for (int i = 0; i < n; ++i)
            centre += position(id(i));
          uint32_t c = kExtraFlag | uint32_t(block.extraPositions.size());
          block.extraPositions.push_back(project(centre / float(n), block.parts));
          for (int i = 0; i < n; ++i)
            block.triangles.insert(block.triangles.end(), {c, id(i), id(i + 1)});
        }
      }
}

TriangleMesh Mesher::run() {
  const unsigned threads = options_.threads;
  // 1. Ask the field which blocks can hold the surface. The box covers the block's nodes, the
  //    neighbours its cubes reach and the voxel a Newton step may move a vertex.
  std::vector<std::vector<uint32_t>> parts(blockSlot_.size());
  std::vector<char> active(blockSlot_.size(), 0);
  parallelFor(blockSlot_.size(), 16, threads, [&](size_t index) {
    glm::ivec3 b(int(index % size_t(blockDims_.x)),
                 int(index / size_t(blockDims_.x) % size_t(blockDims_.y)),
                 int(index / (size_t(blockDims_.x) * size_t(blockDims_.y))));
    glm::ivec3 first = b * kBlock, last = glm::min(first + kBlock - 1, grid_.dims - 1);
    Bounds box;
    box.extend(grid_.position(first.x, first.y, first.z) - 2.0f * grid_.voxel);
    box.extend(grid_.position(last.x, last.y, last.z) + 2.0f * grid_.voxel);
    active[index] = field_.gatherParts(box, parts[index]) ? 1 : 0;
  });
  for (size_t index = 0; index < blockSlot_.size(); ++index) {
    if (!active[index])
      continue;
    blockSlot_[index] = int(blocks_.size());
    Block block;
    block.firstNode = glm::ivec3(int(index % size_t(blockDims_.x)),
                                 int(index / size_t(blockDims_.x) % size_t(blockDims_.y)),
                                 int(index / (size_t(blockDims_.x) * size_t(blockDims_.y)))) *
                      kBlock;
    block.parts = std::move(parts[index]);
    blocks_.push_back(std::move(block));
  }

  // 2. Sample, 3. count sign changes and number the vertices, 4. place them.
  parallelFor(blocks_.size(), 1, threads, [&](size_t i) { evaluateBlock(blocks_[i]); });
  for (Block& block : blocks_)
    block.quiet = isQuiet(block);
  std::vector<uint32_t> counts(blocks_.size());
  parallelFor(blocks_.size(), 1, threads,
              [&](size_t i) { counts[i] = countCrossings(blocks_[i]); });
  uint32_t vertexCount = 0;
  for (size_t i = 0; i < blocks_.size(); ++i) {
    blocks_[i].vertexBase = vertexCount;
    vertexCount += counts[i];
  }
  parallelFor(blocks_.size(), 1, threads, [&](size_t i) { placeVertices(blocks_[i], counts[i]); });
  std::vector<glm::vec3> positions(vertexCount);
  for (const Block& block : blocks_)
    std::copy(block.edgePositions.begin(), block.edgePositions.end(),
              positions.begin() + block.vertexBase);

  // 5. Polygonise the cubes, 6. gather everything in block order.
  parallelFor(blocks_.size(), 1, threads,
              [&](size_t i) { triangulateBlock(blocks_[i], positions); });
  TriangleMesh mesh;
  size_t indexCount = 0;
  uint32_t extraBase = vertexCount;
  for (Block& block : blocks_) {
    block.extraBase = extraBase;
    extraBase += uint32_t(block.extraPositions.size());
    indexCount += block.triangles.size();
  }
  mesh.positions = std::move(positions);
  mesh.positions.reserve(extraBase);
  mesh.indices.reserve(indexCount);
  for (const Block& block : blocks_) {
    mesh.positions.insert(mesh.positions.end(), block.extraPositions.begin(),
                          block.extraPositions.end());
    for (uint32_t id : block.triangles)
      mesh.indices.push_back((id & kExtraFlag) ? block.extraBase + (id & ~kExtraFlag) : id);
  }
  return mesh;
}

} // namespace

TriangleMesh meshImplicit(const ImplicitField& field, const GridSpec& grid,
                          const ImplicitMeshOptions& options) {
  if (grid.dims.x < 2 || grid.dims.y < 2 || grid.dims.z < 2 || !(grid.voxel > 0.0f))
    return {};
  return Mesher(field, grid, options).run();
}

} // namespace gs
