// CPU preview renderer: orthographic, z-buffered rasterisation with supersampling, then deferred
// per-sample shading. The rasteriser follows the edge-function formulation of Pineda, "A Parallel
// Algorithm for Polygon Rasterization" (SIGGRAPH 1988), in fixed point with a tie-breaking rule
// for samples on an edge, so meshes have no cracks and no double coverage along shared edges.
// Shading is Lambert plus normalised Blinn-Phong from a key, a fill and a rim light, with a
// sky/ground hemisphere ambient, in the view's frame so that both views are lit alike.
#include "preview.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <ostream>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "file_util.h"
#include "parallel.h"

// stb_image_write is compiled into this file only, with internal linkage, so it cannot collide
// with another copy (tinygltf's, the system libstb) and its warnings stay out of the build.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace gs {

namespace {

constexpr uint32_t kNoTriangle = 0xffffffffu;
constexpr int kBandPixelRows = 32;         // rows of pixels per parallel job
constexpr float kOcclusionRadius = 0.025f; // of the scene's largest extent
constexpr int kMaxOcclusionSamples = 32;   // cap on that radius in samples (the band's apron)
constexpr int kSubpixelBits = 8;           // fixed-point precision of vertex positions in samples
constexpr int kMaxSide = 16384;

// One orthographic view. Sample coordinates: sx = dot(p, right) * k + offset.x, sy = -dot(p, up)
// * k + offset.y (row 0 at the top), k = samples per metre; depth = dot(p, toward), larger is
// nearer the viewer.
struct View {
  glm::vec3 right, up, toward;
  int firstColumn = 0; // in the image, pixels
  int columns = 0;     // pixels
  glm::vec2 offset{0.0f};
};

// Everything the band jobs read: the scene flattened into one vertex and one triangle array.
struct Scene {
  std::vector<glm::vec3> positions; // world
  std::vector<glm::vec3> normals;   // world, unit or zero
  std::vector<uint32_t> indices;    // 3 per triangle, into positions
  std::vector<uint32_t> triangleMesh;
  std::vector<glm::vec3> meshColor; // linear
  std::vector<float> meshMetallic, meshRoughness;
  std::vector<uint8_t> meshLayer; // 0 opaque, 1 translucent body, 2 not drawn
};

enum Layer : uint8_t { kOpaque = 0, kTranslucent = 1, kHidden = 2 };

// Triangles of one view sorted into bands of rows (compressed rows: band b owns
// triangles[start[b] .. start[b + 1])).
struct Bins {
  std::vector<uint32_t> start;
  std::vector<uint32_t> triangles;
};

void checkUnit(float value, const char* name, float low, float high) {
  if (!(value >= low && value <= high))
    throw InputError("preview: " + std::string(name) + " = " + std::to_string(value) +
                     " is outside [" + std::to_string(low) + ", " + std::to_string(high) + "]");
}

void checkColor(glm::vec3 color, const char* name) {
  for (int c = 0; c < 3; ++c)
    checkUnit(color[c], name, 0.0f, 1.0f);
}

void checkOptions(const ExportScene& scene, const PreviewOptions& options) {
  if (options.width < 2 || options.width > kMaxSide || options.height < 1 ||
      options.height > kMaxSide)
    throw InputError("preview: image size " + std::to_string(options.width) + " x " +
                     std::to_string(options.height) + " is outside [2, " +
                     std::to_string(kMaxSide) + "] x [1, " + std::to_string(kMaxSide) + "]");
  if (options.antialiasing < 1 || options.antialiasing > 4)
    throw InputError("preview: antialiasing = " + std::to_string(options.antialiasing) +
                     " is outside [1, 4]");
  if (options.bodyMesh < -1 || options.bodyMesh >= int(scene.meshes.size()))
    throw InputError("preview: bodyMesh = " + std::to_string(options.bodyMesh) +
                     " is not -1 or a mesh index below " + std::to_string(scene.meshes.size()));
  checkUnit(options.bodyAlpha, "bodyAlpha", 0.0f, 1.0f);
  checkUnit(options.margin, "margin", 0.0f, 0.45f);
  checkUnit(options.outline, "outline", 0.0f, 1.0f);
  checkUnit(options.ambientOcclusion, "ambientOcclusion", 0.0f, 1.0f);
  checkColor(options.bodyColor, "bodyColor");
  checkColor(options.background, "background");
}

Scene flattenScene(const ExportScene& input, const PreviewOptions& options) {
  Scene scene;
  size_t vertexCount = 0, indexCount = 0;
  for (const ExportMesh& mesh : input.meshes) {
    vertexCount += mesh.positions.size();
    indexCount += mesh.indices.size();
  }
  if (vertexCount >= kNoTriangle || indexCount / 3 >= kNoTriangle)
    throw InputError("preview: " + std::to_string(indexCount / 3) +
                     " triangles is more than 32-bit ids address");
  scene.positions.reserve(vertexCount);
  scene.normals.reserve(vertexCount);
  scene.indices.reserve(indexCount);
  scene.triangleMesh.reserve(indexCount / 3);
  for (size_t m = 0; m < input.meshes.size(); ++m) {
    const ExportMesh& mesh = input.meshes[m];
    std::string where = "preview: mesh " + std::to_string(m) + " '" + mesh.name + "': ";
    size_t n = mesh.positions.size();
    if (mesh.indices.size() % 3 != 0)
      throw InputError(where + std::to_string(mesh.indices.size()) +
                       " indices is not a multiple of 3");
    if (!mesh.normals.empty() && mesh.normals.size() != n)
      throw InputError(where + std::to_string(mesh.normals.size()) + " normals for " +
                       std::to_string(n) + " positions");
    for (size_t i = 0; i < n; ++i) {
      glm::vec3 p = mesh.positions[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw InputError(where + "vertex " + std::to_string(i) + " has a non-finite position");
    }
    uint32_t base = uint32_t(scene.positions.size());
    for (uint32_t index : mesh.indices) {
      if (index >= n)
        throw InputError(where + "index " + std::to_string(index) + " is past the vertex count " +
                         std::to_string(n));
      scene.indices.push_back(base + index);
    }
    scene.positions.insert(scene.positions.end(), mesh.positions.begin(), mesh.positions.end());
    if (mesh.normals.empty()) {
      TriangleMesh triangles{mesh.positions, mesh.indices};
      std::vector<glm::vec3> normals = computeVertexNormals(triangles);
      scene.normals.insert(scene.normals.end(), normals.begin(), normals.end());
    } else {
      for (glm::vec3 normal : mesh.normals) {
        float length = glm::length(normal);
        scene.normals.push_back(std::isfinite(length) && length > 0.0f ? normal / length
                                                                       : glm::vec3(0.0f));
      }
    }
    scene.triangleMesh.insert(scene.triangleMesh.end(), mesh.indices.size() / 3, uint32_t(m));

    bool isBody = int(m) == options.bodyMesh;
    glm::vec3 color = isBody ? options.bodyColor : glm::vec3(mesh.baseColor);
    for (int c = 0; c < 3; ++c)
      color[c] = std::isfinite(color[c]) ? std::clamp(color[c], 0.0f, 1.0f) : 0.8f;
    scene.meshColor.push_back(color);
    float metallic = std::isfinite(mesh.metallic) ? mesh.metallic : 0.0f;
    float roughness = std::isfinite(mesh.roughness) ? mesh.roughness : 0.8f;
    scene.meshMetallic.push_back(isBody ? 0.0f : std::clamp(metallic, 0.0f, 1.0f));
    scene.meshRoughness.push_back(isBody ? 0.6f : std::clamp(roughness, 0.0f, 1.0f));
    uint8_t layer = kOpaque;
    if (isBody && options.bodyAlpha <= 0.0f)
      layer = kHidden;
    else if (isBody && options.bodyAlpha < 1.0f)
      layer = kTranslucent;
    scene.meshLayer.push_back(layer);
  }
  return scene;
}

// Front view from +Z and side view from +X, framing `bounds` at one common scale.
std::array<View, 2> makeViews(const Bounds& bounds, const PreviewOptions& options,
                              float& pixelsPerMetre) {
  std::array<View, 2> views;
  views[0].right = {1.0f, 0.0f, 0.0f};
  views[0].up = {0.0f, 1.0f, 0.0f};
  views[0].toward = {0.0f, 0.0f, 1.0f};
  views[0].firstColumn = 0;
  views[0].columns = options.width / 2;
  views[1].right = {0.0f, 0.0f, -1.0f};
  views[1].up = {0.0f, 1.0f, 0.0f};
  views[1].toward = {1.0f, 0.0f, 0.0f};
  views[1].firstColumn = options.width / 2;
  views[1].columns = options.width - options.width / 2;

  glm::vec3 extent = bounds.empty() ? glm::vec3(0.0f) : bounds.extent();
  float largest = std::max({extent.x, extent.y, extent.z});
  // A flat or degenerate scene still gets a finite scale: no extent counts as less than a
  // millionth of the largest one (or a millimetre for a single point).
  float minExtent = largest > 0.0f ? largest * 1e-6f : 1e-3f;
  extent = glm::max(extent, glm::vec3(minExtent));
  float marginPixels = options.margin * float(std::min(views[0].columns, options.height));
  float usableHeight = std::max(1.0f, float(options.height) - 2.0f * marginPixels);
  float scale = usableHeight / extent.y;
  for (const View& view : views) {
    float usableWidth = std::max(1.0f, float(view.columns) - 2.0f * marginPixels);
    float across = std::abs(glm::dot(extent, view.right));
    scale = std::min(scale, usableWidth / across);
  }
  pixelsPerMetre = bounds.empty() ? 0.0f : scale;

  float k = scale * float(options.antialiasing);
  glm::vec3 centre = bounds.empty() ? glm::vec3(0.0f) : bounds.centre();
  for (View& view : views) {
    view.offset.x =
        0.5f * float(view.columns * options.antialiasing) - glm::dot(centre, view.right) * k;
    view.offset.y =
        0.5f * float(options.height * options.antialiasing) + glm::dot(centre, view.up) * k;
  }
  return views;
}

// Screen positions (x, y in samples, z = depth in metres) of every vertex in one view.
std::vector<glm::vec3> projectVertices(const Scene& scene, const View& view, float k,
                                       unsigned threads) {
  std::vector<glm::vec3> screen(scene.positions.size());
  parallelFor(screen.size(), 4096, threads, [&](size_t i) {
    glm::vec3 p = scene.positions[i];
    screen[i] = {glm::dot(p, view.right) * k + view.offset.x,
                 -glm::dot(p, view.up) * k + view.offset.y, glm::dot(p, view.toward)};
  });
  return screen;
}

// Sorts the drawable triangles into bands of bandRows sample rows. A triangle joins every band
// whose rows, widened by `apron` rows on each side, its bounding box touches.
Bins binTriangles(const Scene& scene, const std::vector<glm::vec3>& screen, int bandRows, int apron,
                  int bandCount, int sampleColumns) {
  size_t triangleCount = scene.triangleMesh.size();
  std::vector<int32_t> first(triangleCount), last(triangleCount);
  Bins bins;
  bins.start.assign(size_t(bandCount) + 1, 0);
  for (size_t t = 0; t < triangleCount; ++t) {
    first[t] = 1;
    last[t] = 0;
    if (scene.meshLayer[scene.triangleMesh[t]] == kHidden)
      continue;
    glm::vec3 a = screen[scene.indices[3 * t]], b = screen[scene.indices[3 * t + 1]],
              c = screen[scene.indices[3 * t + 2]];
    float minX = std::min({a.x, b.x, c.x}), maxX = std::max({a.x, b.x, c.x});
    if (maxX < 0.0f || minX > float(sampleColumns))
      continue;
    float minY = std::min({a.y, b.y, c.y}), maxY = std::max({a.y, b.y, c.y});
    float reach = float(apron) + 1.0f;
    int b0 = std::max(0, int(std::floor((minY - reach) / float(bandRows))));
    int b1 = std::min(bandCount - 1, int(std::floor((maxY + reach) / float(bandRows))));
    first[t] = b0;
    last[t] = b1;
    for (int band = b0; band <= b1; ++band)
      ++bins.start[size_t(band) + 1];
  }
  for (int band = 0; band < bandCount; ++band)
    bins.start[size_t(band) + 1] += bins.start[size_t(band)];
  bins.triangles.resize(bins.start.back());
  std::vector<uint32_t> cursor(bins.start.begin(), bins.start.end() - 1);
  for (size_t t = 0; t < triangleCount; ++t)
    for (int band = first[t]; band <= last[t]; ++band)
      bins.triangles[cursor[size_t(band)]++] = uint32_t(t);
  return bins;
}

// A depth and a triangle id per sample for rows [rowBegin, rowBegin + rows) of one view.
struct DepthBuffer {
  int rowBegin = 0, rows = 0, columns = 0;
  std::vector<float> depth;
  std::vector<uint32_t> id;

  void reset(int begin, int rowCount, int columnCount) {
    rowBegin = begin;
    rows = rowCount;
    columns = columnCount;
    depth.assign(size_t(rows) * size_t(columns), -std::numeric_limits<float>::infinity());
    id.assign(size_t(rows) * size_t(columns), kNoTriangle);
  }
};

// Draws one triangle into the buffer, sample centres at (x + 0.5, y + 0.5), nearest depth wins.
void rasterise(glm::vec3 a, glm::vec3 b, glm::vec3 c, uint32_t id, DepthBuffer& buffer) {
  constexpr float kOne = float(1 << kSubpixelBits);
  int64_t ax = std::llround(a.x * kOne), ay = std::llround(a.y * kOne);
  int64_t bx = std::llround(b.x * kOne), by = std::llround(b.y * kOne);
  int64_t cx = std::llround(c.x * kOne), cy = std::llround(c.y * kOne);
  int64_t area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  if (area == 0)
    return;
  if (area < 0) {
    std::swap(bx, cx);
    std::swap(by, cy);
    std::swap(b, c);
    area = -area;
  }
  // The box comes from the fixed-point corners, the same numbers the edge tests use, so no
  // sample that an edge test would accept falls outside it.
  constexpr int64_t kHalf = int64_t(1) << (kSubpixelBits - 1);
  auto firstSample = [](int64_t low) { return -((kHalf - low) >> kSubpixelBits); };
  auto lastSample = [](int64_t high) { return (high - kHalf) >> kSubpixelBits; };
  int x0 = int(std::max<int64_t>(0, firstSample(std::min({ax, bx, cx}))));
  int x1 = int(std::min<int64_t>(buffer.columns - 1, lastSample(std::max({ax, bx, cx}))));
  int y0 = int(std::max<int64_t>(buffer.rowBegin, firstSample(std::min({ay, by, cy}))));
  int y1 =
      int(std::min<int64_t>(buffer.rowBegin + buffer.rows - 1, lastSample(std::max({ay, by, cy}))));
  if (x0 > x1 || y0 > y1)
    return;

  // Edge i is opposite vertex i; w_i(p) = cross(end - start, p - start) is positive inside.
  // A sample exactly on an edge belongs to the triangle that walks the edge in the direction
  // with dy > 0 (or dy == 0, dx > 0); the neighbour walks it the other way, so exactly one of
  // the two owns it.
  struct Edge {
    int64_t stepX, stepY, value;
  };
  auto makeEdge = [&](int64_t sx, int64_t sy, int64_t ex, int64_t ey) {
    int64_t dx = ex - sx, dy = ey - sy;
    int64_t px = int64_t(x0) * int64_t(kOne) + int64_t(kOne) / 2;
    int64_t py = int64_t(y0) * int64_t(kOne) + int64_t(kOne) / 2;
    bool owns = dy > 0 || (dy == 0 && dx > 0);
    return Edge{-dy * int64_t(kOne), dx * int64_t(kOne),
                dx * (py - sy) - dy * (px - sx) + (owns ? 0 : -1)};
  };
  Edge e0 = makeEdge(bx, by, cx, cy), e1 = makeEdge(cx, cy, ax, ay), e2 = makeEdge(ax, ay, bx, by);

  // Depth as a plane over the sample grid (floats suffice: only the comparison needs it).
  float det = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  float dzdx = 0.0f, dzdy = 0.0f;
  if (det != 0.0f) {
    dzdx = ((b.z - a.z) * (c.y - a.y) - (c.z - a.z) * (b.y - a.y)) / det;
    dzdy = ((c.z - a.z) * (b.x - a.x) - (b.z - a.z) * (c.x - a.x)) / det;
  }
  float rowDepth = a.z + (float(x0) + 0.5f - a.x) * dzdx + (float(y0) + 0.5f - a.y) * dzdy;

  for (int y = y0; y <= y1; ++y) {
    int64_t w0 = e0.value, w1 = e1.value, w2 = e2.value;
    float z = rowDepth;
    size_t row = size_t(y - buffer.rowBegin) * size_t(buffer.columns);
    float* depth = buffer.depth.data() + row;
    uint32_t* ids = buffer.id.data() + row;
    for (int x = x0; x <= x1; ++x) {
      if ((w0 | w1 | w2) >= 0 && z > depth[x]) {
        depth[x] = z;
        ids[x] = id;
      }
      w0 += e0.stepX;
      w1 += e1.stepX;
      w2 += e2.stepX;
      z += dzdx;
    }
    e0.value += e0.stepY;
    e1.value += e1.stepY;
    e2.value += e2.stepY;
    rowDepth += dzdy;
  }
}

struct Light {
  glm::vec3 direction; // towards the light, view frame (x right, y up, z towards the viewer)
  glm::vec3 color;
};

// Key from the upper left front, a cool fill from the right, and a rim from behind that only
// reaches surfaces turned away from the viewer, which separates silhouettes from the background.
const std::array<Light, 3>& lights() {
  static const std::array<Light, 3> kLights = {
      Light{glm::normalize(glm::vec3(-0.60f, 0.55f, 0.58f)),
            glm::vec3(1.00f, 0.95f, 0.88f) * 0.95f},
      Light{glm::normalize(glm::vec3(0.75f, 0.05f, 0.65f)), glm::vec3(0.78f, 0.86f, 1.00f) * 0.22f},
      Light{glm::normalize(glm::vec3(0.45f, 0.35f, -0.82f)),
            glm::vec3(1.00f, 1.00f, 1.00f) * 0.50f},
  };
  return kLights;
}

// Keeps values below kShoulder as they are and rolls brighter ones off towards 1, so highlights
// on light colours do not clip to flat white.
float toneMap(float v) {
  constexpr float kShoulder = 0.75f;
  if (v <= kShoulder)
    return v;
  float excess = (v - kShoulder) / (1.0f - kShoulder);
  return kShoulder + (1.0f - kShoulder) * excess / (1.0f + excess);
}

// Linear [0, 1] to 8-bit sRGB, by a 4096-entry table.
const std::array<uint8_t, 4096>& srgbTable() {
  static const std::array<uint8_t, 4096> kTable = [] {
    std::array<uint8_t, 4096> table{};
    for (size_t i = 0; i < table.size(); ++i) {
      double v = double(i) / double(table.size() - 1);
      double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
      table[i] = uint8_t(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
    }
    return table;
  }();
  return kTable;
}

uint8_t toSrgb(float linear) {
  float v = std::clamp(linear, 0.0f, 1.0f);
  return srgbTable()[size_t(v * 4095.0f + 0.5f)];
}

// Renders one band of one view: rasterise the band's triangles, then shade and resolve its pixels.
class BandRenderer {
public:
  // creaseDepth and occlusionRadius in metres; occlusionSamples is the latter in samples and
  // the number of extra rows rasterised above and below each band.
  BandRenderer(const Scene& scene, const PreviewOptions& options, float creaseDepth,
               float occlusionRadius, int occlusionSamples)
      : scene_(scene), options_(options), creaseDepth_(creaseDepth),
        occlusionRadius_(occlusionRadius), occlusionSamples_(occlusionSamples) {
    backgroundBytes_ = {toSrgb(options.background.x), toSrgb(options.background.y),
                        toSrgb(options.background.z),
                        uint8_t(options.transparentBackground ? 0 : 255)};
  }

  void render(const View& view, const std::vector<glm::vec3>& screen, const uint32_t* triangles,
              size_t triangleCount, int firstPixelRow, int pixelRows, PreviewImage& image) {
    view_ = &view;
    screen_ = &screen;
    const int ss = options_.antialiasing;
    const int sampleColumns = view_->columns * ss;
    const int totalRows = image.height * ss;
    // Apron rows above and below, so that the outline sees each sample's four neighbours and
    // the occlusion its whole radius.
    int apron = std::max(1, occlusionSamples_);
    int rowBegin = std::max(0, firstPixelRow * ss - apron);
    int rowEnd = std::min(totalRows, (firstPixelRow + pixelRows) * ss + apron);
    opaque_.reset(rowBegin, rowEnd - rowBegin, sampleColumns);
    bool translucent = options_.bodyAlpha > 0.0f && options_.bodyAlpha < 1.0f;
    if (translucent)
      body_.reset(rowBegin, rowEnd - rowBegin, sampleColumns);
    for (size_t i = 0; i < triangleCount; ++i) {
      uint32_t t = triangles[i];
      uint8_t layer = scene_.meshLayer[scene_.triangleMesh[t]];
      DepthBuffer& target = layer == kTranslucent ? body_ : opaque_;
      rasterise((*screen_)[scene_.indices[3 * t]], (*screen_)[scene_.indices[3 * t + 1]],
                (*screen_)[scene_.indices[3 * t + 2]], t, target);
    }

    const float samplesPerPixel = float(ss * ss);
    for (int py = firstPixelRow; py < firstPixelRow + pixelRows; ++py) {
      uint8_t* out =
          image.rgba.data() + 4 * (size_t(py) * size_t(image.width) + size_t(view_->firstColumn));
      for (int px = 0; px < view_->columns; ++px, out += 4) {
        glm::vec3 premultiplied(0.0f);
        float coverage = 0.0f;
        // Interior pixels (one triangle in every sample, no outline) are shaded once.
        bool uniform = true;
        size_t firstSample = index(px * ss, py * ss);
        uint32_t firstId = opaque_.id[firstSample];
        uint32_t firstBody = translucent ? body_.id[firstSample] : kNoTriangle;
        for (int sy = 0; sy < ss && uniform; ++sy)
          for (int sx = 0; sx < ss && uniform; ++sx) {
            size_t s = index(px * ss + sx, py * ss + sy);
            uniform = opaque_.id[s] == firstId && (!translucent || body_.id[s] == firstBody) &&
                      (options_.outline <= 0.0f || !isOutline(px * ss + sx, py * ss + sy));
          }
        if (uniform && firstId == kNoTriangle && firstBody == kNoTriangle) {
          std::copy(backgroundBytes_.begin(), backgroundBytes_.end(), out);
          continue;
        }
        if (uniform) {
          glm::vec2 centre{(float(px) + 0.5f) * float(ss), (float(py) + 0.5f) * float(ss)};
          shadeSample(centre, firstSample, translucent, false, premultiplied, coverage);
        } else {
          for (int sy = 0; sy < ss; ++sy)
            for (int sx = 0; sx < ss; ++sx) {
              int x = px * ss + sx, y = py * ss + sy;
              glm::vec3 color(0.0f);
              float alpha = 0.0f;
              bool outline = options_.outline > 0.0f && isOutline(x, y);
              shadeSample({float(x) + 0.5f, float(y) + 0.5f}, index(x, y), translucent, outline,
                          color, alpha);
              premultiplied += color / samplesPerPixel;
              coverage += alpha / samplesPerPixel;
            }
        }
        glm::vec3 rgb;
        float alpha = 1.0f;
        if (options_.transparentBackground) {
          rgb = coverage > 0.0f ? premultiplied / coverage : options_.background;
          alpha = coverage;
        } else {
          rgb = premultiplied + (1.0f - coverage) * options_.background;
        }
        out[0] = toSrgb(rgb.x);
        out[1] = toSrgb(rgb.y);
        out[2] = toSrgb(rgb.z);
        out[3] = uint8_t(std::lround(std::clamp(alpha, 0.0f, 1.0f) * 255.0f));
      }
    }
  }

private:
  size_t index(int x, int y) const {
    return size_t(y - opaque_.rowBegin) * size_t(opaque_.columns) + size_t(x);
  }

  // A sample is on the outline when it is nearer than one of its four neighbours and that
  // neighbour is background, another mesh, or lies well behind this sample's own surface
  // continued (so smooth surfaces and shared edges never draw lines, but overlaps do).
  bool isOutline(int x, int y) const {
    size_t s = index(x, y);
    uint32_t id = opaque_.id[s];
    if (id == kNoTriangle)
      return false;
    float depth = opaque_.depth[s];
    uint32_t mesh = scene_.triangleMesh[id];
    const int offsets[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    bool haveGradient = false;
    glm::vec2 gradient(0.0f);
    for (const auto& offset : offsets) {
      int nx = x + offset[0], ny = y + offset[1];
      if (nx < 0 || nx >= opaque_.columns || ny < opaque_.rowBegin ||
          ny >= opaque_.rowBegin + opaque_.rows)
        continue;
      size_t n = index(nx, ny);
      uint32_t other = opaque_.id[n];
      if (other == id)
        continue;
      if (other == kNoTriangle)
        return true;
      if (scene_.triangleMesh[other] != mesh) {
        // Only the nearer side of a boundary between meshes draws it, so the line stays thin.
        if (depth > opaque_.depth[n])
          return true;
        continue;
      }
      if (!haveGradient) {
        gradient = depthGradient(id);
        haveGradient = true;
      }
      float predicted = depth + gradient.x * float(offset[0]) + gradient.y * float(offset[1]);
      if (opaque_.depth[n] < predicted - creaseDepth_)
        return true;
    }
    return false;
  }

  glm::vec2 depthGradient(uint32_t t) const {
    glm::vec3 a = (*screen_)[scene_.indices[3 * t]], b = (*screen_)[scene_.indices[3 * t + 1]],
              c = (*screen_)[scene_.indices[3 * t + 2]];
    float det = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (det == 0.0f)
      return glm::vec2(0.0f);
    return {((b.z - a.z) * (c.y - a.y) - (c.z - a.z) * (b.y - a.y)) / det,
            ((c.z - a.z) * (b.x - a.x) - (b.z - a.z) * (c.x - a.x)) / det};
  }

  // Colour (premultiplied by alpha, linear) and alpha of one sample position p (in samples)
  // whose depth-buffer entry is s.
  void shadeSample(glm::vec2 p, size_t s, bool translucent, bool outline, glm::vec3& color,
                   float& alpha) const {
    color = glm::vec3(0.0f);
    alpha = 0.0f;
    uint32_t id = opaque_.id[s];
    if (id != kNoTriangle) {
      color = shade(id, p, occlusion(s, id));
      if (outline)
        color *= 1.0f - options_.outline;
      alpha = 1.0f;
    }
    if (translucent) {
      uint32_t bodyId = body_.id[s];
      if (bodyId != kNoTriangle && body_.depth[s] > opaque_.depth[s]) {
        float a = options_.bodyAlpha;
        color = a * shade(bodyId, p, 1.0f) + (1.0f - a) * color;
        alpha = a + (1.0f - a) * alpha;
      }
    }
  }

  // Ambient visibility in [1 - ambientOcclusion, 1] of the opaque sample s on triangle id: eight
  // taps on two rings of the occlusion radius look for depth standing in front of the sample's
  // own tangent plane (extended with the triangle's depth gradient), so convex and flat surfaces
  // are never darkened, while creases, folds and a garment's edge over the body are. Occluders
  // far in front (an arm before the torso) fade out rather than cast a broad halo.
  float occlusion(size_t s, uint32_t id) const {
    if (occlusionSamples_ <= 0 || options_.ambientOcclusion <= 0.0f)
      return 1.0f;
    static const std::array<glm::vec2, 8> kTaps = {
        glm::vec2(1.0f, 0.0f),        glm::vec2(0.3536f, 0.3536f), glm::vec2(0.0f, 1.0f),
        glm::vec2(-0.3536f, 0.3536f), glm::vec2(-1.0f, 0.0f),      glm::vec2(-0.3536f, -0.3536f),
        glm::vec2(0.0f, -1.0f),       glm::vec2(0.3536f, -0.3536f)};
    int x = int(s % size_t(opaque_.columns));
    int y = int(s / size_t(opaque_.columns)) + opaque_.rowBegin;
    float depth = opaque_.depth[s];
    glm::vec2 gradient = depthGradient(id);
    float bias = 0.1f * occlusionRadius_;
    float occluded = 0.0f;
    for (glm::vec2 tap : kTaps) {
      int dx = int(std::lround(tap.x * float(occlusionSamples_)));
      int dy = int(std::lround(tap.y * float(occlusionSamples_)));
      int nx = x + dx, ny = y + dy;
      if (nx < 0 || nx >= opaque_.columns || ny < opaque_.rowBegin ||
          ny >= opaque_.rowBegin + opaque_.rows)
        continue;
      float neighbour = opaque_.depth[index(nx, ny)];
      if (neighbour == -std::numeric_limits<float>::infinity())
        continue;
      float height = neighbour - (depth + gradient.x * float(dx) + gradient.y * float(dy));
      if (!(height > bias))
        continue;
      float weight = std::min(1.0f, (height - bias) / occlusionRadius_);
      if (height > 4.0f * occlusionRadius_)
        weight *= std::max(0.0f, 1.0f - (height - 4.0f * occlusionRadius_) / occlusionRadius_);
      occluded += weight;
    }
    return 1.0f - options_.ambientOcclusion * occluded / float(kTaps.size());
  }

  // Linear colour of triangle t at sample position p, ambient visibility `visibility`.
  glm::vec3 shade(uint32_t t, glm::vec2 p, float visibility) const {
    uint32_t i0 = scene_.indices[3 * t], i1 = scene_.indices[3 * t + 1],
             i2 = scene_.indices[3 * t + 2];
    glm::vec3 a = (*screen_)[i0], b = (*screen_)[i1], c = (*screen_)[i2];
    float det = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    float l1 = 0.0f, l2 = 0.0f;
    if (det != 0.0f) {
      l1 = ((p.x - a.x) * (c.y - a.y) - (p.y - a.y) * (c.x - a.x)) / det;
      l2 = ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / det;
      l1 = std::clamp(l1, 0.0f, 1.0f);
      l2 = std::clamp(l2, 0.0f, 1.0f - l1);
    }
    float l0 = 1.0f - l1 - l2;
    glm::vec3 world = scene_.normals[i0] * l0 + scene_.normals[i1] * l1 + scene_.normals[i2] * l2;
    // Screen rows grow downwards, so a triangle wound counter-clockwise as seen by the viewer
    // (its front) has a negative screen-space determinant.
    bool backFacing = det > 0.0f;
    float length = glm::length(world);
    if (!(length > 1e-6f)) {
      glm::vec3 pa = scene_.positions[i0], pb = scene_.positions[i1], pc = scene_.positions[i2];
      world = glm::cross(pb - pa, pc - pa);
      length = glm::length(world);
      if (!(length > 0.0f)) {
        world = view_->toward;
        length = 1.0f;
      }
    }
    world /= length;
    glm::vec3 n{glm::dot(world, view_->right), glm::dot(world, view_->up),
                glm::dot(world, view_->toward)};
    if (backFacing)
      n = -n; // double-sided: light the inside of an open garment as if it faced the viewer

    uint32_t mesh = scene_.triangleMesh[t];
    glm::vec3 base = scene_.meshColor[mesh];
    float metallic = scene_.meshMetallic[mesh];
    float roughness = scene_.meshRoughness[mesh];
    glm::vec3 diffuse = base * (1.0f - metallic);
    glm::vec3 f0 = glm::mix(glm::vec3(0.04f), base, metallic);
    // Roughness 1 gives a broad sheen, roughness 0 a tight highlight; (s + 8) / 8 keeps the
    // highlight's energy roughly constant as it narrows.
    float shininess = std::exp2(1.0f + 10.0f * (1.0f - roughness));
    float normalisation = (shininess + 8.0f) / 8.0f;

    // Hemisphere ambient: sky from above, warm bounce from the floor.
    float skyWeight = 0.5f + 0.5f * n.y;
    glm::vec3 ambient =
        glm::mix(glm::vec3(0.05f, 0.045f, 0.04f), glm::vec3(0.16f, 0.17f, 0.19f), skyWeight);
    glm::vec3 color = diffuse * ambient * visibility;
    glm::vec3 direct(0.0f);
    const glm::vec3 toViewer{0.0f, 0.0f, 1.0f};
    for (const Light& light : lights()) {
      float lambert = glm::dot(n, light.direction);
      if (lambert <= 0.0f)
        continue;
      glm::vec3 half = glm::normalize(light.direction + toViewer);
      float specular = normalisation * std::pow(std::max(0.0f, glm::dot(n, half)), shininess);
      direct += (diffuse + f0 * specular) * light.color * lambert;
    }
    // Occlusion dims direct light by half as much: a crease is shadowed, not black.
    color += direct * (0.5f + 0.5f * visibility);
    if (backFacing)
      color *= 0.8f; // the inside of a garment reads darker than its outside
    return {toneMap(color.x), toneMap(color.y), toneMap(color.z)};
  }

  const Scene& scene_;
  const View* view_ = nullptr;
  const std::vector<glm::vec3>* screen_ = nullptr;
  const PreviewOptions& options_;
  float creaseDepth_;
  float occlusionRadius_;
  int occlusionSamples_;
  std::array<uint8_t, 4> backgroundBytes_;
  DepthBuffer opaque_, body_;
};

} // namespace

PreviewImage renderPreview(const ExportScene& input, const PreviewOptions& options) {
  checkOptions(input, options);
  Scene scene = flattenScene(input, options);
  // Framed on the vertices that triangles use (the body's included even when hidden, so a
  // translucent and a solid preview of one scene line up).
  Bounds bounds;
  for (uint32_t index : scene.indices)
    bounds.extend(scene.positions[index]);

  PreviewImage image;
  image.width = options.width;
  image.height = options.height;
  image.rgba.assign(size_t(options.width) * size_t(options.height) * 4, 0);
  std::array<View, 2> views = makeViews(bounds, options, image.pixelsPerMetre);

  const int ss = options.antialiasing;
  const float k = image.pixelsPerMetre * float(ss);
  const int bandCount = (options.height + kBandPixelRows - 1) / kBandPixelRows;
  float largest =
      bounds.empty() ? 0.0f : std::max({bounds.extent().x, bounds.extent().y, bounds.extent().z});
  float creaseDepth = 0.015f * largest;
  float occlusionRadius = kOcclusionRadius * largest;
  int occlusionSamples =
      options.ambientOcclusion > 0.0f
          ? std::clamp(int(std::lround(occlusionRadius * k)), 0, kMaxOcclusionSamples)
          : 0;
  if (occlusionSamples < 2)
    occlusionSamples = 0; // too small to see

  std::array<std::vector<glm::vec3>, 2> screen;
  std::array<Bins, 2> bins;
  for (int v = 0; v < 2; ++v) {
    screen[v] = projectVertices(scene, views[v], k, options.threads);
    bins[v] = binTriangles(scene, screen[v], kBandPixelRows * ss, std::max(1, occlusionSamples),
                           bandCount, views[v].columns * ss);
  }

  // One renderer (and so one set of band buffers) per worker, each taking the next band of
  // either view until none is left.
  const size_t jobCount = size_t(2 * bandCount);
  std::atomic<size_t> nextJob{0};
  unsigned workers = options.threads ? options.threads : defaultThreadCount();
  parallelFor(std::min<size_t>(workers, jobCount), 1, workers, [&](size_t) {
    BandRenderer renderer(scene, options, creaseDepth, occlusionRadius, occlusionSamples);
    for (size_t job; (job = nextJob.fetch_add(1, std::memory_order_relaxed)) < jobCount;) {
      int v = int(job) / bandCount, band = int(job) % bandCount;
      const Bins& viewBins = bins[v];
      int firstRow = band * kBandPixelRows;
      renderer.render(views[v], screen[v], viewBins.triangles.data() + viewBins.start[size_t(band)],
                      viewBins.start[size_t(band) + 1] - viewBins.start[size_t(band)], firstRow,
                      std::min(kBandPixelRows, options.height - firstRow), image);
    }
  });
  return image;
}

void writePng(const PreviewImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != size_t(image.width) * size_t(image.height) * 4)
    throw InputError(path + ": cannot write a " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " image from " +
                     std::to_string(image.rgba.size()) + " bytes of RGBA");
  // An image that is opaque everywhere is written as RGB: a quarter fewer bytes to compress.
  bool opaque = true;
  for (size_t i = 3; i < image.rgba.size() && opaque; i += 4)
    opaque = image.rgba[i] == 255;
  std::vector<uint8_t> rgb;
  if (opaque) {
    rgb.resize(image.rgba.size() / 4 * 3);
    for (size_t p = 0, n = image.rgba.size() / 4; p < n; ++p)
      for (size_t c = 0; c < 3; ++c)
        rgb[3 * p + c] = image.rgba[4 * p + c];
  }
  int channels = opaque ? 3 : 4;
  const uint8_t* pixels = opaque ? rgb.data() : image.rgba.data();
  writeFileAtomically(path, [&](std::ostream& out) {
    auto append = [](void* context, void* data, int size) {
      static_cast<std::ostream*>(context)->write(static_cast<const char*>(data), size);
    };
    if (!stbi_write_png_to_func(append, &out, image.width, image.height, channels, pixels,
                                image.width * channels))
      throw InputError(path + ": PNG encoding failed");
  });
}

} // namespace gs
