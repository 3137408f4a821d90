// Sketch files (engine/sketch.h, docs/sketch-format.md): every fault named, round trips exact;
// and the Outline's data model: joining stroke ends, corners becoming breakpoints, closure and
// self-crossing detection, direct edits and their refusals.
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "sketch.h"
#include "test_util.h"

using namespace gs;

using gs::test::pen;

namespace {

constexpr float kPi = 3.14159265358979f;

Polyline2 circle(glm::vec2 centre, float radius, int n) {
  Polyline2 out;
  for (int i = 0; i <= n; ++i) {
    float a = 2.0f * kPi * float(i) / float(n);
    out.push_back(centre + radius * glm::vec2(std::cos(a), std::sin(a)));
  }
  return out;
}

const char* kHeader = R"("format": "garmentsketch-sketch", "version": 1)";

// A sketch file with the given front strokes JSON and extra top-level fields.
std::string withFront(const std::string& strokes, const std::string& extra = "") {
  return std::string("{") + kHeader + R"(, "front": {"strokes": )" + strokes + "}" + extra + "}";
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Files.

TEST_CASE("sketch: a minimal file and a full one read as written") {
  Sketch minimal = parseSketch(withFront("[[[0, 0], [0.1, 0.2]]]"), "skirt.json");
  CHECK(minimal.name.empty());
  REQUIRE(minimal.front.strokes.size() == 1);
  CHECK(minimal.front.strokes[0] == Polyline2{{0, 0}, {0.1f, 0.2f}});
  CHECK(!minimal.back);
  CHECK(minimal.settings.joinDistance == 0.01f);

  Sketch full = parseSketch(R"({"format": "garmentsketch-sketch", "version": 1, "name": "skirt",
    "units": "m", "front": {"strokes": [[[0, 0], [1, 0]], [[1, 0], [1, 1], [0, 1]]]},
    "back": {"strokes": [[[-0.2, 1.0], [0.2, 1.0]]]},
    "settings": {"join_distance": 0.02, "corner_angle_degrees": 60}})",
                            "skirt.json");
  CHECK(full.name == "skirt");
  CHECK(full.front.strokes.size() == 2);
  REQUIRE(full.back);
  CHECK(full.back->strokes[0][0] == glm::vec2(-0.2f, 1.0f));
  CHECK(full.settings.joinDistance == 0.02f);
  CHECK(full.settings.cornerAngleDegrees == 60.0f);
  OutlineOptions options = outlineOptions(full.settings);
  CHECK(options.joinDistance == 0.02f);
  CHECK(options.corners.minAngleDegrees == 60.0f);
}

