// Profile garments, CPU reference: "Garment Design System Based on Body Model" (a garment is the
// level set distance-to-body = threshold, the threshold read per grid node from the strokes of
// the axis region the node belongs to, extracted by marching cubes), with the additions stated in
// engine/profile.h: a blended armhole, openings cut exactly on their planes, skirt mode's hip
// prism and layers that enclose the layers under them.
#include "profile.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "convex_hull.h"
#include "error.h"
#include "huge_pages.h"
#include "marching_cubes.h"
#include "parallel.h"
#include "shared/gs_shared.h"
#include "shared/marching_cubes_words.h"

namespace gs {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// The clip value of a node no stroke of its region reaches.
const float kFar = shared::kProfileFar;

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

struct AxisFrame {
  glm::vec3 start{0.0f};
  glm::vec3 dir{0.0f, 1.0f, 0.0f}; // unit
  float length = 1.0f;

  explicit AxisFrame(const Axis& axis)
      : start(axis.start), dir(glm::normalize(axis.end - axis.start)), length(axis.length()) {}
  float along(glm::vec3 p) const { return glm::dot(p - start, dir); } // metres from start
  float radial(glm::vec3 p, float alongValue) const {
    return glm::length(p - start - alongValue * dir);
  }
};

// The value of a stroke at t, t inside its range.
float strokeValue(const ProfileStroke& stroke, float t) {
  auto it = std::upper_bound(stroke.begin(), stroke.end(), t,
                             [](float v, const ProfilePoint& p) { return v < p.t; });
  if (it == stroke.begin())
    return stroke.front().d;
  if (it == stroke.end())
    return stroke.back().d;
  return shared::profileStrokeLerp(glm::vec2((it - 1)->t, (it - 1)->d), glm::vec2(it->t, it->d), t);
}

struct AxisValue {
  float threshold = kNaN; // NaN: no stroke within the clip margin
  float clip = kFar;      // metres past the nearest range end
};

// The strokes of one axis at parameter t. joinedStart: a stroke starting at t = 0 is held
// inwards (the sleeve's join at the shoulder) instead of ending there.
AxisValue axisValue(const std::vector<ProfileStroke>& strokes, float t, float length, float margin,
                    bool joinedStart) {
  AxisValue out;
  for (const ProfileStroke& stroke : strokes) {
    float t0 = stroke.front().t, t1 = stroke.back().t;
    float clip = shared::profileStrokeClip(t, t0, t1, length, joinedStart);
    out.clip = std::min(out.clip, clip);
    if (clip <= margin) {
      float d = strokeValue(stroke, std::clamp(t, t0, t1));
      if (!(d <= out.threshold)) // also replaces NaN
        out.threshold = d;
    }
  }
  return out;
}

// Signed distance in the xz plane to a convex polygon (counter-clockwise), negative inside.
float polygonDistance(const std::vector<glm::vec2>& poly, glm::vec2 q) {
  float best = std::numeric_limits<float>::max();
  bool inside = true;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    glm::vec2 a = poly[j], b = poly[i];
    glm::vec2 e = b - a, w = q - a;
    float cross = e.x * w.y - e.y * w.x;
    if (cross < 0.0f)
      inside = false;
    float s = std::clamp(glm::dot(w, e) / std::max(glm::dot(e, e), 1e-20f), 0.0f, 1.0f);
    best = std::min(best, glm::length(w - s * e));
  }
  return inside ? -best : best;
}

// The body's section at height y as the convex hull of its marching-squares crossings, in (x, z).
// Counter-clockwise in (x, z) as convexHull makes it.
std::vector<glm::vec2> hipHull(const ScalarField& field, float y) {
  const GridSpec& g = field.grid;
  std::vector<float> slice(size_t(g.dims.x) * size_t(g.dims.z));
  for (int k = 0; k < g.dims.z; ++k)
    for (int i = 0; i < g.dims.x; ++i) {
      glm::vec3 p = g.position(i, 0, k);
      p.y = y;
      slice[size_t(i) + size_t(g.dims.x) * size_t(k)] = field.sample(p);
    }
  std::vector<glm::vec2> points;
  auto at = [&](int i, int k) { return slice[size_t(i) + size_t(g.dims.x) * size_t(k)]; };
  auto crossing = [&](int i0, int k0, int i1, int k1) {
    float a = at(i0, k0), b = at(i1, k1);
    if ((a < 0.0f) == (b < 0.0f))
      return;
    float s = a / (a - b);
    glm::vec3 p0 = g.position(i0, 0, k0), p1 = g.position(i1, 0, k1);
    points.emplace_back(p0.x + s * (p1.x - p0.x), p0.z + s * (p1.z - p0.z));
  };
  for (int k = 0; k < g.dims.z; ++k)
    for (int i = 0; i < g.dims.x; ++i) {
      if (i + 1 < g.dims.x)
        crossing(i, k, i + 1, k);
      if (k + 1 < g.dims.z)
        crossing(i, k, i, k + 1);
    }
  return convexHull(std::move(points));
}

