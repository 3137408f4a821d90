#pragma once
// Headless CPU preview of a scene: a shaded front view and side view side by side, for the
// command line's `--png` and for documentation. No display or GPU is used.
//
// Image layout: the left half (width / 2 pixels) is the front view, seen from +Z looking towards
// -Z (the character's left, +X, appears on the right); the right half (the remaining columns) is
// the side view seen from the character's left, +X looking towards -X (the character's front, +Z,
// appears on the left). Both are orthographic with the same scale, framing the union of every
// mesh's bounds with `margin` on each side, and share the image's rows (y up in the world is up
// in the image). Pixel (x, y) is rgba[4 * (y * width + x) + c], row 0 at the top, 8-bit sRGB.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "body_io.h"

namespace gs {

struct PreviewOptions {
  int width = 1200; // whole image, both views; [2, 16384]
  int height = 900; // [1, 16384]

  // Index into ExportScene::meshes of the body, or -1 when the scene has none. The body is drawn
  // in bodyColor, not its own baseColor, so that garments stand out against it.
  int bodyMesh = -1;
  // 1 = solid, 0 = not drawn, in between = translucent: the nearest body surface is blended over
  // whatever lies behind it (garments included) with this weight. Bounds always include the body.
  float bodyAlpha = 1.0f;
  glm::vec3 bodyColor{0.80f, 0.62f, 0.52f}; // linear RGB, [0, 1]

  glm::vec3 background{0.55f, 0.55f, 0.55f}; // linear RGB, [0, 1]; sRGB 196
  bool transparentBackground = false;        // alpha = coverage instead of 255 everywhere

  // Fraction of the smaller of each view's sides left empty around the scene, [0, 0.45].
  float margin = 0.04f;
  // Supersampling: samples per pixel along each axis, [1, 4] (2 = 2x2).
  int antialiasing = 2;
  // Darkening of silhouettes and depth creases, [0, 1]; 0 = no outline.
  float outline = 0.55f;
  // Strength of screen-space ambient occlusion (darkening in folds, armpits and where a garment
  // meets the body), [0, 1]; 0 = off.
  float ambientOcclusion = 0.6f;

  unsigned threads = 0; // 0 = all cores
};

struct PreviewImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;   // width * height * 4, row 0 at the top, sRGB, alpha last
  float pixelsPerMetre = 0.0f; // the scale of both views (0 for an empty scene)
};

// Renders the scene as described at the top of this file: z-buffered triangles, per-pixel smooth
// shading from the meshes' normals (area-weighted vertex normals where a mesh has none), a key and
// a fill light with Lambert diffuse and Blinn-Phong specular from metallic and roughness, and
// double-sided shading (a surface seen from behind is lit as if its normal faced the viewer, a
// little darker), screen-space ambient occlusion and a thin outline on silhouettes and overlaps.
// Lights are fixed to the view, so both views are lit alike. Mesh colour is baseColor.rgb (alpha
// is ignored; every garment is drawn opaque). The image does not depend on options.threads.
// An empty scene gives a background-only image. Throws InputError "preview: <fault>" for an
// option out of range, a bodyMesh past the mesh count, or a mesh with an index past its vertex
// count, a non-finite position, or a normal array of the wrong size.
PreviewImage renderPreview(const ExportScene& scene, const PreviewOptions& options = {});

// Writes the image as an 8-bit PNG through writeFileAtomically (engine/file_util.h): RGB when
// every alpha is 255, else RGBA.
// Throws InputError naming the path when the image is empty or inconsistent or the write fails.
void writePng(const PreviewImage& image, const std::string& path);

} // namespace gs