TEST_CASE("sketch: every fault is refused with a message naming it") {
  struct Case {
    std::string text, message;
  };
  std::vector<Case> cases{
      {"not json", "skirt.json: not valid JSON: "},
      {"{\"format\": ", "skirt.json: not valid JSON: "},
      {"[1, 2]", "skirt.json: the top level is an array, expected an object"},
      {R"({"version": 1, "front": {"strokes": []}})", "skirt.json: missing field \"format\""},
      {R"({"format": "mesh", "version": 1, "front": {"strokes": []}})",
       "skirt.json: format \"mesh\" is not \"garmentsketch-sketch\""},
      {R"({"format": "garmentsketch-sketch", "front": {"strokes": []}})",
       "skirt.json: missing field \"version\""},
      {R"({"format": "garmentsketch-sketch", "version": 2, "front": {"strokes": []}})",
       "skirt.json: version 2 is not supported (this build reads 1)"},
      {R"({"format": "garmentsketch-sketch", "version": "1", "front": {"strokes": []}})",
       "skirt.json: version \"1\" is not an integer"},
      {std::string("{") + kHeader + "}", "skirt.json: missing field \"front\""},
      {std::string("{") + kHeader + R"(, "front": {}})",
       "skirt.json: front: missing field \"strokes\""},
      {std::string("{") + kHeader + R"(, "front": []})",
       "skirt.json: front is an array, expected an object with \"strokes\""},
      {withFront("{}"), "skirt.json: front: strokes is an object, expected an array"},
      {withFront("[[[0, 0], [1, 0]], [], [[0, 0]]]"), "skirt.json: front stroke 1 is empty"},
      {withFront("[[[0, 0]]]"),
       "skirt.json: front stroke 0 has a single point; a stroke needs at least 2"},
      {withFront("[[[0, 0], 5]]"),
       "skirt.json: front stroke 0, point 1 is a number, expected [x, y]"},
      {withFront("[[[0, 0], [1, 2, 3]]]"),
       "skirt.json: front stroke 0, point 1 has 3 values, expected 2 (x, y)"},
      {withFront(R"([[[0, 0], ["1", 2]]])"),
       "skirt.json: front stroke 0, point 1: x is a string, expected a number"},
      {withFront("[[[0, 0], [1, null]]]"), "skirt.json: front stroke 0, point 1: y is null"},
      {withFront("[[[0, 0], [1, NaN]]]"), "skirt.json: not valid JSON: "},
      {withFront("[[[0, 0], [1e400, 0]]]"), "skirt.json: not valid JSON: number overflow"},
      {withFront("[[[0, 0], [1, 1e30]]]"),
       "skirt.json: front stroke 0, point 1: y = 1e+30 is outside +-100 m"},
      {withFront("[[[0, 0], [-250, 0]]]"),
       "skirt.json: front stroke 0, point 1: x = -250 is outside +-100 m"},
      {withFront("[[[0.5, 0.5], [0.5, 0.5]]]"),
       "skirt.json: front stroke 0 has zero length (all 2 points coincide)"},
      {withFront("[]", R"(, "setings": {})"),
       "skirt.json: unknown field \"setings\" (expected format, version, name, units, front, "
       "back, settings)"},
      {withFront("[]", R"(, "units": "mm")"), "skirt.json: units \"mm\" are not supported"},
      {withFront("[]", R"(, "name": 3)"), "skirt.json: name is a number, expected a string"},
      {withFront("[]", R"(, "settings": {"join_distance": 0.5})"),
       "skirt.json: settings: join_distance = 0.5 m is outside (0, 0.1] m"},
      {withFront("[]", R"(, "settings": {"corner_angle_degrees": "sharp"})"),
       "skirt.json: settings: corner_angle_degrees is a string, expected a number"},
      {withFront("[]", R"(, "settings": {"corner_threshold": 3})"),
       "skirt.json: settings: unknown field \"corner_threshold\""},
      {withFront("[]", R"(, "back": {"strokes": [[[0, 0], [0, 1], true]]})"),
       "skirt.json: back stroke 0, point 2 is a boolean, expected [x, y]"},
      {std::string(100000, '[') + std::string(100000, ']'),
       "skirt.json: JSON nests arrays and objects deeper than 16 levels (at byte"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.text.substr(0, 200));
    CHECK_THROWS_AS(parseSketch(c.text, "skirt.json"), InputError);
    CHECK_THROWS_WITH(parseSketch(c.text, "skirt.json"), Catch::StartsWith(c.message));
  }
}

TEST_CASE("sketch: size limits are enforced before anything large is built") {
  std::string points = "[[0, 0]";
  for (size_t i = 1; i <= SketchLimits::kMaxPointsPerStroke; ++i)
    points += ", [0, 1]";
  points += "]";
  CHECK_THROWS_WITH(parseSketch(withFront("[" + points + "]"), "big.json"),
                    "big.json: front stroke 0 has 100001 points; the limit is 100000");
  // More strokes than a view may hold: refused by count, before the strokes are checked.
  std::string strokes = "[[0, 0], [0, 1]]";
  for (size_t i = 1; i <= SketchLimits::kMaxStrokes; ++i)
    strokes.append(", [[0, 0], [0, 1]]");
  CHECK_THROWS_WITH(parseSketch(withFront("[" + strokes + "]"), "many.json"),
                    "many.json: front view has 10001 strokes; the limit is 10000");
}

TEST_CASE("sketch: the writer refuses what the reader would, naming the point") {
  Sketch sketch;
  sketch.name = "skirt";
  for (int s = 0; s < 4; ++s) {
    Polyline2 stroke;
    for (int p = 0; p < 18; ++p)
      stroke.push_back({0.01f * float(p), 0.1f * float(s)});
    sketch.front.strokes.push_back(stroke);
  }
  sketch.front.strokes[3][17].x = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(validateSketch(sketch, "skirt.json"),
                    "skirt.json: front stroke 3, point 17: x = nan");
  CHECK_THROWS_WITH(formatSketch(sketch), "sketch: front stroke 3, point 17: x = nan");
  sketch.front.strokes[3][17].x = std::numeric_limits<float>::infinity();
  CHECK_THROWS_WITH(formatSketch(sketch), "sketch: front stroke 3, point 17: x = inf");
  sketch.front.strokes[3].resize(1);
  CHECK_THROWS_WITH(formatSketch(sketch), Catch::Contains("front stroke 3 has a single point"));
  sketch.front.strokes.pop_back();
  sketch.name = "bad \xff utf-8";
  CHECK_THROWS_WITH(formatSketch(sketch), "sketch: name is not valid UTF-8");
}

