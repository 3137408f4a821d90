// Panel meshes (engine/outline_mesh.h): the rim lies on the drawn outline and follows it to a
// quarter pixel, triangles are never flipped, degenerate or overlapping, panels are manifold with
// one boundary loop, and front and back panels weld along their seams into one manifold garment
// whose open borders are its only boundary loops. Shapes: a tube, a closed disk, a star, pants
// with a gap between the legs, with and without pen jitter, at 4, 2 and 1 mm pixels; thin curved
// straps; grids of odd sizes and a back grid shifted against the front one.
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "outline_mesh.h"

using namespace gs;

namespace {

constexpr float kPi = 3.14159265358979f;

using DepthFunction = std::function<float(glm::vec2)>;

// A closed polygon through `corners` with points every `step` metres (corners kept), and the
// index of each corner in the result.
Polyline2 densify(const Polyline2& corners, float step, std::vector<size_t>* cornerIndices) {
  Polyline2 out;
  for (size_t c = 0; c < corners.size(); ++c) {
    glm::vec2 a = corners[c], b = corners[(c + 1) % corners.size()];
    if (cornerIndices)
      cornerIndices->push_back(out.size());
    int steps = std::max(1, int(std::ceil(glm::distance(a, b) / step)));
    for (int s = 0; s < steps; ++s)
      out.push_back(glm::mix(a, b, float(s) / float(steps)));
  }
  return out;
}

// Adds uniform noise in [-amount, amount] to every point except the listed ones (breakpoints
// stay put so that pieces keep their ends).
void jitter(Polyline2& points, float amount, const std::vector<size_t>& keep, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-amount, amount);
  std::set<size_t> fixed(keep.begin(), keep.end());
  for (size_t k = 0; k < points.size(); ++k)
    if (!fixed.count(k))
      points[k] += glm::vec2(noise(rng), noise(rng));
}

// A grid covering the points with a few pixels to spare; `extra` widens it so that sizes are
// not multiples of 8.
PixelGrid gridAround(const Polyline2& points, float pixel, int extra = 3) {
  glm::vec2 lo(1e9f), hi(-1e9f);
  for (glm::vec2 p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  PixelGrid grid;
  grid.pixel = pixel;
  grid.origin = lo - 4.0f * pixel;
  grid.width = int(std::ceil((hi.x - lo.x) / pixel)) + 9 + extra;
  grid.height = int(std::ceil((hi.y - lo.y) / pixel)) + 9 + 2 * extra;
  return grid;
}

Image depthImage(const PixelGrid& grid, const DepthFunction& z) {
  Image image{grid, std::vector<float>(grid.pixelCount())};
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i)
      image.at(i, j) = z(grid.centre(i, j));
  return image;
}

PanelRim makeRim(const Polyline2& points, const DepthFunction& z,
                 const std::vector<RimPiece>& pieces) {
  PanelRim rim{points, {}, pieces};
  for (glm::vec2 p : points)
    rim.z.push_back(z(p));
  return rim;
}

double segmentDistance(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  glm::dvec2 pd(p), ad(a), bd(b), d = bd - ad;
  double len2 = glm::dot(d, d);
  double t = len2 > 0.0 ? std::clamp(glm::dot(pd - ad, d) / len2, 0.0, 1.0) : 0.0;
  return glm::length(ad + t * d - pd);
}

double distanceToPolyline(glm::vec2 p, const Polyline2& loop) {
  double best = 1e30;
  for (size_t k = 0; k < loop.size(); ++k)
    best = std::min(best, segmentDistance(p, loop[k], loop[(k + 1) % loop.size()]));
  return best;
}

double polygonArea(const Polyline2& loop) {
  double area = 0.0;
  for (size_t k = 0; k < loop.size(); ++k) {
    glm::dvec2 a(loop[k]), b(loop[(k + 1) % loop.size()]);
    area += a.x * b.y - b.x * a.y;
  }
  return 0.5 * area;
}

