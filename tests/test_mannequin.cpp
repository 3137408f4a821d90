#include <catch2/catch.hpp>

#include "mannequin.h"

TEST_CASE("mannequin builds") {
  gs::Body body = gs::buildMannequin();
  REQUIRE(body.mesh.triangleCount() > 0);
}