TEST_CASE("sketch: files round trip exactly, front and back, through text and disk") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> coordinate(-2.0f, 2.0f);
  std::uniform_int_distribution<int> count(2, 50);
  Sketch sketch;
  sketch.name = "skirt \"front\" \u00e9";
  sketch.settings.joinDistance = 0.0125f;
  sketch.settings.cornerAngleDegrees = 37.5f;
  sketch.back.emplace();
  for (int s = 0; s < 20; ++s) {
    Polyline2 stroke;
    int n = count(rng);
    for (int p = 0; p < n; ++p)
      stroke.push_back({coordinate(rng), coordinate(rng)});
    (s % 3 ? sketch.front : *sketch.back).strokes.push_back(stroke);
  }
  sketch.front.strokes.push_back({{1e-7f, -0.0f}, {99.99999f, -3.4e-5f}}); // awkward floats
  Sketch again = parseSketch(formatSketch(sketch));
  CHECK(again.name == sketch.name);
  CHECK(again.settings.joinDistance == sketch.settings.joinDistance);
  CHECK(again.settings.cornerAngleDegrees == sketch.settings.cornerAngleDegrees);
  CHECK(again.front.strokes == sketch.front.strokes);
  REQUIRE(again.back);
  CHECK(again.back->strokes == sketch.back->strokes);

  test::TempFolder folder;
  std::string path = folder.file("skirt.json");
  writeSketch(sketch, path);
  Sketch fromDisk = readSketch(path);
  CHECK(fromDisk.front.strokes == sketch.front.strokes);
  CHECK(formatSketch(fromDisk) == formatSketch(sketch));
  // An empty sketch round trips too.
  CHECK(parseSketch(formatSketch(Sketch{})).front.strokes.empty());
  CHECK_THROWS_WITH(readSketch(folder.file("missing.json")), Catch::EndsWith(": no such file"));
}

// ---------------------------------------------------------------------------------------------
// The outline.

TEST_CASE("outline: a stroke starting within the join distance of a chain end joins it") {
  Outline outline;
  outline.addStroke(pen({{0, 0}, {0.2f, 0}}));
  // 5.8 mm from the end (0.2, 0): joins; the breakpoint is shared.
  EditResult r = outline.addStroke(pen({{0.205f, 0.003f}, {0.2f, 0.2f}}));
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  CHECK(r.breakpointsAdded.size() == 1); // only the new far end
  CHECK(outline.breakpoints().size() == 3);
  REQUIRE(outline.chains().size() == 1);
  const Segment* second = outline.segment(r.segmentsAdded.front());
  REQUIRE(second);
  CHECK(second->points.front() == glm::vec2(0.2f, 0));
  CHECK(outline.breakpoint(second->start)->segments.size() == 2);
  CHECK(!outline.isClosed());
}

TEST_CASE("outline: a stroke ending within the join distance joins; farther ones do not") {
  Outline outline;
  outline.addStroke(pen({{0, 0}, {0.2f, 0}}));
  EditResult r = outline.addStroke(pen({{-0.1f, 0.1f}, {-0.004f, 0.006f}})); // ends 7 mm away
  CHECK(r.breakpointsAdded.size() == 1);
  CHECK(outline.chains().size() == 1);
  // 15 mm from the far end: a separate chain with its own breakpoints.
  r = outline.addStroke(pen({{0.215f, 0}, {0.4f, 0}}));
  CHECK(r.breakpointsAdded.size() == 2);
  CHECK(outline.chains().size() == 2);
  // With a 2 cm join distance the same stroke joins.
  OutlineOptions wide;
  wide.joinDistance = 0.02f;
  Outline loose(wide);
  loose.addStroke(pen({{0, 0}, {0.2f, 0}}));
  loose.addStroke(pen({{0.215f, 0}, {0.4f, 0.1f}}));
  CHECK(loose.chains().size() == 1);
}

