// Status-line text (status_text.h) from stb_easy_font, which emits four vertices (x, y, z and an
// RGBA8 colour) per quad; each quad becomes two triangles.
#include "status_text.h"

#include <cstring>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wshadow"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace gs::viewer {
namespace {

struct FontVertex {
  float x, y, z;
  unsigned char colour[4];
};
static_assert(sizeof(FontVertex) == 16); // stb_easy_font's vertex layout

// stb_easy_font's glyphs are ASCII 32..126 only, and it indexes its tables by the byte: the text
// as such characters, NUL-terminated. A UTF-8 character past ASCII (a layer's name may have them)
// becomes one '?'; other control characters than newline become spaces.
std::vector<char> easyFontChars(const std::string& text) {
  std::vector<char> chars;
  chars.reserve(text.size() + 1);
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0xC0)
      chars.push_back('?'); // a multi-byte character's first byte
    else if (byte >= 0x80)
      continue; // its continuation bytes (or a stray one)
    else if (byte == '\n' || (byte >= 32 && byte < 127))
      chars.push_back(c);
    else
      chars.push_back(' ');
  }
  chars.push_back('\0');
  return chars;
}

} // namespace

void appendText(const std::string& text, glm::vec2 origin, float scale, glm::vec4 colour,
                std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices) {
  if (text.empty())
    return;
  // At most 35 quads per character is far above any glyph's count (stb_easy_font's docs give
  // an average of about 10), so the buffer cannot overflow silently for this text.
  std::vector<FontVertex> quads(text.size() * 35 * 4);
  std::vector<char> chars = easyFontChars(text);
  int count = stb_easy_font_print(0.0f, 0.0f, chars.data(), nullptr, quads.data(),
                                  int(quads.size() * sizeof(FontVertex)));
  for (int q = 0; q < count; ++q) {
    uint32_t base = uint32_t(vertices.size());
    for (int k = 0; k < 4; ++k) {
      const FontVertex& v = quads[size_t(q) * 4 + size_t(k)];
      vertices.push_back(
          {glm::vec4(origin.x + scale * v.x, origin.y + scale * v.y, 0.0f, 1.0f), colour});
    }
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u})
      indices.push_back(base + k);
  }
}

glm::vec2 textSize(const std::string& text, float scale) {
  std::vector<char> chars = easyFontChars(text);
  return {scale * float(stb_easy_font_width(chars.data())),
          scale * float(stb_easy_font_height(chars.data()))};
}

} // namespace gs::viewer
