// Wavefront OBJ reader and writer (the geometry subset of the format: v, vt, vn, f, o).
// The reader is a single pass over the file in memory with std::from_chars, so a million-triangle
// file costs one allocation per output array, not one per line.
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <system_error>

#include "body_io.h"
#include "error.h"
#include "file_util.h"

namespace gs {

namespace {

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Reads one file's statements. Every fault throws "<path>: line <n>: <fault>".
class ObjReader {
public:
  ObjReader(const std::string& path, std::string_view text) : path_(path), text_(text) {}

  TriangleMesh read() {
    TriangleMesh mesh;
    size_t pos = text_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0; // UTF-8 byte order mark
    while (pos < text_.size()) {
      size_t end = text_.find('\n', pos);
      if (end == std::string_view::npos)
        end = text_.size();
      ++line_;
      parseLine(text_.substr(pos, end - pos), mesh);
      pos = end + 1;
    }
    if (mesh.indices.empty())
      throw InputError(path_ + ": no faces (" + std::to_string(mesh.positions.size()) +
                       " vertices, 0 triangles)");
    return mesh;
  }

private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_ + ": line " + std::to_string(line_) + ": " + what);
  }

  static void skipSpace(std::string_view s, size_t& i) {
    while (i < s.size() && isSpace(s[i]))
      ++i;
  }

  static std::string_view token(std::string_view s, size_t& i) {
    skipSpace(s, i);
    size_t start = i;
    while (i < s.size() && !isSpace(s[i]))
      ++i;
    return s.substr(start, i - start);
  }

  float parseFloat(std::string_view word, const char* what) const {
    float value = 0.0f;
    const char* first = word.data();
    const char* last = word.data() + word.size();
    if (first != last && *first == '+') // from_chars rejects a leading '+', OBJ writers emit it
      ++first;
    auto [ptr, error] = std::from_chars(first, last, value);
    if (error == std::errc::result_out_of_range)
      fail(std::string(what) + " coordinate '" + std::string(word) + "' is out of float range");
    if (error != std::errc() || ptr != last)
      fail("malformed number '" + std::string(word) + "' in " + what);
    if (!std::isfinite(value))
      fail(std::string(what) + " " + std::to_string(vertexCount_ + 1) +
           " has a non-finite coordinate '" + std::string(word) + "'");
    return value;
  }

  // One corner "v", "v/vt", "v//vn" or "v/vt/vn"; only v is used, vt and vn must be integers.
  uint32_t parseCorner(std::string_view word) const {
    size_t slash = word.find('/');
    std::string_view vertex = word.substr(0, slash);
    if (slash != std::string_view::npos) {
      std::string_view rest = word.substr(slash + 1);
      for (char c : rest)
        if (!(c == '/' || c == '-' || (c >= '0' && c <= '9')))
          fail("malformed face corner '" + std::string(word) + "'");
    }
    long long index = 0;
    const char* first = vertex.data();
    const char* last = vertex.data() + vertex.size();
    auto [ptr, error] = std::from_chars(first, last, index);
    if (error != std::errc() || ptr != last)
      fail("malformed face index '" + std::string(word) + "'");
    if (index == 0)
      fail("face index 0 is invalid (OBJ indices start at 1)");
    long long count = (long long)vertexCount_;
    if (index > count)
      fail("face index " + std::to_string(index) + " is past the vertex count " +
           std::to_string(count));
    if (index < 0) {
      if (-index > count)
        fail("face index " + std::to_string(index) + " reaches before the first vertex (" +
             std::to_string(count) + " vertices so far)");
      return uint32_t(count + index);
    }
    return uint32_t(index - 1);
  }