// The per-point evaluation behind sampleProfile, with the axes' frames prepared once.
class ProfileEvaluator {
public:
  ProfileEvaluator(const GarmentDesign& garment, const BodyAxes& axes, float voxel,
                   const ProfileOptions& options)
      : garment_(garment), body_(axes.body), margin_(kClipMarginVoxels * voxel),
        blend_(options.blendWidth) {
    for (int a = 0; a < 2; ++a)
      if (axes.arms[a])
        arms_.push_back({AxisFrame(*axes.arms[a]), a});
  }

  float bodyT(glm::vec3 p) const { return body_.along(p) / body_.length; }

  ProfileSample operator()(glm::vec3 p) const {
    float bAlong = body_.along(p);
    AxisValue b =
        axisValue(garment_.strokes[0], bAlong / body_.length, body_.length, margin_, false);
    return finish(p, bAlong, b);
  }

  // operator()(p).threshold, returning NaN early where it is certainly NaN: no body stroke
  // covers p and, for every arm with strokes, p is not past margin beyond its shoulder plane
  // (g <= along there, and an arm's threshold needs g > -margin). The same value either way.
  float threshold(glm::vec3 p) const {
    float bAlong = body_.along(p);
    AxisValue b =
        axisValue(garment_.strokes[0], bAlong / body_.length, body_.length, margin_, false);
    if (std::isnan(b.threshold)) {
      bool armPossible = false;
      for (const ArmFrame& a : arms_)
        armPossible =
            armPossible || (!garment_.strokes[a.side + 1].empty() && a.frame.along(p) > -margin_);
      if (!armPossible)
        return kNaN;
    }
    return finish(p, bAlong, b).threshold;
  }

private:
  ProfileSample finish(glm::vec3 p, float bAlong, const AxisValue& b) const {
    float rBody = body_.radial(p, bAlong);
    // The arm side with the largest g (engine/profile.h).
    float g = -kFar;
    const ArmFrame* arm = nullptr;
    float armAlong = 0.0f;
    for (const ArmFrame& a : arms_) {
      float along = a.frame.along(p);
      float ga = std::min(along, rBody - a.frame.radial(p, along));
      if (ga > g) {
        g = ga;
        arm = &a;
        armAlong = along;
      }
    }
    ProfileSample out;
    out.region = (arm && g > 0.0f) ? arm->side + 1 : 0;
    if (!arm || g <= -blend_ - margin_) {
      out.threshold = b.threshold;
      out.clip = b.clip;
      return out;
    }
    const std::vector<ProfileStroke>& armStrokes = garment_.strokes[arm->side + 1];
    if (armStrokes.empty()) {
      // Sleeveless on this side: the body's surface is cut at g = 0.
      out.threshold = g < margin_ ? b.threshold : kNaN;
      out.clip = std::max(b.clip, g);
      return out;
    }
    AxisValue a =
        axisValue(armStrokes, armAlong / arm->frame.length, arm->frame.length, margin_, true);
    bool has = false;
    float threshold =
        shared::profileBlend(!std::isnan(b.threshold), b.threshold, !std::isnan(a.threshold),
                             a.threshold, g, blend_, margin_, has);
    out.threshold = has ? threshold : kNaN;
    out.clip = g < 0.0f ? b.clip : a.clip;
    return out;
  }

  struct ArmFrame {
    AxisFrame frame;
    int side;
  };
  const GarmentDesign& garment_;
  AxisFrame body_;
  std::vector<ArmFrame> arms_;
  float margin_;
  float blend_;
};