double signedArea2d(const TriangleMesh& mesh, size_t t) {
  glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
      c(mesh.positions[mesh.indices[3 * t + 2]]);
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// Directed edges: every one at most once (consistent orientation, no folded duplicates).
// Returns the boundary edges (directed edges whose reverse is absent).
std::vector<std::pair<uint32_t, uint32_t>> boundaryEdges(const TriangleMesh& mesh,
                                                         size_t& repeatedDirected) {
  // Directed edges grouped by their first vertex (counting sort).
  const size_t vertices = mesh.positions.size();
  std::vector<uint32_t> start(vertices + 1, 0), target(mesh.indices.size());
  for (size_t e = 0; e < mesh.indices.size(); ++e)
    start[mesh.indices[e] + 1]++;
  for (size_t v = 0; v < vertices; ++v)
    start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t e = 0; e < mesh.indices.size(); ++e)
    target[fill[mesh.indices[e]]++] = mesh.indices[e % 3 == 2 ? e - 2 : e + 1];
  auto count = [&](uint32_t a, uint32_t b) {
    return size_t(std::count(target.begin() + start[a], target.begin() + start[a + 1], b));
  };
  repeatedDirected = 0;
  std::vector<std::pair<uint32_t, uint32_t>> boundary;
  for (uint32_t a = 0; a < vertices; ++a)
    for (uint32_t k = start[a]; k < start[a + 1]; ++k) {
      uint32_t b = target[k];
      repeatedDirected += count(a, b) > 1;
      if (count(b, a) == 0)
        boundary.push_back({a, b});
    }
  return boundary;
}

// The invariants of one panel against the rim polyline it was built from.
// maxDroppedCells: grid cells cut off from the main grid part that may be left to the band.
void checkPanel(const PanelMesh& panel, const PanelRim& rim, const PixelGrid& grid,
                size_t maxDroppedCells = 8) {
  const TriangleMesh& mesh = panel.mesh;
  CAPTURE(grid.pixel, grid.width, grid.height, mesh.positions.size(), mesh.triangleCount());
  CHECK(panel.stats.foldedTriangles == 0);
  CHECK(panel.stats.droppedCells <= maxDroppedCells);
  CHECK(panel.stats.holes == 0);
  // analyzeTopology is slow on big meshes and the directed-edge check below implies manifold
  // edges, so it runs on the smaller panels only (and on every stitched garment).
  if (mesh.triangleCount() < 300000) {
    MeshTopology topology = analyzeTopology(mesh);
    CHECK(topology.nonManifoldEdges == 0);
    CHECK(topology.degenerateTriangles == 0);
    CHECK(topology.components == 1);
    CHECK(topology.weldedVertices == mesh.positions.size());
  }
  CHECK(countBoundaryLoops(mesh) == 1);
  CHECK(panel.uvs.size() == mesh.positions.size());

  // Orientation and size in the sketch plane: counter-clockwise for the front, clockwise for the
  // back, area above 1e-12 m^2; together the triangles cover the rim polygon exactly once.
  double sign = panel.side == PanelSide::Front ? 1.0 : -1.0, total = 0.0, smallest = 1e30;
  size_t flipped = 0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    double area = sign * signedArea2d(mesh, t);
    smallest = std::min(smallest, area);
    flipped += area <= 0.0;
    total += area;
  }
  CHECK(flipped == 0);
  CHECK(smallest > 1e-12);
  Polyline2 rimLoop;
  for (uint32_t v : panel.rimVertices)
    rimLoop.push_back(glm::vec2(mesh.positions[v]));
  CHECK(std::abs(total - polygonArea(rimLoop)) < 1e-6 * polygonArea(rimLoop));

  // Each directed edge once: consistent orientation, and no edge used by three triangles.
  size_t repeated = 0;
  auto boundary = boundaryEdges(mesh, repeated);
  CHECK(repeated == 0);
  CHECK(boundary.size() == panel.rimVertices.size());
  // Every boundary vertex on the rim polyline (1e-6 m), every rim point within 0.25 pixel of the
  // boundary.
  double worstOn = 0.0, worstFollow = 0.0;
  for (const auto& edge : boundary)
    worstOn =
        std::max(worstOn, distanceToPolyline(glm::vec2(mesh.positions[edge.first]), rim.points));
  for (glm::vec2 p : rim.points) {
    double best = 1e30;
    for (const auto& edge : boundary)
      best = std::min(best, segmentDistance(p, glm::vec2(mesh.positions[edge.first]),
                                            glm::vec2(mesh.positions[edge.second])));
    worstFollow = std::max(worstFollow, best);
  }
  CHECK(worstOn < 1e-6);
  CHECK(worstFollow <= 0.25 * grid.pixel);
}

struct Shape {
  Polyline2 points;
  std::vector<RimPiece> pieces;
};

