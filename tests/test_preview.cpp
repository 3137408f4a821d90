// The CPU preview: projected areas of analytic shapes against their closed forms, the layout of
// the two views, depth order, colours, double-sided and translucent drawing, the PNG file, and
// every option fault. Coverage is measured as the sum of alpha over a view with a transparent
// background, so partly covered edge pixels count by their fraction.
#include <cmath>
#include <fstream>

#include <catch2/catch.hpp>

#include "error.h"
#include "preview.h"
#include "primitives.h"
#include "test_util.h"

namespace {

using gs::ExportMesh;
using gs::ExportScene;
using gs::PreviewImage;
using gs::PreviewOptions;
using gs::test::TempFolder;

ExportMesh toExport(const gs::TriangleMesh& mesh, glm::vec3 color, const std::string& name) {
  ExportMesh out;
  out.name = name;
  out.positions = mesh.positions;
  out.indices = mesh.indices;
  out.baseColor = {color, 1.0f};
  return out;
}

ExportScene sceneOf(std::vector<ExportMesh> meshes) {
  ExportScene scene;
  scene.meshes = std::move(meshes);
  return scene;
}

const uint8_t* pixel(const PreviewImage& image, int x, int y) {
  return image.rgba.data() + 4 * (size_t(y) * size_t(image.width) + size_t(x));
}

// Sum of alpha (in pixels) over columns [x0, x1).
double coveredPixels(const PreviewImage& image, int x0, int x1) {
  double sum = 0.0;
  for (int y = 0; y < image.height; ++y)
    for (int x = x0; x < x1; ++x)
      sum += pixel(image, x, y)[3] / 255.0;
  return sum;
}

PreviewOptions coverageOptions() {
  PreviewOptions options;
  options.transparentBackground = true;
  options.outline = 0.0f;
  return options;
}

} // namespace

TEST_CASE("preview: a box covers its projected area in both views at one scale", "[preview]") {
  // Box 0.6 wide (x), 1.2 tall (y), 0.4 deep (z): the front view sees 0.6 x 1.2, the side view
  // 0.4 x 1.2. Height limits the scale: (900 - 2 * 0.04 * 600) / 1.2 = 710 pixels per metre.
  ExportScene scene = sceneOf(
      {toExport(gs::makeBox({-0.3f, 0.0f, -0.2f}, {0.3f, 1.2f, 0.2f}), {0.5f, 0.5f, 0.6f}, "box")});
  for (int antialiasing : {1, 2, 3}) {
    CAPTURE(antialiasing);
    PreviewOptions options = coverageOptions();
    options.antialiasing = antialiasing;
    PreviewImage image = gs::renderPreview(scene, options);
    REQUIRE(image.width == 1200);
    REQUIRE(image.height == 900);
    REQUIRE(image.rgba.size() == size_t(1200 * 900 * 4));
    REQUIRE(image.pixelsPerMetre == Approx(710.0f).epsilon(1e-5));
    double k2 = double(image.pixelsPerMetre) * image.pixelsPerMetre;
    // Axis-aligned edges: only the half-pixel rounding of each edge differs, well under 1%.
    CHECK(coveredPixels(image, 0, 600) / k2 == Approx(0.6 * 1.2).epsilon(0.01));
    CHECK(coveredPixels(image, 600, 1200) / k2 == Approx(0.4 * 1.2).epsilon(0.01));
  }
}

