// The viewer's session (viewer/session.h) driven directly, without a window: a garment's display
// mesh reaches the screen before its full mesh, which the worker makes next and which export
// waits for; edits and undos while a full mesh is still being made never leave a layer without
// one (waitIdle returns, with the garment of the document's strokes); profile strokes follow the
// pen; and layers interleaved (profile, outline, profile) never cut into those beneath.
#include <catch2/catch.hpp>

#include "layers.h"
#include "mannequin.h"
#include "session.h"
#include "test_util.h"

using namespace gs;
using namespace gs::viewer;

namespace {

SessionOptions smallOptions() {
  SessionOptions options;
  options.solver.field.voxel = 0.015f;
  options.garment.panel.pixel = 0.004f;
  options.displayTriangles = 3000;
  return options;
}

const Sketch& skirt() {
  static Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  return sketch;
}

// The skirt's garment triangles as the engine builds it alone, with the session's options.
size_t engineTriangles() {
  static size_t triangles = [] {
    SessionOptions options = smallOptions();
    Body body = buildMannequin();
    OutlineSolver solver(body.mesh, options.solver);
    return buildOutlineGarment(solver, skirt(), nullptr, options.garment, "skirt")
        .mesh.triangleCount();
  }();
  return triangles;
}

void drawSkirt(Session& session) {
  for (const Polyline2& stroke : skirt().front.strokes)
    session.addStroke(stroke);
}

// Polls until the current edit is shown; returns whether the full mesh was still being made.
bool pollUntilShown(Session& session) {
  for (int i = 0; i < 2000 && !session.shown(); ++i) {
    session.waitForResult(Clock::now() + std::chrono::milliseconds(50));
    session.poll();
  }
  REQUIRE(session.shown());
  return session.busy();
}

} // namespace

TEST_CASE("session: the display mesh is shown first, the full mesh follows and is exported") {
  test::TempFolder folder;
  Session session(buildMannequin(), smallOptions(), nullptr);
  drawSkirt(session);
  bool meshing = pollUntilShown(session);
  const LayerView& view = session.view(0);
  REQUIRE(view.display);
  CHECK(view.display->mesh.triangleCount() <= 3000);
  CHECK(view.display->stride >= 2);
  CHECK(view.meshPending == meshing);
  if (meshing)
    CHECK(session.triangleCount() == 0); // no full mesh yet, and no older one counted
  CHECK(view.drawn != 0);
  const uint64_t drawn = view.drawn, version = session.garmentVersion();
  session.framePresented();
  session.waitIdle();
  CHECK(!session.busy());
  CHECK(!view.meshPending);
  REQUIRE(view.garment);
  // The full mesh arriving behind the display mesh changes what the status line counts, not
  // what is drawn: the window does not upload the layer's mesh again.
  if (meshing)
    CHECK(session.garmentVersion() != version);
  CHECK(view.drawn == drawn);
  CHECK(session.triangleCount() == engineTriangles());
  CHECK(view.garment->exportMesh.positions.size() >= view.garment->mesh.positions.size());
  session.exportGarment(folder.file("skirt.glb"), false, false);
  CHECK(loadBody(folder.file("skirt.glb")).mesh.triangleCount() == engineTriangles());
}

TEST_CASE("session: edits and undos while a full mesh is made end with the document's garment") {
  Session session(buildMannequin(), smallOptions(), nullptr);
  drawSkirt(session);
  pollUntilShown(session);
  // An open stroke off the body (the outline no longer closes), then undone: back to the
  // skirt's content, whose full mesh may or may not have been published meanwhile.
  session.addStroke({{1.5f, 1.5f}, {1.6f, 1.6f}});
  CHECK(!session.view(0).meshPending);
  session.undo();
  session.waitIdle();
  REQUIRE(session.view(0).garment);
  CHECK(!session.view(0).meshPending);
  CHECK(session.triangleCount() == engineTriangles());

  // A stroke undone before the first result of the skirt arrives, then a pixel change.
  session.undo();
  session.redo();
  session.setPixel(0.005f);
  session.setPixel(0.004f);
  session.waitIdle();
  REQUIRE(session.view(0).garment);
  CHECK(session.triangleCount() == engineTriangles());
}