// Cuts the surface at clip value 0 (engine/profile.h), keeping c <= 0. Split vertices are shared
// between the two triangles of their edge; unused vertices are dropped.
void clipSurface(const IsoSurface& in, const std::vector<float>& clip, float eps,
                 TriangleMesh& mesh, std::vector<glm::vec3>& normals) {
  std::vector<float> c(clip);
  for (float& v : c)
    if (std::abs(v) <= eps)
      v = 0.0f; // on the plane: kept, and no sliver triangle is made next to it
  std::vector<uint32_t> remap(in.mesh.positions.size(), UINT32_MAX);
  std::unordered_map<uint64_t, uint32_t> splits;
  mesh.positions.clear();
  mesh.indices.clear();
  normals.clear();
  auto keep = [&](uint32_t v) {
    if (remap[v] == UINT32_MAX) {
      remap[v] = uint32_t(mesh.positions.size());
      mesh.positions.push_back(in.mesh.positions[v]);
      normals.push_back(in.normals.empty() ? glm::vec3(0.0f) : in.normals[v]);
    }
    return remap[v];
  };
  // The point where edge (a inside, b outside) crosses c = 0.
  auto split = [&](uint32_t a, uint32_t b) {
    if (c[a] == 0.0f)
      return keep(a);
    uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    auto it = splits.find(key);
    if (it != splits.end())
      return it->second;
    float s = c[a] / (c[a] - c[b]);
    uint32_t index = uint32_t(mesh.positions.size());
    mesh.positions.push_back(in.mesh.positions[a] +
                             s * (in.mesh.positions[b] - in.mesh.positions[a]));
    glm::vec3 n{0.0f};
    if (!in.normals.empty()) {
      n = in.normals[a] + s * (in.normals[b] - in.normals[a]);
      float len = glm::length(n);
      n = len > 0.0f ? n / len : glm::vec3(0.0f);
    }
    normals.push_back(n);
    splits.emplace(key, index);
    return index;
  };
  auto emit = [&](uint32_t a, uint32_t b, uint32_t d) {
    if (a != b && b != d && a != d) {
      mesh.indices.push_back(a);
      mesh.indices.push_back(b);
      mesh.indices.push_back(d);
    }
  };
  const std::vector<uint32_t>& idx = in.mesh.indices;
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    uint32_t v[3] = {idx[t], idx[t + 1], idx[t + 2]};
    bool inside[3] = {c[v[0]] <= 0.0f, c[v[1]] <= 0.0f, c[v[2]] <= 0.0f};
    int count = int(inside[0]) + int(inside[1]) + int(inside[2]);
    if (count == 3) {
      emit(keep(v[0]), keep(v[1]), keep(v[2]));
      continue;
    }
    if (count == 0)
      continue;
    // Rotate (keeping the winding) so that v[0] is the odd one out.
    int odd = 0;
    for (int i = 0; i < 3; ++i)
      if ((count == 1) == inside[i])
        odd = i;
    uint32_t a = v[odd], b = v[(odd + 1) % 3], d = v[(odd + 2) % 3];
    if (count == 1) {
      uint32_t ab = split(a, b), ad = split(a, d);
      emit(keep(a), ab, ad);
    } else {
      uint32_t ba = split(b, a), da = split(d, a);
      uint32_t kb = keep(b), kd = keep(d);
      emit(kb, kd, da);
      emit(kb, da, ba);
    }
  }
}

// Bits of the nodes i0 + b (b < n) of a row whose measure `lowest` is within `far` and whose body
// distance is not below `deep` (NaN included): the nodes the full evaluation visits.
uint32_t inBandBits(const float* lowest, const float* d, int n, float far, float deep) {
  uint32_t bits = 0;
  int b = 0;
#if defined(__SSE2__)
  const __m128 farV = _mm_set1_ps(far), deepV = _mm_set1_ps(deep);
  for (; b + 4 <= n; b += 4) {
    const int outside = _mm_movemask_ps(_mm_or_ps(_mm_cmpgt_ps(_mm_loadu_ps(lowest + b), farV),
                                                  _mm_cmplt_ps(_mm_loadu_ps(d + b), deepV)));
    bits |= uint32_t(~outside & 0xf) << b;
  }
#endif
  for (; b < n; ++b)
    bits |= uint32_t(!(lowest[b] > far) && !(d[b] < deep)) << b;
  return bits;
}

// Along-axis extent (metres from the axis start, slack added) of the box [a, b].
struct Extent {
  float lo, hi;
};
Extent alongExtent(const AxisFrame& frame, glm::vec3 a, glm::vec3 b, float slack) {
  glm::vec3 centre = 0.5f * (a + b), half = 0.5f * (b - a);
  float m = frame.along(centre);
  float r = glm::dot(half, glm::abs(frame.dir));
  return {m - r - slack, m + r + slack};
}

} // namespace

ProfileSample sampleProfile(const GarmentDesign& garment, const BodyAxes& axes, glm::vec3 p,
                            float voxel, const ProfileOptions& options) {
  return ProfileEvaluator(garment, axes, voxel, options)(p);
}