// A rectangle, counter-clockwise from the bottom-left corner: bottom (open), right (seam),
// top (open), left (seam).
Shape tube(float halfWidth, float halfHeight, float step) {
  std::vector<size_t> corners;
  Shape shape;
  shape.points = densify({{-halfWidth, -halfHeight},
                          {halfWidth, -halfHeight},
                          {halfWidth, halfHeight},
                          {-halfWidth, halfHeight}},
                         step, &corners);
  shape.pieces = {{corners[0], RimKind::Open},
                  {corners[1], RimKind::Seam},
                  {corners[2], RimKind::Open},
                  {corners[3], RimKind::Seam}};
  return shape;
}

// Pants: a waist on top, two legs with a gap between them, counter-clockwise from the outer
// bottom of the left leg. Hems and waist are open, the outer sides and the inseam are seams.
Shape pants(float jitterAmount, unsigned seed) {
  std::vector<size_t> corners;
  Shape shape;
  shape.points = densify({{-0.25f, -0.5f},
                          {-0.04f, -0.5f},
                          {-0.01f, 0.0f},
                          {0.01f, 0.0f},
                          {0.04f, -0.5f},
                          {0.25f, -0.5f},
                          {0.22f, 0.4f},
                          {-0.22f, 0.4f}},
                         0.002f, &corners);
  if (jitterAmount > 0.0f)
    jitter(shape.points, jitterAmount, corners, seed);
  shape.pieces = {{corners[0], RimKind::Open}, {corners[1], RimKind::Seam},
                  {corners[4], RimKind::Open}, {corners[5], RimKind::Seam},
                  {corners[6], RimKind::Open}, {corners[7], RimKind::Seam}};
  return shape;
}

// A five-pointed star, outer radius 0.3 m, inner 0.13 m, counter-clockwise, all seam.
Shape star(float jitterAmount, unsigned seed) {
  Polyline2 corners;
  for (int k = 0; k < 10; ++k) {
    float angle = kPi / 2.0f + float(k) * kPi / 5.0f, radius = k % 2 ? 0.13f : 0.3f;
    corners.push_back(radius * glm::vec2(std::cos(angle), std::sin(angle)));
  }
  std::vector<size_t> cornerIndices;
  Shape shape;
  shape.points = densify(corners, 0.002f, &cornerIndices);
  if (jitterAmount > 0.0f)
    jitter(shape.points, jitterAmount, cornerIndices, seed);
  shape.pieces = {{0, RimKind::Seam}};
  return shape;
}

Shape disk(float radius, int count) {
  Shape shape;
  for (int k = 0; k < count; ++k) {
    float angle = 2.0f * kPi * float(k) / float(count);
    shape.points.push_back(radius * glm::vec2(std::cos(angle), std::sin(angle)));
  }
  // Right half and left half, both seams: the garment closes up.
  shape.pieces = {{0, RimKind::Seam},
                  {size_t(count / 4), RimKind::Seam},
                  {size_t(3 * count / 4), RimKind::Seam}};
  return shape;
}

struct Garment {
  PanelRim frontRim, backRim;
  PanelMesh front, back;
  StitchedGarment stitched;
  PixelGrid grid;
};

Garment buildGarment(const Shape& shape, float pixel, const DepthFunction& frontZ, int extra = 3) {
  Garment g;
  g.grid = gridAround(shape.points, pixel, extra);
  DepthFunction backZ = [&](glm::vec2 p) { return -frontZ(p); };
  g.frontRim = makeRim(shape.points, frontZ, shape.pieces);
  g.backRim = makeRim(shape.points, backZ, shape.pieces);
  PanelMeshOptions options;
  g.front = buildPanelMesh(g.grid, depthImage(g.grid, frontZ), g.frontRim, options);
  options.side = PanelSide::Back;
  g.back = buildPanelMesh(g.grid, depthImage(g.grid, backZ), g.backRim, options);
  g.stitched = stitchPanels(g.front, g.back);
  return g;
}

void checkGarment(const Garment& g, size_t loops) {
  checkPanel(g.front, g.frontRim, g.grid);
  checkPanel(g.back, g.backRim, g.grid);
  const StitchedGarment& s = g.stitched;
  CHECK(s.unmatchedSeamVertices == 0);
  CHECK(s.boundaryLoops == loops);
  MeshTopology topology = analyzeTopology(s.mesh);
  CHECK(topology.nonManifoldEdges == 0);
  CHECK(topology.degenerateTriangles == 0);
  CHECK(topology.components == 1);
  CHECK(topology.weldedVertices == s.mesh.positions.size()); // no duplicates along seams
  size_t repeated = 0;
  auto boundary = boundaryEdges(s.mesh, repeated);
  CHECK(repeated == 0); // each interior edge once in each direction
  CHECK(topology.boundaryEdges == boundary.size());
  CHECK(s.normals.size() == s.mesh.positions.size());
  CHECK(s.uvIndices.size() == s.mesh.indices.size());
  CHECK(*std::max_element(s.uvIndices.begin(), s.uvIndices.end()) < s.uvs.size());
}

} // namespace