TEST_CASE("session: without display meshes the garment is shown whole") {
  SessionOptions options = smallOptions();
  options.displayTriangles = 0;
  Session session(buildMannequin(), options, nullptr);
  drawSkirt(session);
  CHECK(!pollUntilShown(session));
  CHECK(!session.view(0).display);
  REQUIRE(session.view(0).garment);
  CHECK(session.view(0).drawn != 0);
  CHECK(session.triangleCount() == engineTriangles());
}

TEST_CASE("session: the worker's warm-up garment leaves no trace") {
  // The box garment built before the first job (SessionOptions::warmUp) is neither shown nor
  // kept: the skirt drawn at once (its job waits for the warm-up) and after it is the engine's,
  // shown and exported whole, with no other layer or garment.
  SessionOptions options = smallOptions();
  options.warmUp = true;
  Session session(buildMannequin(), options, nullptr);
  drawSkirt(session);
  pollUntilShown(session);
  session.waitIdle();
  session.poll();
  CHECK(session.layers().size() == 1);
  REQUIRE(session.view(0).garment);
  CHECK(session.triangleCount() == engineTriangles());
  session.undo();
  session.waitIdle();
  session.poll();
  CHECK(!session.hasGarment());
  session.redo();
  pollUntilShown(session);
  session.waitIdle();
  session.poll();
  CHECK(session.triangleCount() == engineTriangles());
}

TEST_CASE("session: a profile stroke being drawn regenerates live, not as an edit") {
  SessionOptions options = smallOptions();
  options.solver.field.voxel = 0.02f;
  Session session(buildMannequin(), options, nullptr);
  REQUIRE(session.axes());
  REQUIRE(session.addLayer(LayerKind::Profile));
  size_t profile = session.activeIndex();
  uint64_t document = session.documentVersion();
  bool undoable = session.canUndo();
  std::vector<ProfilePoint> drawn = {{0.46f, 0.03f}, {0.6f, 0.025f}};
  CHECK(!session.previewProfileStroke(AxisId::Body, {{0.46f, 0.03f}})); // one point: not yet
  REQUIRE(session.previewProfileStroke(AxisId::Body, drawn));
  session.waitIdle();
  REQUIRE(session.view(profile).profile);
  size_t twoPoints = session.view(profile).profile->mesh.triangleCount();
  CHECK(twoPoints > 0);
  drawn.push_back({0.8f, 0.02f});
  drawn.push_back({0.845f, 0.012f});
  REQUIRE(session.previewProfileStroke(AxisId::Body, drawn));
  session.waitIdle();
  REQUIRE(session.view(profile).profile);
  size_t preview = session.view(profile).profile->mesh.triangleCount();
  CHECK(preview > twoPoints); // the longer stroke reaches further down the body
  CHECK(session.documentVersion() == document);
  CHECK(session.canUndo() == undoable);
  CHECK(session.layers()[profile].empty());

  // The pen lifts: the same stroke, now the layer's, builds the same garment.
  REQUIRE(session.addProfileStroke(AxisId::Body, drawn));
  session.waitIdle();
  CHECK(session.documentVersion() == document + 1);
  REQUIRE(session.view(profile).profile);
  CHECK(session.view(profile).profile->mesh.triangleCount() == preview);

  // A preview given up leaves the layer as it was.
  REQUIRE(session.previewProfileStroke(AxisId::Body, {{0.1f, 0.05f}, {0.3f, 0.06f}}));
  session.endProfilePreview();
  session.waitIdle();
  REQUIRE(session.view(profile).profile);
  CHECK(session.view(profile).profile->mesh.triangleCount() == preview);

  // Redrawn over the waist, tighter: the stroke is cut around the new one (the garment's extent
  // along the axis stays), previewed and then kept as one undoable edit.
  const std::vector<ProfilePoint> waist = {{0.58f, 0.008f}, {0.66f, 0.008f}};
  REQUIRE(session.previewProfileStroke(AxisId::Body, waist));
  session.waitIdle();
  CHECK(session.layers()[profile].profile[int(AxisId::Body)].size() == 1); // a preview only
  REQUIRE(session.addProfileStroke(AxisId::Body, waist));
  CHECK(session.status().find("body redrawn over t = 0.58..0.66 (3 strokes)") != std::string::npos);
  const std::vector<ProfileStroke>& body = session.layers()[profile].profile[int(AxisId::Body)];
  REQUIRE(body.size() == 3);
  CHECK(body[0].front().t == 0.46f);
  CHECK(body[0].back().t == 0.58f);
  CHECK(body[1].front().t == 0.66f);
  CHECK(body[1].back().t == 0.845f);
  session.waitIdle();
  REQUIRE(session.view(profile).profile);
  const TriangleMesh& redrawn = session.view(profile).profile->mesh;
  CHECK(redrawn.triangleCount() > 0);
  // Added instead (Shift in the viewer): beside the strokes, the larger d winning.
  REQUIRE(session.addProfileStroke(AxisId::Body, {{0.7f, 0.001f}, {0.75f, 0.001f}},
                                   ProfileStrokeMode::Add));
  CHECK(session.layers()[profile].profile[int(AxisId::Body)].size() == 4);
  session.undo();
  session.undo();
  REQUIRE(session.layers()[profile].profile[int(AxisId::Body)].size() == 1);
  CHECK(session.layers()[profile].profile[int(AxisId::Body)][0].size() == drawn.size());
}