std::vector<std::vector<uint32_t>> boundaryLoops(const TriangleMesh& mesh) {
  // Directed edges grouped by their first vertex (counting sort), so that "is b -> a used?" is
  // a scan of b's few edges: O(edges), no hashing. An edge a -> b is on the boundary when no
  // triangle uses b -> a.
  const std::vector<uint32_t>& idx = mesh.indices;
  size_t n = mesh.positions.size();
  std::vector<uint32_t> first(n + 1, 0);
  for (size_t e = 0; e < idx.size(); ++e)
    ++first[idx[e] + 1];
  for (size_t v = 0; v < n; ++v)
    first[v + 1] += first[v];
  std::vector<uint32_t> target(idx.size());
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (size_t t = 0; t + 2 < idx.size(); t += 3)
    for (int e = 0; e < 3; ++e)
      target[fill[idx[t + e]]++] = idx[t + (e + 1) % 3];
  auto used = [&](uint32_t a, uint32_t b) {
    for (uint32_t k = first[a]; k < first[a + 1]; ++k)
      if (target[k] == b)
        return true;
    return false;
  };
  // next[a]: boundary edges leaving a (a vertex on two openings has two).
  std::vector<std::vector<uint32_t>> loops;
  std::vector<uint8_t> taken(target.size(), 0);
  std::vector<uint8_t> boundary(target.size(), 0);
  for (uint32_t a = 0; a < n; ++a)
    for (uint32_t k = first[a]; k < first[a + 1]; ++k)
      boundary[k] = !used(target[k], a);
  auto nextEdge = [&](uint32_t a) -> int64_t {
    for (uint32_t k = first[a]; k < first[a + 1]; ++k)
      if (boundary[k] && !taken[k])
        return k;
    return -1;
  };
  for (uint32_t a = 0; a < n; ++a)
    for (int64_t k = nextEdge(a); k >= 0; k = nextEdge(a)) {
      std::vector<uint32_t> loop{a};
      taken[size_t(k)] = 1;
      uint32_t v = target[size_t(k)];
      while (v != a) {
        loop.push_back(v);
        int64_t step = nextEdge(v);
        if (step < 0)
          break;
        taken[size_t(step)] = 1;
        v = target[size_t(step)];
      }
      loops.push_back(std::move(loop));
    }
  return loops;
}

void checkDesignAgainstAxes(const Design& design, const BodyAxes& axes, const std::string& source) {
  for (size_t gi = 0; gi < design.garments.size(); ++gi) {
    const GarmentDesign& garment = design.garments[gi];
    bool armStrokes = !garment.strokes[1].empty() || !garment.strokes[2].empty();
    if (armStrokes && !axes.hasArms())
      throw InputError(source + ": garment " + std::to_string(gi) + " '" + garment.name +
                       "' has arm strokes, but the body has no arm axes (" + axes.source + ")");
  }
}

ProfileBand profileBand(const Design& design, float voxel) {
  // Nodes farther from the body than any threshold (plus every gap and the clip margin) can hold
  // no surface: their F is just positive, not evaluated.
  ProfileBand band;
  for (const GarmentDesign& g : design.garments) {
    band.anySkirt = band.anySkirt || g.mode == LowerMode::Skirt;
    for (const auto& list : g.strokes)
      for (const ProfileStroke& s : list)
        for (const ProfilePoint& p : s)
          band.maxD = std::max(band.maxD, p.d);
  }
  band.far = band.maxD + design.gap * float(design.garments.size()) + 3.0f * voxel;
  band.deep = -4.0f * voxel;
  return band;
}

ProfileFieldSummary summarizeProfileField(const ScalarField& bodyDistance, unsigned threads) {
  static_assert(shared::kMcWordBits % kProfileBrick == 0, "a node word holds whole bricks");
  const GridSpec& grid = bodyDistance.grid;
  ProfileFieldSummary out;
  out.bricks = (grid.dims + kProfileBrick - 1) / kProfileBrick;
  const size_t perLayer = size_t(out.bricks.x) * size_t(out.bricks.y);
  out.minD.assign(perLayer * size_t(out.bricks.z), std::numeric_limits<float>::infinity());
  out.maxD.assign(out.minD.size(), -std::numeric_limits<float>::infinity());
  parallelFor(size_t(out.bricks.z), 1, threads, [&](size_t bz) {
    float* lo = out.minD.data() + bz * perLayer;
    float* hi = out.maxD.data() + bz * perLayer;
    const int k1 = std::min(grid.dims.z, int(bz + 1) * kProfileBrick);
    for (int k = int(bz) * kProfileBrick; k < k1; ++k)
      for (int j = 0; j < grid.dims.y; ++j) {
        const float* d = bodyDistance.values.data() + grid.index(0, j, k);
        const size_t brickRow = size_t(j / kProfileBrick) * size_t(out.bricks.x);
        for (int bx = 0; bx < out.bricks.x; ++bx) {
          const int i0 = bx * kProfileBrick, i1 = std::min(grid.dims.x, i0 + kProfileBrick);
          float a = lo[brickRow + size_t(bx)], b = hi[brickRow + size_t(bx)];
          for (int i = i0; i < i1; ++i) {
            a = std::min(a, d[i]);
            b = std::max(b, d[i]);
          }
          lo[brickRow + size_t(bx)] = a;
          hi[brickRow + size_t(bx)] = b;
        }
      }
  });
  return out;
}