TEST_CASE("outline: four strokes that meet close into a counter-clockwise outline") {
  for (bool clockwise : {false, true}) {
    CAPTURE(clockwise);
    Polyline2 corners{{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}};
    if (clockwise)
      std::reverse(corners.begin(), corners.end());
    Outline outline;
    for (int i = 0; i < 4; ++i) {
      glm::vec2 a = corners[size_t(i)], b = corners[size_t(i + 1) % 4];
      // Each stroke starts and ends a few millimetres off the corner.
      outline.addStroke(pen({a + glm::vec2(0.003f, -0.002f), b + glm::vec2(-0.002f, 0.004f)}));
      CHECK(outline.isClosed() == (i == 3));
    }
    CHECK(outline.breakpoints().size() == 4);
    CHECK(outline.crossings().empty());
    std::optional<ClosedOutline> closed = outline.closedOutline();
    REQUIRE(closed);
    CHECK(closed->segments.size() == 4);
    CHECK(closed->area == Approx(0.09f).epsilon(0.05));
    // Counter-clockwise whichever way it was drawn, and consistent with its indices.
    double twice = 0.0;
    for (size_t i = 0, j = closed->points.size() - 1; i < closed->points.size(); j = i++)
      twice += double(closed->points[j].x) * closed->points[i].y -
               double(closed->points[i].x) * closed->points[j].y;
    CHECK(twice > 0.0);
    for (size_t i = 0; i < closed->breakpoints.size(); ++i)
      CHECK(closed->points[closed->breakpointIndices[i]] ==
            outline.breakpoint(closed->breakpoints[i])->position);
  }
}

TEST_CASE("outline: one closed stroke becomes segments between its corners") {
  Outline square;
  square.addStroke(pen({{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}, {0.002f, 0.004f}}));
  CHECK(square.segments().size() == 4);
  CHECK(square.breakpoints().size() == 4);
  CHECK(square.isClosed());
  for (const auto& [id, b] : square.breakpoints()) {
    bool atCorner = false;
    for (glm::vec2 c : Polyline2{{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}})
      atCorner = atCorner || glm::distance(c, b.position) < 0.005f;
    CHECK(atCorner);
  }
  // A circle has no corner: one segment from its only breakpoint back to it.
  Outline ring;
  ring.addStroke(circle({1, 1}, 0.1f, 100));
  REQUIRE(ring.segments().size() == 1);
  const Segment& loop = ring.segments().begin()->second;
  CHECK(loop.start == loop.end);
  CHECK(ring.isClosed());
  CHECK(ring.closedOutline()->area == Approx(kPi * 0.01f).epsilon(0.01));
}

TEST_CASE("outline: jitter at corners and joins leaves no fishtail crossings") {
  // +-2 mm jitter on a pen sampling every 3 mm: the pieces meeting at a corner or a join can
  // cross next to it (with libstdc++'s generator, seed 86 does for the one-stroke square and 51
  // for the four strokes); the outline must still close.
  auto shake = [](Polyline2 points, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> noise(-0.002f, 0.002f);
    for (glm::vec2& p : points)
      p += glm::vec2(noise(rng), noise(rng));
    return points;
  };
  for (unsigned seed = 1; seed <= 200; ++seed) {
    CAPTURE(seed);
    Outline one;
    one.addStroke(shake(pen({{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}, {0, 0.004f}}), seed));
    CHECK(one.segments().size() == 4);
    CHECK(one.crossings().empty());
    CHECK(one.isClosed());
    Outline four;
    four.addStroke(shake(pen({{0, 0}, {0.3f, 0}}), seed));
    four.addStroke(shake(pen({{0.3f, 0}, {0.3f, 0.3f}}), seed + 1000));
    EditResult third = four.addStroke(shake(pen({{0.3f, 0.3f}, {0, 0.3f}}), seed + 2000));
    for (SegmentId id : third.segmentsModified) // a hook of the right side cut at the join
      CHECK(four.segment(id));
    four.addStroke(shake(pen({{0, 0.3f}, {0, 0}}), seed + 3000));
    CHECK(four.segments().size() == 4);
    CHECK(four.crossings().empty());
    CHECK(four.isClosed());
  }
}