TEST_CASE("preview: an icosphere covers pi r^2 and is centred in each view", "[preview]") {
  const float radius = 0.5f;
  ExportScene scene = sceneOf(
      {toExport(gs::makeIcosphere({1.0f, 2.0f, 3.0f}, radius, 4), {0.6f, 0.6f, 0.6f}, "ball")});
  PreviewOptions options = coverageOptions();
  options.width = 640;
  options.height = 300;
  PreviewImage image = gs::renderPreview(scene, options);
  double k = image.pixelsPerMetre;
  // The facets of a 4-times subdivided icosphere lie within 0.2% of the radius; the silhouette
  // polygon's area falls short of the disc by about that much.
  double disc = M_PI * radius * radius * k * k;
  for (int view = 0; view < 2; ++view) {
    CAPTURE(view);
    int x0 = view * 320;
    CHECK(coveredPixels(image, x0, x0 + 320) == Approx(disc).epsilon(0.02));
    // Centroid of coverage at the view's centre, and no pinholes inside the disc.
    double sx = 0.0, sy = 0.0, sw = 0.0;
    int holes = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = x0; x < x0 + 320; ++x) {
        double w = pixel(image, x, y)[3] / 255.0;
        sx += w * (x + 0.5);
        sy += w * (y + 0.5);
        sw += w;
        double dx = x + 0.5 - (x0 + 160), dy = y + 0.5 - 150;
        if (std::sqrt(dx * dx + dy * dy) < 0.95 * radius * k && pixel(image, x, y)[3] != 255)
          ++holes;
      }
    CHECK(sx / sw == Approx(x0 + 160).margin(0.5));
    CHECK(sy / sw == Approx(150).margin(0.5));
    CHECK(holes == 0);
  }
}

TEST_CASE("preview: background where nothing is, and a red mesh renders red", "[preview]") {
  // A red box, small in the middle of each view; blue background.
  ExportScene scene = sceneOf({toExport(gs::makeBox({-0.1f, -0.1f, -0.1f}, {0.1f, 0.1f, 0.1f}),
                                        {0.8f, 0.04f, 0.04f}, "red")});
  PreviewOptions options;
  options.width = 400;
  options.height = 200;
  options.margin = 0.3f;
  options.background = {0.0f, 0.0f, 1.0f};
  PreviewImage image = gs::renderPreview(scene, options);
  for (int x : {0, 10, 199, 200, 210, 399})
    for (int y : {0, 10, 189, 199}) {
      CAPTURE(x, y);
      const uint8_t* p = pixel(image, x, y);
      CHECK((p[0] == 0 && p[1] == 0 && p[2] == 255 && p[3] == 255));
    }
  for (int x : {100, 300}) {
    CAPTURE(x);
    const uint8_t* p = pixel(image, x, 100);
    CHECK(p[3] == 255);
    CHECK(p[0] > 100);
    // sRGB: a linear 0.04 against 0.8 is 56 against 231 before lighting.
    CHECK(p[0] > p[1] + 100);
    CHECK(p[0] > p[2] + 100);
  }
}

TEST_CASE("preview: the nearer mesh hides the farther one in each view", "[preview]") {
  // A big green box and a small red box in front of it (+Z) and to its left (+X): the front view
  // sees red at the centre, the side view (from +X) sees red too; moved behind (-Z, -X), green.
  ExportMesh big = toExport(gs::makeBox({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}),
                            {0.05f, 0.7f, 0.05f}, "green");
  for (float side : {1.0f, -1.0f}) {
    CAPTURE(side);
    glm::vec3 centre(0.4f * side, 0.0f, 0.4f * side);
    ExportMesh small =
        toExport(gs::makeBox(centre - 0.2f, centre + 0.2f), {0.8f, 0.04f, 0.04f}, "red");
    PreviewOptions options;
    options.width = 400;
    options.height = 200;
    PreviewImage image = gs::renderPreview(sceneOf({big, small}), options);
    float k = image.pixelsPerMetre;
    // Bounds span [-0.5, 0.6] or [-0.6, 0.5] on x and z; the small box's centre sits 0.35 m
    // from the bounds' centre, towards +x (front view) or towards -z, i.e. left (side view).
    int frontX = int(100 + 0.35f * side * k), sideX = int(300 - 0.35f * side * k);
    for (int x : {frontX, sideX}) {
      CAPTURE(x);
      const uint8_t* p = pixel(image, x, 100);
      if (side > 0)
        CHECK((p[0] > 2 * p[1]));
      else
        CHECK((p[1] > 2 * p[0]));
    }
  }
}

