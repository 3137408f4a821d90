// Design files (engine/design.h): a valid file reads back as written; every bad input is refused
// with a message naming the file, garment, axis, stroke and point; a stroke drawn backwards
// becomes a function of t.
#include <catch2/catch.hpp>

#include "design.h"
#include "error.h"

using namespace gs;

namespace {

std::string designWith(const std::string& garment, const std::string& extra = "") {
  return R"({"format": "garmentsketch-design", "version": 1, )" + extra + R"("garments": [)" +
         garment + "]}";
}

std::string errorOf(const std::string& text) {
  try {
    parseDesign(text, "d.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

TEST_CASE("a valid design reads its garments, modes, materials and strokes") {
  Design d =
      parseDesign(designWith(R"({"name": "shirt", "mode": "skirt", "material": {"preset": "denim",
        "color": "#ff0000"}, "strokes": {"body": [[[0.4, 0.02], [0.8, 0.01]]],
        "arms": [[[0, 0.02], [0.5, 0.03]]], "right_arm": [[[0, 0.01], [0.2, 0.01]]]}},
        {"name": "coat", "material": "leather",
         "strokes": {"body": [[[0.3, 0.05], [0.85, 0.04]]]}})",
                             R"("gap": 0.005, )"),
                  "d.json");
  REQUIRE(d.garments.size() == 2);
  CHECK(d.gap == 0.005f);
  const GarmentDesign& shirt = d.garments[0];
  CHECK(shirt.name == "shirt");
  CHECK(shirt.mode == LowerMode::Skirt);
  CHECK(shirt.material.preset == "denim");
  CHECK(shirt.material.baseColor.x == 1.0f);
  CHECK(shirt.material.baseColor.y == 0.0f);
  CHECK(shirt.material.roughness == materialPreset("denim")->roughness);
  REQUIRE(shirt.strokes[0].size() == 1);
  CHECK(shirt.strokes[0][0][1].t == 0.8f);
  // "arms" goes to both arms unless one is given on its own.
  REQUIRE(shirt.strokes[1].size() == 1);
  CHECK(shirt.strokes[1][0][1].d == 0.03f);
  CHECK(shirt.strokes[2][0][1].t == 0.2f);
  CHECK(d.garments[1].mode == LowerMode::Pants);
  CHECK(d.garments[1].material.preset == "leather");
  CHECK(d.garments[1].strokes[1].empty());
}

TEST_CASE("every preset is a distinct PBR material; unknown names are none") {
  for (const char* name : {"cotton", "denim", "silk", "wool", "leather"}) {
    auto m = materialPreset(name);
    REQUIRE(m);
    CHECK(m->roughness > 0.0f);
    CHECK(m->roughness <= 1.0f);
  }
  CHECK(materialPreset("silk")->roughness < materialPreset("wool")->roughness);
  CHECK(!materialPreset("velvet"));
}

TEST_CASE("a stroke that goes backwards is made a function of t") {
  // Drawn from the high-t end: reversed.
  ProfileStroke down = makeFunctionOfT({{0.8f, 0.01f}, {0.5f, 0.02f}, {0.2f, 0.03f}}, "s");
  REQUIRE(down.size() == 3);
  CHECK(down[0].t == 0.2f);
  CHECK(down[2].d == 0.01f);
  // The pen went back from 0.5 to 0.4: that point is dropped.
  ProfileStroke wobble =
      makeFunctionOfT({{0.2f, 0.01f}, {0.5f, 0.02f}, {0.4f, 0.05f}, {0.7f, 0.03f}}, "s");
  REQUIRE(wobble.size() == 3);
  CHECK(wobble[1].t == 0.5f);
  CHECK(wobble[2].t == 0.7f);
  for (size_t i = 1; i < wobble.size(); ++i)
    CHECK(wobble[i].t > wobble[i - 1].t);
  CHECK_THROWS_WITH(makeFunctionOfT({{0.3f, 0.01f}, {0.3f, 0.02f}}, "s"),
                    Catch::Contains("s does not advance in t"));
}

TEST_CASE("a redrawn stroke replaces the strokes over its range and keeps the rest") {
  auto near = [](float a, float b) { return std::abs(a - b) < 1e-6f; };
  // One stroke from t = 0.2 to 0.8, d rising 1 cm per 0.1 of t; redrawn over [0.4, 0.6].
  std::vector<ProfileStroke> strokes = {{{0.2f, 0.01f}, {0.5f, 0.04f}, {0.8f, 0.07f}}};
  const ProfileStroke tighter = {{0.4f, 0.005f}, {0.6f, 0.005f}};
  CHECK(redrawStrokes(strokes, tighter));
  REQUIRE(strokes.size() == 3);
  // Below the range: the old points there, ending at t0 with the old value interpolated.
  REQUIRE(strokes[0].size() == 2);
  CHECK(strokes[0][0].t == 0.2f);
  CHECK(strokes[0][1].t == 0.4f);
  CHECK(near(strokes[0][1].d, 0.03f));
  // Past it: from t1 with the old value there, then the old points past t1.
  REQUIRE(strokes[1].size() == 2);
  CHECK(strokes[1][0].t == 0.6f);
  CHECK(near(strokes[1][0].d, 0.05f));
  CHECK(strokes[1][1].t == 0.8f);
  // The new stroke, as drawn, last; every stroke still a function of t.
  CHECK(strokes[2].size() == 2);
  CHECK(strokes[2][0].d == 0.005f);
  for (const ProfileStroke& s : strokes)
    for (size_t i = 1; i < s.size(); ++i)
      CHECK(s[i].t > s[i - 1].t);

  // Redrawn over more than the whole range: only the new stroke is left.
  CHECK(redrawStrokes(strokes, {{0.1f, 0.02f}, {0.9f, 0.02f}}));
  REQUIRE(strokes.size() == 1);
  CHECK(strokes[0].front().t == 0.1f);
  // A stroke beside the range, touching its end, stays as it is; one wholly inside goes; one
  // overlapping its start keeps only its part below.
  strokes = {{{0.0f, 0.01f}, {0.3f, 0.01f}},
             {{0.35f, 0.02f}, {0.45f, 0.02f}},
             {{0.2f, 0.03f}, {0.4f, 0.05f}}};
  CHECK(redrawStrokes(strokes, {{0.3f, 0.0f}, {0.5f, 0.0f}}));
  std::vector<ProfileStroke> beside = {{{0.0f, 0.01f}, {0.3f, 0.01f}}};
  CHECK(!redrawStrokes(beside, {{0.3f, 0.0f}, {0.5f, 0.0f}})); // touching only: added
  CHECK(beside.size() == 2);
  REQUIRE(strokes.size() == 3);
  CHECK(strokes[0].size() == 2);
  CHECK(strokes[0].back().t == 0.3f);
  CHECK(strokes[1].size() == 2);
  CHECK(strokes[1].front().t == 0.2f);
  CHECK(strokes[1].back().t == 0.3f);
  CHECK(near(strokes[1].back().d, 0.04f));
  CHECK(strokes[2].front().t == 0.3f);
}

TEST_CASE("bad designs are refused, each naming what and where") {
  auto g = [](const std::string& strokes, const std::string& more = "") {
    return designWith(R"({"name": "g", )" + more + R"("strokes": )" + strokes + "}");
  };
  CHECK(errorOf(g(R"({"body": [[[0.2, 0.01], [1.5, 0.01]]]})")) ==
        "d.json: garment 0 'g': body stroke 0, point 1: t = 1.5 is outside [0, 1]");
  CHECK(errorOf(g(R"({"arms": [[[0, 0.01], [0.5, -0.02]]]})")) ==
        "d.json: garment 0 'g': arms stroke 0, point 1: d = -0.02 m is negative");
  CHECK(errorOf(g(R"({"left_arm": [[[0, null], [0.5, 0.02]]]})")) ==
        "d.json: garment 0 'g': left_arm stroke 0, point 0: d is null, expected a number (JSON "
        "has no nan or infinity)");
  CHECK(errorOf(g(R"({"body": [[]]})")) == "d.json: garment 0 'g': body stroke 0 is empty");
  CHECK(errorOf(g(R"({"body": []})")) ==
        "d.json: garment 0 'g': body has no strokes (leave the axis out instead)");
  CHECK(errorOf(g(R"({})")) == "d.json: garment 0 'g': strokes has no stroke on any axis");
  CHECK(errorOf(g(R"({"body": [[[0.2, 0.01]]]})")) ==
        "d.json: garment 0 'g': body stroke 0 has a single point; a stroke needs at least 2");
  CHECK(errorOf(g(R"({"body": [[[0.2, 0.01], [0.5, 0.01]]]})", R"("mode": "kilt", )")) ==
        "d.json: garment 0 'g': unknown mode \"kilt\" (expected skirt or pants)");
  CHECK(errorOf(g(R"({"body": [[[0.2, 0.01], [0.5, 0.01]]]})", R"("material": "velvet", )")) ==
        "d.json: garment 0 'g': unknown material \"velvet\" (expected cotton, denim, silk, wool "
        "or leather)");
  CHECK(errorOf(g(R"({"body": [[[0.2, 0.01], [0.5, 0.01]]]})",
                  R"("material": {"preset": "tweed"}, )")) ==
        "d.json: garment 0 'g': material: unknown preset \"tweed\" (expected cotton, denim, silk, "
        "wool or leather)");
  CHECK(errorOf(g(R"({"legs": [[[0.2, 0.01], [0.5, 0.01]]]})")) ==
        "d.json: garment 0 'g': strokes: unknown field \"legs\" (expected body, arms, left_arm, "
        "right_arm)");
  CHECK(errorOf(designWith("")) == "d.json: garments is empty");
  CHECK(errorOf("{\"format\": \"garmentsketch-design\", \"version\": 1, \"garments\": [{\"name\": "
                "\"g\", \"strokes\": {\"body\": [[[0.2, nan]]]}}]}")
            .rfind("d.json: not valid JSON", 0) == 0);
  // A version too large for any integer type is a number like any other, named as it reads.
  CHECK(errorOf(R"({"format": "garmentsketch-design", "version": 99999999999999999999999, )"
                R"("garments": []})") ==
        "d.json: version 9.999999999999999e+22 is not supported (this build reads 1)");
  CHECK(errorOf(R"({"format": "garmentsketch-sketch", "version": 1, "garments": []})") ==
        "d.json: format \"garmentsketch-sketch\" is not \"garmentsketch-design\"");
  CHECK(errorOf(designWith(R"({"name": "a", "strokes": {"body": [[[0.2, 0.01], [0.5, 0.1]]]}},
                              {"name": "a", "strokes": {"body": [[[0.2, 0.01], [0.5, 0.1]]]}})")) ==
        "d.json: garments 0 and 1 are both named 'a'");
  CHECK(errorOf(designWith(R"({"name": "g", "strokes": {"body": [[[0.2, 0.01], [0.5, 0.01]]]}})",
                           R"("gap": 0.5, )")) == "d.json: gap = 0.5 m is outside [0, 0.05] m");
}

TEST_CASE("axes given in the design are checked, a non-T-posed arm named") {
  std::string garment = R"({"name": "g", "strokes": {"body": [[[0.2, 0.01], [0.5, 0.01]]]}})";
  Design d = parseDesign(
      designWith(garment, R"("axes": {"body": [[0, 0, 0], [0, 1.7, 0]], "left_arm": [[0.2, 1.4, 0],
        [0.9, 1.4, 0]], "right_arm": [[-0.2, 1.4, 0], [-0.9, 1.4, 0]], "hip_t": 0.5}, )"),
      "d.json");
  REQUIRE(d.axes);
  CHECK(d.axes->hasArms());
  CHECK(d.axes->body.end.y == 1.7f);
  CHECK(errorOf(designWith(garment, R"("axes": {"body": [[0, 0, 0], [0, 1.7, 0]], "left_arm":
        [[0.2, 1.4, 0], [0.7, 0.9, 0]], "right_arm": [[-0.2, 1.4, 0], [-0.9, 1.4, 0]]}, )")) ==
        "d.json: axes: the left arm is 45.0 degrees from horizontal; profile garments need a "
        "T-pose (at most 20.0 degrees)");
  CHECK(errorOf(designWith(garment, R"("axes": {"body": [[0, 0, 0], [0, 1.7, 0]], "left_arm":
        [[0.2, 1.4, 0], [0.9, 1.4, 0]]}, )")) == "d.json: axes: give both arm axes or neither");
}