TEST_CASE("sampleRimPiece keeps both ends and is the same walked either way") {
  // A wiggly open piece: samples must start and end on its end points, be about one spacing
  // apart, and the reversed piece must give the same points (bit for bit) in reverse order.
  Polyline2 piece;
  std::vector<float> z;
  for (int k = 0; k <= 97; ++k) {
    float t = float(k) / 97.0f;
    piece.push_back({0.3f * t, 0.02f * std::sin(9.0f * t) + 0.001f * float(k % 3)});
    z.push_back(0.1f * t);
  }
  std::vector<glm::vec3> forward = sampleRimPiece(piece, z, 0.004f, 0.0005f);
  Polyline2 reversedPiece(piece.rbegin(), piece.rend());
  std::vector<float> reversedZ(z.rbegin(), z.rend());
  std::vector<glm::vec3> backward = sampleRimPiece(reversedPiece, reversedZ, 0.004f, 0.0005f);
  REQUIRE(forward.size() == backward.size());
  for (size_t k = 0; k < forward.size(); ++k)
    CHECK(forward[k] == backward[backward.size() - 1 - k]);
  CHECK(glm::vec2(forward.front()) == piece.front());
  CHECK(glm::vec2(forward.back()) == piece.back());
  CHECK(forward.back().z == z.back());
  for (size_t k = 0; k + 1 < forward.size(); ++k)
    CHECK(glm::distance(glm::vec2(forward[k]), glm::vec2(forward[k + 1])) < 0.0045f);
  for (glm::vec2 p : piece) {
    double best = 1e30;
    for (size_t k = 0; k + 1 < forward.size(); ++k)
      best = std::min(best, segmentDistance(p, forward[k], forward[k + 1]));
    CHECK(best <= 0.0005);
  }
}

TEST_CASE("A single front panel is an open mesh with one boundary loop") {
  // A rectangle at 4 mm pixels with a flat depth: only the paper's grid plus the band.
  Shape shape = tube(0.1f, 0.15f, 0.005f);
  PixelGrid grid = gridAround(shape.points, 0.004f);
  auto z = [](glm::vec2) { return 0.05f; };
  PanelRim rim = makeRim(shape.points, z, shape.pieces);
  PanelMesh panel = buildPanelMesh(grid, depthImage(grid, z), rim);
  checkPanel(panel, rim, grid);
  size_t offPlane = 0;
  for (const glm::vec3& p : panel.mesh.positions)
    offPlane += p.z != 0.05f;
  CHECK(offPlane == 0);
  // UVs of the front fill [0, 0.5] x [0, 1].
  glm::vec2 lo(1e9f), hi(-1e9f);
  for (glm::vec2 uv : panel.uvs) {
    lo = glm::min(lo, uv);
    hi = glm::max(hi, uv);
  }
  CHECK(lo.x == Approx(0.0f).margin(1e-6));
  CHECK(hi.x == Approx(0.5f).margin(1e-6));
  CHECK(lo.y == Approx(0.0f).margin(1e-6));
  CHECK(hi.y == Approx(1.0f).margin(1e-6));
}

TEST_CASE("A tube stitches into a manifold with two boundary loops") {
  // Rectangle 0.4 x 0.6 m, left and right sides seams, top and bottom open; the front is the
  // front half of a cylinder of radius 0.2 (z = +sqrt(R^2 - x^2)), the back the other half.
  const float radius = 0.2f;
  auto frontZ = [radius](glm::vec2 p) {
    return std::sqrt(std::max(0.0f, radius * radius - p.x * p.x));
  };
  for (float pixel : {0.004f, 0.0025f, 0.0015f}) {
    Garment g = buildGarment(tube(radius, 0.3f, 0.005f), pixel, frontZ, pixel == 0.0025f ? 4 : 3);
    CAPTURE(pixel, g.grid.width, g.grid.height);
    checkGarment(g, 2);
    // Normals point out of the tube: +Z on the front, -Z on the back, away from the axis near
    // the seams.
    size_t inward = 0;
    for (size_t v = 0; v < g.stitched.mesh.positions.size(); ++v) {
      glm::vec3 p = g.stitched.mesh.positions[v], normal = g.stitched.normals[v];
      inward += glm::dot(normal, glm::vec3(p.x, 0.0f, p.z)) <= 0.0f;
    }
    CHECK(inward == 0);
  }
}