  void parseLine(std::string_view s, TriangleMesh& mesh) {
    size_t i = 0;
    std::string_view keyword = token(s, i);
    if (keyword.empty() || keyword[0] == '#')
      return;
    if (keyword == "v") {
      glm::vec3 p;
      for (int axis = 0; axis < 3; ++axis) {
        std::string_view word = token(s, i);
        if (word.empty())
          fail("vertex " + std::to_string(vertexCount_ + 1) + " has " + std::to_string(axis) +
               " coordinates, needs 3");
        if (word[0] == '#')
          fail("vertex " + std::to_string(vertexCount_ + 1) + " has " + std::to_string(axis) +
               " coordinates, needs 3");
        p[axis] = parseFloat(word, "vertex");
      }
      if (vertexCount_ >= std::numeric_limits<uint32_t>::max())
        fail("more than 4294967295 vertices");
      mesh.positions.push_back(p);
      ++vertexCount_;
      return;
    }
    if (keyword == "f") {
      uint32_t first = 0;
      uint32_t previous = 0;
      int corners = 0;
      for (;;) {
        std::string_view word = token(s, i);
        if (word.empty() || word[0] == '#')
          break;
        uint32_t index = parseCorner(word);
        // Fan triangulation (first, previous, index) keeps the polygon's winding.
        if (corners == 0)
          first = index;
        else if (corners >= 2) {
          mesh.indices.push_back(first);
          mesh.indices.push_back(previous);
          mesh.indices.push_back(index);
        }
        previous = index;
        ++corners;
      }
      if (corners < 3)
        fail("face has " + std::to_string(corners) + " corners, needs at least 3");
      return;
    }
    // o, g, s, vt, vn, vp, l, p, usemtl, mtllib and unknown statements carry no body geometry.
  }

  const std::string& path_;
  std::string_view text_;
  size_t line_ = 0;
  size_t vertexCount_ = 0;
};

// Appends the shortest text that reads back as the same float.
void appendFloat(std::string& out, float value) {
  char buffer[32];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void appendUint(std::string& out, size_t value) {
  char buffer[24];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

std::string objName(const std::string& name, size_t meshIndex) {
  if (name.empty())
    return "mesh" + std::to_string(meshIndex);
  std::string clean = name;
  for (char& c : clean)
    if (isSpace(c) || c == '\n' || c == '\0')
      c = '_';
  return clean;
}

} // namespace

Body loadObj(const std::string& path) {
  std::string text = readWholeFile(path);
  Body body;
  body.name = std::filesystem::path(path).stem().string();
  body.mesh = ObjReader(path, text).read();
  return body;
}

void saveObj(const ExportScene& scene, const std::string& path) {
  for (size_t m = 0; m < scene.meshes.size(); ++m)
    detail::checkExportMesh(scene.meshes[m], m, path);
  writeFileAtomically(path, [&](std::ostream& out) {
    std::string text = "# " + scene.generator + "\n";
    // Flushed every few megabytes so a large mesh is not held twice in memory.
    auto flush = [&](bool force) {
      if (force || text.size() > (4u << 20)) {
        out.write(text.data(), std::streamsize(text.size()));
        text.clear();
      }
    };
    // OBJ indices are 1-based and global across objects, counted separately for v, vt and vn.
    size_t vBase = 1, vtBase = 1, vnBase = 1;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
      const ExportMesh& mesh = scene.meshes[m];
      text += "o " + objName(mesh.name, m) + "\n";
      for (glm::vec3 p : mesh.positions) {
        text += "v ";
        appendFloat(text, p.x);
        text += ' ';
        appendFloat(text, p.y);
        text += ' ';
        appendFloat(text, p.z);
        text += '\n';
        flush(false);
      }
      for (glm::vec2 uv : mesh.uvs) {
        text += "vt ";
        appendFloat(text, uv.x);
        text += ' ';
        appendFloat(text, 1.0f - uv.y);
        text += '\n';
        flush(false);
      }
      for (glm::vec3 n : mesh.normals) {
        n = detail::exportNormal(n);
        text += "vn ";
        appendFloat(text, n.x);
        text += ' ';
        appendFloat(text, n.y);
        text += ' ';
        appendFloat(text, n.z);
        text += '\n';
        flush(false);
      }
      bool hasUv = !mesh.uvs.empty();
      bool hasNormal = !mesh.normals.empty();
      for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        text += 'f';
        for (size_t k = 0; k < 3; ++k) {
          uint32_t index = mesh.indices[t + k];
          text += ' ';
          appendUint(text, vBase + index);
          if (hasUv || hasNormal) {
            text += '/';
            if (hasUv)
              appendUint(text, vtBase + index);
            if (hasNormal) {
              text += '/';
              appendUint(text, vnBase + index);
            }
          }
        }
        text += '\n';
        flush(false);
      }
      vBase += mesh.positions.size();
      vtBase += mesh.uvs.size();
      vnBase += mesh.normals.size();
    }
    flush(true);
  });
}

} // namespace gs