ProfileBounds profileBounds(const ProfileFieldSummary& summary, const GridSpec& grid,
                            const BodyAxes& axes, const Design& design, const ProfileBand& band,
                            const std::vector<float>& prism, int garment) {
  ProfileBounds out;
  out.bricks = summary.bricks;
  out.active.assign(summary.minD.size(), 0);
  const float margin = kClipMarginVoxels * grid.voxel;
  // The tests below are on along-axis metres computed differently from the node loop's (from a
  // brick's centre, not per node), so they get a slack far above float rounding (~1e-6 m).
  const float slack = 0.5f * grid.voxel;
  const float inf = std::numeric_limits<float>::infinity();
  const AxisFrame body(axes.body);
  // A node has a threshold only (ProfileEvaluator::finish) where
  // - a body stroke covers it and g < margin: its body-axis projection within a body stroke's
  //   range grown by the clip margin (axisValue: clip <= margin), and no arm's g_a = min(along_a,
  //   r_body - r_a) reaches the margin; or
  // - the arm with the largest g has strokes reaching it: along that arm > -margin past the
  //   shoulder plane and <= its strokes' end + margin.
  std::vector<Extent> bodyRanges;
  float armEnd[2] = {-inf, -inf};
  for (size_t gi = 0; gi < design.garments.size(); ++gi) {
    if (garment >= 0 && gi != size_t(garment))
      continue;
    const GarmentDesign& g = design.garments[gi];
    for (const ProfileStroke& stroke : g.strokes[0])
      bodyRanges.push_back(
          {stroke.front().t * body.length - margin, stroke.back().t * body.length + margin});
    for (int a = 0; a < 2; ++a)
      if (axes.arms[a])
        for (const ProfileStroke& stroke : g.strokes[a + 1])
          armEnd[a] = std::max(armEnd[a], stroke.back().t * axes.arms[a]->length() + margin);
  }
  std::vector<AxisFrame> armFrames; // every arm of the axes; armEnds -inf for one without strokes
  std::vector<float> armEnds;
  for (int a = 0; a < 2; ++a)
    if (axes.arms[a]) {
      armFrames.emplace_back(*axes.arms[a]);
      armEnds.push_back(armEnd[a]);
    }
  // Skirt mode: the smallest prism distance of each (bx, bz) brick column.
  std::vector<float> columnPrism;
  if (band.anySkirt) {
    columnPrism.assign(size_t(out.bricks.x) * size_t(out.bricks.z), inf);
    for (int k = 0; k < grid.dims.z; ++k)
      for (int i = 0; i < grid.dims.x; ++i) {
        float& m = columnPrism[size_t(i / kProfileBrick) +
                               size_t(out.bricks.x) * size_t(k / kProfileBrick)];
        m = std::min(m, prism[size_t(i) + size_t(grid.dims.x) * size_t(k)]);
      }
  }
  const float hipAlong = axes.hipT * body.length;
  glm::ivec3 lo = grid.dims, hi(-1);
  for (int bz = 0; bz < out.bricks.z; ++bz)
    for (int by = 0; by < out.bricks.y; ++by)
      for (int bx = 0; bx < out.bricks.x; ++bx) {
        const size_t b =
            size_t(bx) + size_t(out.bricks.x) * (size_t(by) + size_t(out.bricks.y) * size_t(bz));
        const glm::ivec3 n0 = kProfileBrick * glm::ivec3(bx, by, bz);
        const glm::ivec3 n1 = glm::min(n0 + (kProfileBrick - 1), grid.dims - 1);
        const glm::vec3 p0 = grid.position(n0.x, n0.y, n0.z), p1 = grid.position(n1.x, n1.y, n1.z);
        const Extent along = alongExtent(body, p0, p1, slack);
        // In band: the measure (the body distance, or its min with the prism below the hips) is
        // at least the min of the two, so no node of a brick whose minimum passes `far` is
        // evaluated, nor of one whose every body distance is below `deep`.
        float lowest = summary.minD[b];
        if (band.anySkirt && along.lo < hipAlong)
          lowest = std::min(lowest, columnPrism[size_t(bx) + size_t(out.bricks.x) * size_t(bz)]);
        if (!(lowest <= band.far) || !(summary.maxD[b] >= band.deep))
          continue;
        bool bodyReach = false, reached = false;
        for (const Extent& r : bodyRanges)
          bodyReach = bodyReach || (along.hi >= r.lo && along.lo <= r.hi);
        // Over the brick, r_body and r_a move by at most its half diagonal from the centre's.
        const glm::vec3 centre = 0.5f * (p0 + p1);
        const float halfDiagonal = 0.5f * glm::length(p1 - p0);
        const float rBody = body.radial(centre, body.along(centre));
        for (size_t a = 0; a < armFrames.size(); ++a) {
          const AxisFrame& arm = armFrames[a];
          const Extent e = alongExtent(arm, p0, p1, slack);
          reached = reached || (e.hi > -margin && e.lo <= armEnds[a]);
          const float radialGap =
              rBody - arm.radial(centre, arm.along(centre)) - 2.0f * halfDiagonal - slack;
          if (std::min(e.lo, radialGap) >= margin)
            bodyReach = false; // g >= margin all over the brick: the arm's side, not the body's
        }
        reached = reached || bodyReach;
        if (!reached)
          continue;
        out.active[b] = 1;
        lo = glm::min(lo, n0);
        hi = glm::max(hi, n1);
      }
  if (hi.x >= 0) {
    // Every crossing edge has a node in an active brick; its other node and their gradient
    // stencils reach two nodes further.
    out.lo = glm::max(lo - 2, glm::ivec3(0));
    out.hi = glm::min(hi + 3, grid.dims);
  }
  return out;
}

