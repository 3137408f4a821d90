#pragma once
// The status line's text as overlay triangles in window pixels (origin top left, y down), built
// from stb_easy_font's quads (no texture, no font file; ASCII 32..126: each character past
// ASCII is drawn as one '?').
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "renderer.h"

namespace gs::viewer {

// Appends `text` with its top left at `origin`, glyphs `scale` times stb_easy_font's size (about
// 7 pixels tall at scale 1), in linear RGBA `colour`.
void appendText(const std::string& text, glm::vec2 origin, float scale, glm::vec4 colour,
                std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices);
// The width and height of `text` in pixels at `scale`.
glm::vec2 textSize(const std::string& text, float scale);

} // namespace gs::viewer
