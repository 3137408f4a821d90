#pragma once
// The profile designs the profile tests run on: every shipped example (examples/profile/) and
// two beyond them, one sleeve only (the other side sleeveless, cut at its shoulder plane) and a
// body axis with two separate strokes (a top and a band at the knees).
#include <string>
#include <vector>

#include "design.h"

namespace gs::test {

struct ProfileExample {
  std::string name;
  Design design;
};

inline std::vector<ProfileExample> profileExamples() {
  std::vector<ProfileExample> out;
  for (const char* name : {"long_sleeved_shirt", "t_shirt", "tank_top", "shorts", "trousers",
                           "dress", "robe", "layered_outfit"})
    out.push_back(
        {name, readDesign(std::string(GS_SOURCE_DIR) + "/examples/profile/" + name + ".json")});
  ProfileExample oneShoulder = out[0];
  oneShoulder.name = "one_shoulder";
  oneShoulder.design.garments[0].strokes[2].clear();
  out.push_back(oneShoulder);
  ProfileExample twoStrokes = out[1];
  twoStrokes.name = "two_body_strokes";
  twoStrokes.design.garments[0].strokes[0].push_back({{0.25f, 0.02f}, {0.3f, 0.03f}});
  out.push_back(twoStrokes);
  return out;
}

} // namespace gs::test