std::vector<float> profileHipPrism(const ScalarField& bodyDistance, float hipY,
                                   const std::string& source, unsigned threads) {
  const GridSpec& grid = bodyDistance.grid;
  std::vector<glm::vec2> hull = hipHull(bodyDistance, hipY);
  if (hull.size() < 3)
    throw InputError(source + ": skirt mode: the body has no section at the hip line (y = " +
                     std::to_string(hipY) + " m)");
  std::vector<float> prism(size_t(grid.dims.x) * size_t(grid.dims.z));
  parallelFor(size_t(grid.dims.z), 1, threads, [&](size_t k) {
    for (int i = 0; i < grid.dims.x; ++i) {
      glm::vec3 p = grid.position(i, 0, int(k));
      prism[size_t(i) + size_t(grid.dims.x) * k] = polygonDistance(hull, {p.x, p.z});
    }
  });
  return prism;
}

void cutProfileOpenings(const GarmentDesign& garment, const BodyAxes& axes, float voxel,
                        const ProfileOptions& options, const IsoSurface& surface,
                        ProfileGarment& out) {
  ProfileEvaluator evaluate(garment, axes, voxel, options);
  std::vector<float> clip(surface.mesh.positions.size());
  parallelFor(clip.size(), 4096, options.threads,
              [&](size_t v) { clip[v] = evaluate(surface.mesh.positions[v]).clip; });
  clipSurface(surface, clip, 1e-4f * voxel, out.mesh, out.normals);
  out.openings = boundaryLoops(out.mesh).size();
}

std::vector<ProfileGarment> buildProfileGarments(const ScalarField& bodyDistance,
                                                 const BodyAxes& axes, const Design& design,
                                                 const std::string& source,
                                                 const ProfileOptions& options,
                                                 ProfileTimings* timings, const ScalarField* over) {
  std::vector<ProfileGarment> out;
  ProfileSolver(bodyDistance, options).build(axes, design, source, out, timings, over);
  return out;
}

ProfileBand profileBandOver(const Design& design, const ScalarField& bodyDistance,
                            const ScalarField& over, const std::string& source) {
  const GridSpec& grid = bodyDistance.grid;
  if (over.grid.dims != grid.dims || over.grid.origin != grid.origin ||
      over.grid.voxel != grid.voxel || over.values.size() != bodyDistance.values.size())
    throw InputError(source + ": the ground of the garments beneath is not on the body "
                              "field's grid");
  ProfileBand band = profileBand(design, grid.voxel);
  const float* g = over.values.data();
  const float* d = bodyDistance.values.data();
  const float reach = 3.0f * grid.voxel;
  float farthest = 0.0f;
  for (size_t n = 0; n < over.values.size(); ++n)
    if (g[n] <= reach && d[n] > farthest)
      farthest = d[n];
  band.far = std::max(band.far, farthest + reach);
  return band;
}

ProfileSolver::ProfileSolver(const ScalarField& bodyDistance, const ProfileOptions& options)
    : field_(bodyDistance), options_(options) {}