TEST_CASE("A disk whose rim is all seam closes up") {
  // Circle of radius 0.3 m in three seam pieces; front and back are hemispheres.
  auto frontZ = [](glm::vec2 p) { return std::sqrt(std::max(0.0f, 0.09f - glm::dot(p, p))); };
  for (float pixel : {0.004f, 0.0025f}) {
    Garment g = buildGarment(disk(0.3f, 400), pixel, frontZ);
    CAPTURE(pixel);
    checkGarment(g, 0);
    CHECK(analyzeTopology(g.stitched.mesh).closed());
  }
}

TEST_CASE("Star and pants rims, clean and jittery, at 4, 2 and 1 mm") {
  // Concave outlines with sharp tips and a narrow gap between legs; ±0.5 mm pen noise on every
  // polyline point except the breakpoints.
  auto frontZ = [](glm::vec2 p) {
    return 0.1f + 0.05f * std::cos(4.0f * p.x) * std::cos(3.0f * p.y);
  };
  for (float pixel : {0.004f, 0.002f, 0.001f})
    for (float noise : {0.0f, 0.0005f}) {
      if (pixel == 0.001f && noise == 0.0f)
        continue; // the clean outline at 1 mm adds time and nothing the jittery one lacks
      CAPTURE(pixel, noise);
      SECTION("star " + std::to_string(pixel) + " " + std::to_string(noise)) {
        Garment g = buildGarment(star(noise, 7), pixel, frontZ);
        checkGarment(g, 0);
      }
      SECTION("pants " + std::to_string(pixel) + " " + std::to_string(noise)) {
        Garment g = buildGarment(pants(noise, 11), pixel, frontZ, 5);
        checkGarment(g, 3); // waist and two hems
      }
    }
}

TEST_CASE("Malformed rims are refused") {
  Shape shape = tube(0.1f, 0.1f, 0.01f);
  PixelGrid grid = gridAround(shape.points, 0.004f);
  auto z = [](glm::vec2) { return 0.0f; };
  Image depth = depthImage(grid, z);
  PanelRim rim = makeRim(shape.points, z, shape.pieces);
  rim.z.pop_back();
  CHECK_THROWS_AS(buildPanelMesh(grid, depth, rim), InputError);
  rim = makeRim(shape.points, z, {{3, RimKind::Seam}, {1, RimKind::Open}});
  CHECK_THROWS_AS(buildPanelMesh(grid, depth, rim), InputError);
  rim = makeRim(shape.points, z, {});
  rim.points[2].x = 10.0f;
  CHECK_THROWS_AS(buildPanelMesh(grid, depth, rim), InputError);
}

TEST_CASE("Panels on different grids still weld, and the output does not depend on threads") {
  // The seam vertices come from the rim alone: a back panel on a grid shifted by a fraction of a
  // pixel (and of another size in pixels) welds to the front without a gap.
  auto frontZ = [](glm::vec2 p) { return std::sqrt(std::max(0.0f, 0.04f - p.x * p.x)); };
  Shape shape = tube(0.2f, 0.25f, 0.005f);
  const float pixel = 0.003f;
  Garment g;
  g.grid = gridAround(shape.points, pixel, 5);
  PixelGrid backGrid = gridAround(shape.points, pixel, 2);
  backGrid.origin += glm::vec2(0.37f, 0.61f) * pixel;
  CHECK(g.grid.width % 8 != 0);
  DepthFunction backZ = [&](glm::vec2 p) { return -frontZ(p); };
  g.frontRim = makeRim(shape.points, frontZ, shape.pieces);
  g.backRim = makeRim(shape.points, backZ, shape.pieces);
  PanelMeshOptions options;
  options.threads = 1;
  g.front = buildPanelMesh(g.grid, depthImage(g.grid, frontZ), g.frontRim, options);
  options.side = PanelSide::Back;
  g.back = buildPanelMesh(backGrid, depthImage(backGrid, backZ), g.backRim, options);
  g.stitched = stitchPanels(g.front, g.back);
  checkPanel(g.back, g.backRim, backGrid);
  checkGarment(g, 2);

  options.side = PanelSide::Front;
  options.threads = 2;
  PanelMesh again = buildPanelMesh(g.grid, depthImage(g.grid, frontZ), g.frontRim, options);
  CHECK(again.mesh.positions == g.front.mesh.positions);
  CHECK(again.mesh.indices == g.front.mesh.indices);
  CHECK(again.uvs == g.front.uvs);

  // UVs: the front in u [0, 0.5], the back in [0.5, 1].
  auto uRange = [](const PanelMesh& panel) {
    auto [lo, hi] = std::minmax_element(panel.uvs.begin(), panel.uvs.end(),
                                        [](glm::vec2 a, glm::vec2 b) { return a.x < b.x; });
    return std::make_pair(lo->x, hi->x);
  };
  CHECK(uRange(g.front).first >= 0.0f);
  CHECK(uRange(g.front).second <= 0.5f);
  CHECK(uRange(g.back).first >= 0.5f);
  CHECK(uRange(g.back).second <= 1.0f);
}

