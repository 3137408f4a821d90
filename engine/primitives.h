#pragma once
// Analytic test shapes with closed-form signed distances, for tests and benchmarks. All closed,
// manifold, counter-clockwise seen from outside. Metres.
#include <glm/vec3.hpp>

#include "mesh.h"

namespace gs {

// Icosphere: `subdivisions` rounds of 4:1 splitting of an icosahedron projected onto the sphere.
// Its facets lie inside the true sphere by at most radius * (1 - cos(edge angle / 2)).
TriangleMesh makeIcosphere(glm::vec3 centre, float radius, int subdivisions);

// Axis-aligned box, two triangles per face.
TriangleMesh makeBox(glm::vec3 min, glm::vec3 max);

// Signed distance to the axis-aligned box [min, max] (exact).
float boxSignedDistance(glm::vec3 p, glm::vec3 min, glm::vec3 max);

} // namespace gs