TEST_CASE("preview: an open sheet is lit from both sides", "[preview]") {
  // One quad in the plane z = 0. Wound to face +Z it shows its front to the front view; wound the
  // other way it shows its back, which is still lit (flipped normal), only a little darker.
  auto quad = [](bool facingViewer) {
    ExportMesh mesh;
    mesh.name = "sheet";
    mesh.positions = {
        {-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, 0.5f, 0.0f}};
    mesh.indices = facingViewer ? std::vector<uint32_t>{0, 1, 2, 0, 2, 3}
                                : std::vector<uint32_t>{0, 2, 1, 0, 3, 2};
    mesh.baseColor = {0.7f, 0.7f, 0.7f, 1.0f};
    return mesh;
  };
  PreviewOptions options;
  options.width = 400;
  options.height = 200;
  options.background = {0.0f, 0.0f, 0.0f};
  PreviewImage front = gs::renderPreview(sceneOf({quad(true)}), options);
  PreviewImage back = gs::renderPreview(sceneOf({quad(false)}), options);
  const uint8_t* f = pixel(front, 100, 100);
  const uint8_t* b = pixel(back, 100, 100);
  CHECK(f[1] > 100);
  CHECK(b[1] > 80);
  CHECK(b[1] < f[1]);
}

TEST_CASE("preview: body solid, translucent or hidden over a garment inside it", "[preview]") {
  ExportMesh body =
      toExport(gs::makeBox({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}), {0.0f, 1.0f, 0.0f}, "body");
  ExportMesh garment = toExport(gs::makeBox({-0.3f, -0.3f, -0.3f}, {0.3f, 0.3f, 0.3f}),
                                {0.0f, 0.0f, 0.9f}, "garment");
  PreviewOptions options;
  options.width = 400;
  options.height = 200;
  options.bodyMesh = 0;
  options.bodyColor = {0.9f, 0.1f, 0.1f};
  auto centre = [&](float alpha) {
    options.bodyAlpha = alpha;
    PreviewImage image = gs::renderPreview(sceneOf({body, garment}), options);
    const uint8_t* p = pixel(image, 100, 100);
    return glm::ivec3(p[0], p[1], p[2]);
  };
  glm::ivec3 solid = centre(1.0f), half = centre(0.5f), hidden = centre(0.0f);
  // Solid: the body in bodyColor (red, not its own green). Hidden: the blue garment.
  // Translucent: a mix of the two.
  CHECK(solid.x > solid.z + 100);
  CHECK(solid.x > solid.y + 100);
  CHECK(hidden.z > hidden.x + 100);
  CHECK(half.x > hidden.x + 20);
  CHECK(half.z > solid.z + 20);
}

TEST_CASE("preview: the image does not depend on the thread count", "[preview]") {
  ExportScene scene = sceneOf(
      {toExport(gs::makeIcosphere({0.0f, 0.0f, 0.0f}, 0.4f, 3), {0.6f, 0.3f, 0.2f}, "ball"),
       toExport(gs::makeBox({0.1f, -0.5f, 0.1f}, {0.5f, 0.2f, 0.6f}), {0.2f, 0.3f, 0.7f}, "box")});
  PreviewOptions options;
  options.width = 301; // odd: the side view is one column wider than the front view
  options.height = 157;
  options.threads = 1;
  PreviewImage one = gs::renderPreview(scene, options);
  options.threads = 3;
  PreviewImage three = gs::renderPreview(scene, options);
  CHECK(one.rgba == three.rgba);
}

TEST_CASE("preview: an empty scene gives the background", "[preview]") {
  PreviewOptions options;
  options.width = 20;
  options.height = 10;
  options.background = {1.0f, 0.0f, 0.0f};
  PreviewImage image = gs::renderPreview(ExportScene{}, options);
  CHECK(image.pixelsPerMetre == 0.0f);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      const uint8_t* p = pixel(image, x, y);
      REQUIRE((p[0] == 255 && p[1] == 0 && p[2] == 0 && p[3] == 255));
    }
}