TEST_CASE("outline: self-crossings are found and reported by segment") {
  // A figure eight drawn as one closed stroke: not a simple closed curve.
  Outline eight;
  Polyline2 figure;
  for (int i = 0; i <= 160; ++i) {
    float t = 2.0f * kPi * float(i) / 160.0f + 0.3f;
    figure.push_back(0.1f * glm::vec2(std::sin(t), std::sin(t) * std::cos(t)));
  }
  eight.addStroke(figure);
  REQUIRE(eight.segments().size() == 1);
  std::vector<SegmentCrossing> crossings = eight.crossings();
  REQUIRE(crossings.size() == 1);
  CHECK(crossings[0].a == crossings[0].b);
  CHECK(glm::length(crossings[0].point) < 0.003f);
  CHECK(!eight.isClosed());
  CHECK(!eight.closedOutline());

  // Two strokes crossing like a plus sign: which segments cross, and where.
  Outline plus;
  SegmentId a = plus.addStroke(pen({{-0.1f, 0}, {0.1f, 0}})).segmentsAdded.at(0);
  SegmentId b = plus.addStroke(pen({{0, -0.1f}, {0, 0.1f}})).segmentsAdded.at(0);
  crossings = plus.crossings();
  REQUIRE(crossings.size() == 1);
  CHECK(crossings[0].a == std::min(a, b));
  CHECK(crossings[0].b == std::max(a, b));
  CHECK(glm::length(crossings[0].point) < 1e-4f);

  // A closed square with one more stroke across it is not closed: two chains and crossings.
  Outline square;
  square.addStroke(pen({{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}, {0.002f, 0.004f}}));
  square.addStroke(pen({{0.15f, -0.1f}, {0.15f, 0.4f}}));
  CHECK(square.crossings().size() == 2);
  CHECK(!square.isClosed());
}

TEST_CASE("outline: direct edits split, merge, delete and refuse precisely") {
  Outline outline;
  outline.addStroke(pen({{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}, {0.002f, 0.004f}}));
  SegmentId bottom = 0;
  for (const auto& [id, s] : outline.segments())
    if (std::abs(s.points[s.points.size() / 2].y) < 0.01f)
      bottom = id;
  size_t bottomPoints = outline.segment(bottom)->points.size();

  EditResult split = outline.addBreakpoint(bottom, {0.1f, 0.02f});
  REQUIRE(split.breakpointsAdded.size() == 1);
  BreakpointId middle = split.breakpointsAdded[0];
  CHECK(glm::distance(outline.breakpoint(middle)->position, glm::vec2(0.1f, 0)) < 0.002f);
  CHECK(outline.segments().size() == 5);
  CHECK(!outline.segment(bottom));
  CHECK(outline.isClosed());

  EditResult merged = outline.deleteBreakpoint(middle);
  CHECK(merged.breakpointsRemoved == std::vector<BreakpointId>{middle});
  REQUIRE(merged.segmentsAdded.size() == 1);
  const Segment* joined = outline.segment(merged.segmentsAdded[0]);
  CHECK(joined->points.size() >= bottomPoints); // the split point stays as a vertex
  CHECK(outline.segments().size() == 4);
  CHECK(outline.isClosed());

  CHECK_THROWS_WITH(outline.addBreakpoint(999, {0, 0}), "segment 999 does not exist");
  CHECK_THROWS_WITH(outline.deleteBreakpoint(999), "breakpoint 999 does not exist");
  CHECK_THROWS_WITH(outline.deleteSegment(999), "segment 999 does not exist");
  CHECK_THROWS_WITH(outline.addBreakpoint(joined->id, joined->points.front()),
                    Catch::Contains("would leave a piece shorter than 4 mm"));
  CHECK_THROWS_WITH(outline.addStroke({{0, 0}, {0.1f, 0}, {std::nanf(""), 0.2f}}),
                    "stroke point 2: x = nan");

  // Deleting a side opens the outline; its corners become free chain ends.
  SegmentId side = joined->id;
  EditResult gone = outline.deleteSegment(side);
  CHECK(gone.segmentsRemoved == std::vector<SegmentId>{side});
  CHECK(gone.breakpointsRemoved.empty());
  REQUIRE(outline.chains().size() == 1);
  CHECK(!outline.chains()[0].closed);
  BreakpointId freeEnd = outline.chains()[0].breakpoints.front();
  CHECK_THROWS_WITH(outline.deleteBreakpoint(freeEnd), Catch::Contains("is a free chain end"));
  // Redrawing it closes the outline again.
  outline.addStroke(pen({{0.004f, 0.003f}, {0.296f, -0.003f}}));
  CHECK(outline.isClosed());

  // deleteChain takes every segment of the chain, and its breakpoints.
  Outline two;
  two.addStroke(pen({{0, 1}, {0.1f, 1}}));
  SegmentId first = two.addStroke(pen({{0.104f, 1}, {0.2f, 1.1f}})).segmentsAdded.at(0);
  two.addStroke(pen({{0, 2}, {0.1f, 2}}));
  EditResult chainGone = two.deleteChain(first);
  CHECK(chainGone.segmentsRemoved.size() == 2);
  CHECK(chainGone.breakpointsRemoved.size() == 3);
  CHECK(two.segments().size() == 1);
  CHECK_THROWS_WITH(two.deleteChain(first), Catch::Contains("does not exist"));

  // clearAll empties the outline; ids are not reused afterwards.
  SegmentId highest = outline.segments().rbegin()->first;
  EditResult cleared = outline.clearAll();
  CHECK(cleared.segmentsRemoved.size() == 4);
  CHECK(outline.empty());
  CHECK(outline.addStroke(pen({{0, 0}, {0.1f, 0}})).segmentsAdded.at(0) > highest);
}