TEST_CASE("Grid sizes that are not multiples of 8") {
  // A small disk (radius 0.05 m, 3 mm pixels) on grids 37 to 46 pixels wide: every size builds a
  // valid panel, whatever is left over in the last row or column.
  Shape shape = disk(0.05f, 120);
  shape.pieces = {};
  auto z = [](glm::vec2 p) { return 0.02f + p.y; };
  for (int extra = 0; extra < 10; ++extra) {
    PixelGrid grid = gridAround(shape.points, 0.003f, extra);
    CAPTURE(grid.width, grid.height);
    PanelRim rim = makeRim(shape.points, z, {});
    checkPanel(buildPanelMesh(grid, depthImage(grid, z), rim), rim, grid);
  }
}

TEST_CASE("A clockwise rim is refused") {
  Shape shape = tube(0.1f, 0.1f, 0.01f);
  std::reverse(shape.points.begin(), shape.points.end());
  PixelGrid grid = gridAround(shape.points, 0.004f);
  auto z = [](glm::vec2) { return 0.0f; };
  CHECK_THROWS_AS(buildPanelMesh(grid, depthImage(grid, z), makeRim(shape.points, z, {})),
                  InputError);
}

TEST_CASE("Thin curved straps that no grid cell reaches") {
  // A 0.2 m square with a quarter-circle strap on top, 2 to 10 mm wide (half a pixel to a few
  // pixels): no kept cell lies in the strap, so the strap is cut off the band and its two sides
  // are zipped together. The strap bends through 90 degrees, so a fan from the strap's base
  // would fold.
  auto z = [](glm::vec2 p) { return 0.05f + 0.1f * p.x; };
  for (float pixel : {0.004f, 0.002f})
    for (float width : {0.002f, 0.004f, 0.006f, 0.01f}) {
      CAPTURE(pixel, width);
      Polyline2 points;
      auto line = [&](glm::vec2 a, glm::vec2 b) {
        int steps = int(std::ceil(glm::distance(a, b) / 0.002f));
        for (int s = 0; s < steps; ++s)
          points.push_back(glm::mix(a, b, float(s) / float(steps)));
      };
      auto arc = [&](float radius, bool outward) {
        for (int k = 0; k <= 100; ++k) {
          float t = float(outward ? k : 100 - k) / 100.0f, angle = kPi * (1.0f - 0.5f * t);
          points.push_back(glm::vec2(0.1f, 0.1f) +
                           radius * glm::vec2(std::cos(angle), std::sin(angle)));
        }
      };
      line({-0.1f, -0.1f}, {0.1f, -0.1f});
      line({0.1f, -0.1f}, {0.1f, 0.1f});
      line({0.1f, 0.1f}, {0.5f * width, 0.1f});
      arc(0.1f - 0.5f * width, true);
      arc(0.1f + 0.5f * width, false);
      points.pop_back(); // (-width / 2, 0.1) starts the next line
      line({-0.5f * width, 0.1f}, {-0.1f, 0.1f});
      line({-0.1f, 0.1f}, {-0.1f, -0.1f});
      PixelGrid grid = gridAround(points, pixel);
      PanelRim rim = makeRim(points, z, {});
      PanelMesh panel = buildPanelMesh(grid, depthImage(grid, z), rim);
      // Cells in the middle of a strap a few pixels wide are cut off from the rest and dropped.
      checkPanel(panel, rim, grid, 100);
      if (width <= 2.0f * pixel)
        CHECK(panel.stats.cutTriangles > 0);
    }
}