TEST_CASE("preview: writePng writes a PNG with the image's size", "[preview]") {
  TempFolder folder;
  ExportScene scene = sceneOf(
      {toExport(gs::makeIcosphere({0.0f, 0.0f, 0.0f}, 0.4f, 2), {0.6f, 0.3f, 0.2f}, "ball")});
  PreviewOptions options;
  options.width = 123;
  options.height = 45;
  PreviewImage image = gs::renderPreview(scene, options);
  std::string path = folder.file("preview.png");
  gs::writePng(image, path);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 33);
  CHECK(bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  CHECK(bytes.substr(12, 4) == "IHDR");
  auto bigEndian = [&](size_t at) {
    return uint32_t(uint8_t(bytes[at])) << 24 | uint32_t(uint8_t(bytes[at + 1])) << 16 |
           uint32_t(uint8_t(bytes[at + 2])) << 8 | uint32_t(uint8_t(bytes[at + 3]));
  };
  CHECK(bigEndian(16) == 123);
  CHECK(bigEndian(20) == 45);
  CHECK(int(bytes[24]) == 8); // bit depth
  CHECK(int(bytes[25]) == 2); // colour type RGB: the image is opaque

  // With a transparent background the file keeps its alpha channel.
  options.transparentBackground = true;
  gs::writePng(gs::renderPreview(scene, options), path);
  std::ifstream again(path, std::ios::binary);
  std::string header(26, '\0');
  again.read(header.data(), 26);
  CHECK(int(header[25]) == 6); // colour type RGBA

  PreviewImage broken = image;
  broken.rgba.pop_back();
  CHECK_THROWS_AS(gs::writePng(broken, folder.file("broken.png")), gs::InputError);
  CHECK_THROWS_AS(gs::writePng(image, folder.file("missing/folder.png")), gs::InputError);
}

TEST_CASE("preview: bad options and broken meshes are refused", "[preview]") {
  ExportScene scene = sceneOf({toExport(gs::makeBox({-0.1f, -0.1f, -0.1f}, {0.1f, 0.1f, 0.1f}),
                                        {0.5f, 0.5f, 0.5f}, "box")});
  auto refuses = [&](const PreviewOptions& options, const std::string& words) {
    CAPTURE(words);
    CHECK_THROWS_WITH(gs::renderPreview(scene, options), Catch::Contains(words));
    CHECK_THROWS_AS(gs::renderPreview(scene, options), gs::InputError);
  };
  PreviewOptions options;
  options.width = 0;
  refuses(options, "image size 0 x 900");
  options = {};
  options.height = 0;
  refuses(options, "image size 1200 x 0");
  options = {};
  options.width = 20000;
  refuses(options, "image size 20000 x 900");
  options = {};
  options.antialiasing = 0;
  refuses(options, "antialiasing = 0");
  options = {};
  options.antialiasing = 5;
  refuses(options, "antialiasing = 5");
  options = {};
  options.bodyAlpha = 1.5f;
  refuses(options, "bodyAlpha = 1.5");
  options = {};
  options.bodyAlpha = std::nanf("");
  refuses(options, "bodyAlpha = nan");
  options = {};
  options.bodyMesh = 1;
  refuses(options, "bodyMesh = 1");
  options = {};
  options.margin = 0.5f;
  refuses(options, "margin = 0.5");
  options = {};
  options.background = {0.0f, 2.0f, 0.0f};
  refuses(options, "background = 2");

  ExportScene broken = scene;
  broken.meshes[0].indices[4] = 99;
  CHECK_THROWS_WITH(gs::renderPreview(broken), Catch::Contains("mesh 0 'box': index 99"));
  broken = scene;
  broken.meshes[0].positions[2].y = std::nanf("");
  CHECK_THROWS_WITH(gs::renderPreview(broken), Catch::Contains("vertex 2 has a non-finite"));
  broken = scene;
  broken.meshes[0].normals.resize(3);
  CHECK_THROWS_WITH(gs::renderPreview(broken), Catch::Contains("3 normals for 8 positions"));
}