TEST_CASE("outline: the only breakpoint of a one-segment loop cannot be deleted") {
  Outline ring;
  ring.addStroke(circle({0, 0}, 0.1f, 100));
  BreakpointId only = ring.breakpoints().begin()->first;
  CHECK_THROWS_WITH(ring.deleteBreakpoint(only), Catch::Contains("is the only breakpoint"));
  // Splitting the loop gives two segments between two breakpoints; merging gives one again.
  EditResult split = ring.addBreakpoint(ring.segments().begin()->first, {-0.1f, 0});
  CHECK(ring.segments().size() == 2);
  CHECK(ring.isClosed());
  ring.deleteBreakpoint(split.breakpointsAdded.at(0));
  CHECK(ring.segments().size() == 1);
  CHECK(ring.isClosed());
}

TEST_CASE("outline: a sketch file's strokes replay through the same path as live ones") {
  Sketch sketch;
  sketch.front.strokes = {pen({{0, 0}, {0.3f, 0.003f}}), pen({{0.305f, 0.004f}, {0.3f, 0.3f}}),
                          pen({{0.297f, 0.302f}, {0.0f, 0.3f}, {0.004f, 0.005f}})};
  Sketch read = parseSketch(formatSketch(sketch));
  std::vector<EditResult> results;
  Outline replayed = replayView(read.front, read.settings, &results);
  CHECK(results.size() == 3);
  CHECK(replayed.isClosed());
  Outline live;
  for (const Polyline2& stroke : sketch.front.strokes)
    live.addStroke(stroke);
  REQUIRE(live.segments().size() == replayed.segments().size());
  for (const auto& [id, s] : live.segments())
    CHECK(replayed.segment(id)->points == s.points);
}

TEST_CASE("sketch: the example in docs/sketch-format.md reads and replays to a closed outline") {
  std::ifstream in(std::string(GS_SOURCE_DIR) + "/docs/sketch-format.md");
  REQUIRE(in);
  std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t start = doc.find("```json\n");
  REQUIRE(start != std::string::npos);
  start += 8;
  std::string example = doc.substr(start, doc.find("```", start) - start);
  Sketch sketch = parseSketch(example, "sketch-format.md");
  CHECK(sketch.name == "skirt");
  REQUIRE(sketch.back);
  Outline front(outlineOptions(sketch.settings));
  front.replay(sketch.front.strokes);
  CHECK(front.isClosed());
  CHECK(front.closedOutline()->area > 0.1f);
}

TEST_CASE("sketch: damaged files are refused with InputError, never anything worse") {
  Sketch sketch;
  sketch.name = "fuzz";
  sketch.front.strokes = {{{0, 0}, {0.1f, 0.2f}, {0.3f, -0.4f}}, {{1, 1}, {1.5f, 1e-3f}}};
  sketch.back = SketchView{{{{-0.25f, 0.5f}, {0.25f, 0.5f}}}};
  const std::string good = formatSketch(sketch);
  const std::string alphabet = "[]{},:\"-+.eE0123456789 nul";
  std::mt19937 rng(1234);
  int refused = 0, accepted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = good;
    int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      size_t at = rng() % text.size();
      switch (rng() % 4) {
      case 0:
        text[at] = alphabet[rng() % alphabet.size()];
        break;
      case 1:
        text.erase(at, 1 + rng() % 8);
        break;
      case 2:
        text.insert(at, 1, alphabet[rng() % alphabet.size()]);
        break;
      default:
        text.resize(at); // truncated
      }
      if (text.empty())
        text.push_back('{'); // not text = "{": GCC 12 warns falsely (-Wrestrict) on that
    }
    try {
      parseSketch(text, "fuzz.json");
      ++accepted;
    } catch (const InputError& error) {
      ++refused;
      CHECK(std::string(error.what()).rfind("fuzz.json: ", 0) == 0);
    }
  }
  CHECK(refused > 2000);
  CHECK(refused + accepted == 3000);
}