TEST_CASE("session: a profile layer above an outline layer between profile layers encloses it") {
  // Profile top, outline skirt over it, profile coat over both: the profile layers are two runs
  // (one Design each), the coat's over the ground of the top and the skirt.
  SessionOptions options = smallOptions();
  options.displayTriangles = 0;
  Session session(buildMannequin(), options, nullptr);
  REQUIRE(session.axes());
  REQUIRE(session.addLayer(LayerKind::Profile)); // above the outline layer
  session.moveLayer(-1);                         // beneath it
  REQUIRE(session.addProfileStroke(AxisId::Body, {{0.55f, 0.02f}, {0.8f, 0.015f}}));
  session.selectLayer(1);
  REQUIRE(session.active().kind == LayerKind::Outline);
  drawSkirt(session);
  REQUIRE(session.addLayer(LayerKind::Profile));
  REQUIRE(session.activeIndex() == 2);
  std::vector<ProfilePoint> coat = {{0.3f, 0.03f}, {0.6f, 0.03f}, {0.82f, 0.02f}};
  REQUIRE(session.addProfileStroke(AxisId::Body, coat));
  session.waitIdle();
  REQUIRE(session.view(0).profile);
  REQUIRE(session.view(1).garment);
  REQUIRE(session.view(2).profile);
  const TriangleMesh& skirtMesh = session.view(1).garment->mesh;
  // The skirt fits over the top (the gap to within the 15 mm field's interpolation), and the
  // coat over the skirt by at least half the gap.
  CHECK(lowestSolidDistance(session.view(0).profile->mesh, skirtMesh, 0.003f) > 0.0f);
  float coatOverSkirt = lowestSolidDistance(skirtMesh, session.view(2).profile->mesh, 0.003f);
  CAPTURE(coatOverSkirt);
  CHECK(coatOverSkirt >= 0.5f * kLayerGap);
  // The coat alone (on the body) cuts into the skirt's flare: the check above can fail.
  Design alone;
  alone.garments.resize(1);
  alone.garments[0].strokes[int(AxisId::Body)] = {makeFunctionOfT(coat, "coat")};
  Body body = buildMannequin();
  OutlineSolver bodySolver(body.mesh, options.solver);
  ProfileSolver solver(bodySolver.field());
  std::vector<ProfileGarment> bare;
  solver.build(*session.axes(), alone, "coat", bare);
  CHECK(lowestSolidDistance(skirtMesh, bare[0].mesh, 0.003f) < 0.0f);
}