TEST_CASE("preview: samples on shared edges and corners are never lost", "[preview]") {
  // A 1 m sheet framed exactly by a 370-pixel view (margin 0) at 1 sample per pixel, so sample
  // x = 370 * x and y = 370 * (1 - y). Inside the border its grid lines run a thousandth of a
  // sample past sample centres: every corner and edge of the interior triangles sits on a sample
  // once snapped to the rasteriser's fixed point, where only the tie-breaking rule decides which
  // triangle owns it. With the bounding boxes taken from the unsnapped floats, whole rows and
  // columns went missing.
  std::vector<float> lines{0.0f};
  for (int i = 0; i < 185; ++i)
    lines.push_back((2.0f * float(i) + 0.5f + 0.001f) / 370.0f);
  lines.push_back(1.0f);
  const uint32_t n = uint32_t(lines.size());
  ExportMesh sheet;
  sheet.name = "sheet";
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i)
      sheet.positions.push_back({lines[i], 1.0f - lines[j], 0.0f});
  for (uint32_t j = 0; j + 1 < n; ++j)
    for (uint32_t i = 0; i + 1 < n; ++i) {
      uint32_t v = j * n + i, right = v + 1, down = v + n;
      // Alternate the diagonal so that edges run both ways.
      if ((i + j) % 2 == 0)
        sheet.indices.insert(sheet.indices.end(), {v, down, down + 1, v, down + 1, right});
      else
        sheet.indices.insert(sheet.indices.end(), {v, down, right, right, down, down + 1});
    }
  PreviewOptions options = coverageOptions();
  options.width = 740;
  options.height = 370;
  options.margin = 0.0f;
  options.antialiasing = 1;
  PreviewImage image = gs::renderPreview(sceneOf({sheet}), options);
  REQUIRE(image.pixelsPerMetre == Approx(370.0f));
  int holes = 0;
  for (int y = 0; y < 370; ++y)
    for (int x = 0; x < 370; ++x)
      if (pixel(image, x, y)[3] != 255)
        ++holes;
  CHECK(holes == 0);
}

TEST_CASE("preview: ambient occlusion darkens creases but never a convex surface", "[preview]") {
  PreviewOptions options;
  options.width = 600;
  options.height = 300;
  options.outline = 0.0f;
  auto render = [&](const ExportScene& scene, float strength) {
    options.ambientOcclusion = strength;
    return gs::renderPreview(scene, options);
  };
  // A convex ball: every tap lies behind its tangent plane, so occlusion changes nothing.
  ExportScene ball = sceneOf(
      {toExport(gs::makeIcosphere({0.0f, 0.0f, 0.0f}, 0.5f, 3), {0.6f, 0.6f, 0.6f}, "ball")});
  CHECK(render(ball, 0.0f).rgba == render(ball, 1.0f).rgba);

  // A box standing 8 cm out of a 2 m wall (z = 0, facing the front view): the wall just beside
  // the box is darker with occlusion (radius 0.025 * 2 m = 5 cm; occluders more than 4 radii in
  // front fade out), the wall far from it is not.
  ExportMesh wall;
  wall.name = "wall";
  wall.positions = {
      {-1.0f, -1.0f, 0.0f}, {1.0f, -1.0f, 0.0f}, {1.0f, 1.0f, 0.0f}, {-1.0f, 1.0f, 0.0f}};
  wall.indices = {0, 1, 2, 0, 2, 3};
  ExportScene crease =
      sceneOf({wall, toExport(gs::makeBox({-0.2f, -0.2f, 0.0f}, {0.2f, 0.2f, 0.08f}),
                              {0.6f, 0.6f, 0.6f}, "box")});
  PreviewImage off = render(crease, 0.0f), on = render(crease, 1.0f);
  float k = on.pixelsPerMetre;
  int besideBox = int(150 + 0.22f * k), farAway = int(150 + 0.8f * k);
  CAPTURE(k, besideBox, farAway);
  CHECK(int(pixel(on, besideBox, 150)[1]) < int(pixel(off, besideBox, 150)[1]) - 5);
  CHECK(pixel(on, farAway, 150)[1] == pixel(off, farAway, 150)[1]);
}