void ProfileSolver::build(const BodyAxes& axes, const Design& design, const std::string& source,
                          std::vector<ProfileGarment>& garments, ProfileTimings* timings,
                          const ScalarField* over) {
  const ScalarField& bodyDistance = field_;
  const ProfileOptions& options = options_;
  const GridSpec& grid = bodyDistance.grid;
  if (bodyDistance.values.size() != grid.sampleCount() || grid.dims.x < 2 || grid.dims.y < 2 ||
      grid.dims.z < 2)
    throw InputError(source + ": the body's distance field does not match its grid");
  if (!(options.blendWidth > 0.0f) || !(options.skirtBlend > 0.0f))
    throw InputError(source + ": blend widths must be positive");
  validateAxes(axes, "");
  checkDesignAgainstAxes(design, axes, source);
  ProfileTimings local;
  ProfileTimings& time = timings ? *timings : local;
  time = {};

  // Over a ground, the full evaluation and the bricks (profileBounds takes this band) both use
  // the grown `far`.
  ProfileBand band =
      over ? profileBandOver(design, bodyDistance, *over, source) : profileBand(design, grid.voxel);
  const float maxD = band.maxD, far = band.far, deep = band.deep;
  const bool anySkirt = band.anySkirt;

  float hipT = axes.hipT;
  AxisFrame bodyFrame(axes.body);
  // Skirt mode's prism: 2D distance per (i, k) column to the hull of the hip section. It depends
  // only on the field and the hip line, so it is kept between regenerations.
  if (anySkirt) {
    auto start = std::chrono::steady_clock::now();
    float hipY = axes.body.at(hipT).y;
    if (prism_.empty() || prismHipY_ != hipY) {
      prism_ = profileHipPrism(bodyDistance, hipY, source, options.threads);
      prismHipY_ = hipY;
    }
    time.prismMs = msSince(start);
  }
  const std::vector<float>& prism = prism_;
  if (options.bound && summary_.empty()) {
    auto start = std::chrono::steady_clock::now();
    summary_ = summarizeProfileField(bodyDistance, options.threads);
    time.thresholdMs += msSince(start);
  }

  garments.resize(design.garments.size());
  for (size_t gi = 0; gi < design.garments.size(); ++gi) {
    const GarmentDesign& garment = design.garments[gi];
    std::string label = source + ": garment " + std::to_string(gi) + " '" + garment.name + "'";
    auto start = std::chrono::steady_clock::now();
    ProfileEvaluator evaluate(garment, axes, grid.voxel, options);
    bool skirt = garment.mode == LowerMode::Skirt;
    ProfileGarment& result = garments[gi];
    result.name = garment.name;
    result.field.grid = grid;
    // Every node is written below, so reused storage needs no fill.
    resizeHuge(result.field.values, grid.sampleCount());
    std::vector<float>& F = result.field.values;
    // F at a node that needs the full evaluation (between `deep` and `far`).
    auto evaluateNode = [&](size_t n, glm::vec3 p, float d, float lowest, float depth) {
      const float threshold = evaluate.threshold(p);
      if (std::isnan(threshold))
        return kNaN;
      float measure = skirt ? shared::profileSkirtMeasure(d, lowest, depth, options.skirtBlend) : d;
      float f = measure - threshold;
      for (size_t inner = 0; inner < gi; ++inner) {
        float fi = garments[inner].field.values[n];
        if (!std::isnan(fi))
          f = std::min(f, fi - design.gap);
      }
      if (over)
        f = std::min(f, over->values[n]);
      return f;
    };
    ProfileBounds bounds;
    if (options.bound)
      bounds = profileBounds(summary_, grid, axes, design, band, prism, int(gi));
    // Metres below the hip line, exactly as the full evaluation computes it.
    auto depthAt = [&](glm::vec3 p) { return (hipT - evaluate.bodyT(p)) * bodyFrame.length; };
    // The bounded evaluation of node row (j, k) (engine/profile.h): every node gets the value of
    // the full evaluation, and only the in-band nodes of active bricks are evaluated.
    auto boundedRow = [&](int j, int k, std::vector<float>& lowestRow) {
      const int nx = grid.dims.x;
      const size_t row = grid.index(0, j, k);
      const float* __restrict d = bodyDistance.values.data() + row;
      float* __restrict f = F.data() + row;
      const float* lowest = d;
      if (anySkirt) {
        // The sign of the depth is linear along the row up to rounding: constant when both ends
        // are clearly on one side, else taken node by node.
        constexpr float kSure = 1e-4f; // metres, far above the rounding of depthAt
        const float d0 = depthAt(grid.position(0, j, k));
        const float d1 = depthAt(grid.position(nx - 1, j, k));
        const float* __restrict column = prism.data() + size_t(nx) * size_t(k);
        float* __restrict l = lowestRow.data();
        if (d0 > kSure && d1 > kSure) {
          for (int i = 0; i < nx; ++i)
            l[i] = std::min(d[i], column[i]);
          lowest = l;
        } else if (!(d0 < -kSure && d1 < -kSure)) {
          for (int i = 0; i < nx; ++i)
            l[i] = depthAt(grid.position(i, j, k)) > 0.0f ? std::min(d[i], column[i]) : d[i];
          lowest = l;
        }
      }
      const float farValue = far, maxDValue = maxD;
      for (int i = 0; i < nx; ++i)
        f[i] = lowest[i] > farValue ? lowest[i] - maxDValue : d[i];
      const int by = j / kProfileBrick, bz = k / kProfileBrick;
      for (int i0 = 0; i0 < nx; i0 += 32) {
        const int n = std::min(32, nx - i0);
        uint32_t inBand = inBandBits(lowest + i0, d + i0, n, far, deep);
        if (!inBand)
          continue;
        uint32_t active = 0;
        for (int q = 0; q < 32 / kProfileBrick; ++q) {
          const int bx = i0 / kProfileBrick + q;
          if (bx < bounds.bricks.x && bounds.brickActive(bx, by, bz))
            active |= ((1u << kProfileBrick) - 1u) << (q * kProfileBrick);
        }
        for (uint32_t idle = inBand & ~active; idle; idle &= idle - 1)
          f[i0 + std::countr_zero(idle)] = kNaN; // no stroke reaches: the evaluation's NaN
        for (uint32_t busy = inBand & active; busy; busy &= busy - 1) {
          const int i = i0 + std::countr_zero(busy);
          const glm::vec3 p = grid.position(i, j, k);
          f[i] = evaluateNode(row + size_t(i), p, d[i], lowest[i], anySkirt ? depthAt(p) : 0.0f);
        }
      }
    };
    parallelFor(size_t(grid.dims.z), 1, options.threads, [&](size_t k) {
      std::vector<float> lowestRow(options.bound && anySkirt ? size_t(grid.dims.x) : 0);
      for (int j = 0; j < grid.dims.y; ++j) {
        if (options.bound) {
          boundedRow(j, int(k), lowestRow);
          continue;
        }
        if (!anySkirt) {
          // The measure is the body distance everywhere: one branch-free pass sets the far
          // (d - maxD) and deep (d) nodes and marks the rest, then only those are evaluated.
          const size_t row = grid.index(0, j, int(k));
          // Locals and restrict, so that the compiler keeps the bounds in registers and
          // vectorises the first loop (through the captured references it cannot).
          const float* __restrict d = bodyDistance.values.data() + row;
          float* __restrict f = F.data() + row;
          const float farValue = far, deepValue = deep, maxDValue = maxD;
          const int nx = grid.dims.x;
          for (int i = 0; i < nx; ++i) {
            const float v = d[i];
            f[i] = v > farValue ? v - maxDValue : v;
          }
          for (int i0 = 0; i0 < nx; i0 += 32) {
            const int n = std::min(32, nx - i0);
            uint32_t inBand = 0; // !(d > far) && !(d < deep), NaN included
            int b = 0;
#if defined(__SSE2__)
            const __m128 farV = _mm_set1_ps(farValue), deepV = _mm_set1_ps(deepValue);
            for (; b + 4 <= n; b += 4) {
              const __m128 v = _mm_loadu_ps(d + i0 + b);
              const int outside =
                  _mm_movemask_ps(_mm_or_ps(_mm_cmpgt_ps(v, farV), _mm_cmplt_ps(v, deepV)));
              inBand |= uint32_t(~outside & 0xf) << b;
            }
#endif
            for (; b < n; ++b)
              inBand |= uint32_t(!(d[i0 + b] > farValue) && !(d[i0 + b] < deepValue)) << b;
            for (; inBand; inBand &= inBand - 1) {
              const int i = i0 + std::countr_zero(inBand);
              f[i] = evaluateNode(row + size_t(i), grid.position(i, j, int(k)), d[i], d[i], 0.0f);
            }
          }
          continue;
        }
        for (int i = 0; i < grid.dims.x; ++i) {
          size_t n = grid.index(i, j, int(k));
          glm::vec3 p = grid.position(i, j, int(k));
          float d = bodyDistance.values[n];
          float depth = (hipT - evaluate.bodyT(p)) * bodyFrame.length; // metres below the hips
          // Lowest distance measure any garment uses here (inner skirts count for outer layers).
          float lowest = depth > 0.0f ? std::min(d, prism[size_t(i) + size_t(grid.dims.x) * k]) : d;
          if (lowest > far) {
            F[n] = lowest - maxD; // positive: no surface can pass here
            continue;
          }
          if (d < deep) {
            // Deep inside the body: every threshold is >= 0, so F is negative here and at every
            // node of the cubes around, and no surface or gradient stencil reaches this node.
            F[n] = d;
            continue;
          }
          F[n] = evaluateNode(n, p, d, lowest, depth);
        }
      }
    });
    time.thresholdMs += msSince(start);

    start = std::chrono::steady_clock::now();
    MarchingCubesOptions mc;
    mc.threads = options.threads;
    if (options.bound) {
      mc.boxMin = bounds.lo;
      mc.boxMax = bounds.hi;
    }
    IsoSurface surface = marchingCubes(result.field, mc);
    time.marchMs += msSince(start);

    start = std::chrono::steady_clock::now();
    cutProfileOpenings(garment, axes, grid.voxel, options, surface, result);
    time.clipMs += msSince(start);
    if (result.mesh.indices.empty())
      throw InputError(label + " makes no surface inside the grid (do its strokes reach the "
                               "body?)");
  }
}

ExportMesh profileExportMesh(const ProfileGarment& garment, const Material& material) {
  ExportMesh m;
  m.name = garment.name;
  m.positions = garment.mesh.positions;
  m.normals = garment.normals;
  m.indices = garment.mesh.indices;
  m.baseColor = material.baseColor;
  m.metallic = material.metallic;
  m.roughness = material.roughness;
  m.doubleSided = true;
  return m;
}

float profileGridMargin(const Design& design, float voxel) {
  float maxD = 0.0f;
  for (const GarmentDesign& g : design.garments)
    for (const auto& list : g.strokes)
      for (const ProfileStroke& s : list)
        for (const ProfilePoint& p : s)
          maxD = std::max(maxD, p.d);
  return maxD + design.gap * float(design.garments.size()) + 0.03f + 6.0f * voxel;
}

} // namespace gs
