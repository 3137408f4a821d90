// glTF 2.0 reader (through tinygltf) and writer (by hand, with nlohmann::json).
// Spec: https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html (sections 3.6 Binary data
// storage, 3.7 Geometry, 3.8 Skins, 4.4 GLB file format).
//
// tinygltf parses the JSON and decodes buffers, but it trusts the file: it does not check that an
// accessor fits in its bufferView, that a bufferView fits in its buffer, or that an index fits the
// vertex count, and it reads external files wherever a URI points. So before tinygltf sees the
// file we check the GLB container and every buffer and image URI ourselves, and afterwards every
// read goes through checked accessor views.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string_view>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "body_io.h"
#include "error.h"
#include "file_util.h"
#include "json_input.h"

namespace gs {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67;     // "glTF"
constexpr uint32_t kGlbChunkJson = 0x4E4F534A; // "JSON"
constexpr uint32_t kGlbChunkBin = 0x004E4942;  // "BIN\0"

// Limits that keep any file to bounded time and memory (docs/reliability.md). tinygltf turns
// `extras` and `extensions` into its own value tree by recursion, so JSON nesting is bounded
// before it runs; an accessor without a bufferView is zeros that would cost memory without
// file bytes to back them, so its size is bounded too.
constexpr int kMaxJsonNesting = 64;
constexpr size_t kMaxUnbackedAccessorValues = size_t(1) << 24;

constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
              kUnsignedInt = 5125, kFloat = 5126;

uint32_t readU32(const std::string& bytes, size_t offset) {
  uint32_t value;
  std::memcpy(&value, bytes.data() + offset, 4); // GLB is little-endian, as is every target
  return value;
}

std::string componentTypeName(int type) {
  switch (type) {
  case kByte:
    return "BYTE";
  case kUnsignedByte:
    return "UNSIGNED_BYTE";
  case kShort:
    return "SHORT";
  case kUnsignedShort:
    return "UNSIGNED_SHORT";
  case kUnsignedInt:
    return "UNSIGNED_INT";
  case kFloat:
    return "FLOAT";
  default:
    return "unknown";
  }
}

size_t componentSize(int type) {
  switch (type) {
  case kByte:
  case kUnsignedByte:
    return 1;
  case kShort:
  case kUnsignedShort:
    return 2;
  case kUnsignedInt:
  case kFloat:
    return 4;
  default:
    return 0;
  }
}

std::string typeName(int components) {
  switch (components) {
  case 1:
    return "SCALAR";
  case 2:
    return "VEC2";
  case 3:
    return "VEC3";
  case 4:
    return "VEC4";
  case 16:
    return "MAT4";
  default:
    return std::to_string(components) + " components";
  }
}

// Components per element of a tinygltf accessor type, 0 for an unknown type.
int componentCount(int type) {
  switch (type) {
  case TINYGLTF_TYPE_SCALAR:
    return 1;
  case TINYGLTF_TYPE_VEC2:
    return 2;
  case TINYGLTF_TYPE_VEC3:
    return 3;
  case TINYGLTF_TYPE_VEC4:
    return 4;
  case TINYGLTF_TYPE_MAT2:
    return 4;
  case TINYGLTF_TYPE_MAT3:
    return 9;
  case TINYGLTF_TYPE_MAT4:
    return 16;
  default:
    return 0;
  }
}

// ---------------------------------------------------------------------------------------------
// Checks before tinygltf runs.

// The JSON chunk of a GLB after checking the container (spec 4.4), or throws.
std::string_view glbJson(const std::string& path, const std::string& bytes) {
  auto fail = [&](const std::string& what) { throw InputError(path + ": " + what); };
  if (bytes.size() < 12)
    fail("truncated .glb: " + std::to_string(bytes.size()) + " bytes, a GLB header needs 12");
  if (readU32(bytes, 0) != kGlbMagic)
    fail("not a binary glTF (the file does not start with 'glTF')");
  uint32_t version = readU32(bytes, 4);
  if (version != 2)
    fail("GLB version " + std::to_string(version) + " is not supported (need 2)");
  uint32_t length = readU32(bytes, 8);
  if (length != bytes.size())
    fail("truncated .glb: the header length " + std::to_string(length) +
         " does not match the file size " + std::to_string(bytes.size()));
  std::string_view json;
  size_t offset = 12;
  for (int chunk = 0; offset < bytes.size(); ++chunk) {
    if (offset + 8 > bytes.size())
      fail("truncated .glb: chunk " + std::to_string(chunk) + " header at byte " +
           std::to_string(offset) + " runs past the end of the file (" +
           std::to_string(bytes.size()) + " bytes)");
    uint64_t chunkLength = readU32(bytes, offset);
    uint32_t chunkType = readU32(bytes, offset + 4);
    if (offset + 8 + chunkLength > bytes.size())
      fail("truncated .glb: chunk " + std::to_string(chunk) + " (" + std::to_string(chunkLength) +
           " bytes at byte " + std::to_string(offset + 8) + ") runs past the end of the file (" +
           std::to_string(bytes.size()) + " bytes)");
    // tinygltf refuses a BIN chunk that is not padded; an unpadded JSON chunk is tolerated.
    if (chunk == 1 && chunkLength % 4 != 0)
      fail("GLB chunk " + std::to_string(chunk) + " length " + std::to_string(chunkLength) +
           " is not a multiple of 4");
    if (chunk == 0) {
      if (chunkType != kGlbChunkJson)
        fail("GLB chunk 0 is not the JSON chunk");
      json = std::string_view(bytes).substr(offset + 8, size_t(chunkLength));
    } else if (chunk == 1 && chunkType != kGlbChunkBin) {
      fail("GLB chunk 1 is not a BIN chunk");
    }
    offset += 8 + size_t(chunkLength);
  }
  if (json.empty())
    fail("truncated .glb: no JSON chunk");
  return json;
}

std::string percentDecode(const std::string& uri) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9')
      return c - '0';
    if (c >= 'a' && c <= 'f')
      return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
      return c - 'A' + 10;
    return -1;
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
      out += char(hex(uri[i + 1]) * 16 + hex(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

bool startsWithNoCase(std::string_view text, std::string_view prefix) {
  if (text.size() < prefix.size())
    return false;
  for (size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower((unsigned char)text[i]) != std::tolower((unsigned char)prefix[i]))
      return false;
  return true;
}

// Refuses a URI that is not a data URI or a relative path staying inside the file's folder.
void checkUri(const std::string& path, const std::string& item, const std::string& uri) {
  if (startsWithNoCase(uri, "data:"))
    return;
  auto fail = [&](const std::string& why) {
    throw InputError(path + ": " + item + ": URI '" + uri + "' " + why);
  };
  if (startsWithNoCase(uri, "file:"))
    fail("is a file: URI; only paths relative to the file's folder are allowed");
  // A scheme is letters, digits, '+', '-', '.' before the first ':' (RFC 3986 3.1).
  size_t colon = uri.find(':');
  if (colon != std::string::npos) {
    bool scheme = colon > 0 && std::isalpha((unsigned char)uri[0]);
    for (size_t i = 0; scheme && i < colon; ++i)
      scheme =
          std::isalnum((unsigned char)uri[i]) || uri[i] == '+' || uri[i] == '-' || uri[i] == '.';
    if (scheme && colon == 1)
      fail("is an absolute path; only paths relative to the file's folder are allowed");
    if (scheme)
      fail("is not a relative file path (scheme '" + uri.substr(0, colon) + ":')");
  }
  std::string decoded = percentDecode(uri);
  if (decoded.find('\0') != std::string::npos)
    fail("holds a NUL character");
  if (decoded.empty())
    fail("is empty");
  if (decoded[0] == '/' || decoded[0] == '\\')
    fail("is an absolute path; only paths relative to the file's folder are allowed");
  if (decoded.size() >= 2 && std::isalpha((unsigned char)decoded[0]) && decoded[1] == ':')
    fail("is an absolute path; only paths relative to the file's folder are allowed");
  int depth = 0;
  size_t start = 0;
  while (start <= decoded.size()) {
    size_t end = decoded.find_first_of("/\\", start);
    if (end == std::string::npos)
      end = decoded.size();
    std::string_view part(decoded.data() + start, end - start);
    if (part == "..") {
      if (--depth < 0)
        fail("points outside the file's folder");
    } else if (!part.empty() && part != ".") {
      ++depth;
    }
    start = end + 1;
  }
}

// tinygltf quietly drops an index or size that is not a JSON integer in its range (so
// "byteOffset": -1 read as 0 and "mode": 1e23 as TRIANGLES), and a value beyond 2^53 has no
// exact double. So every count, offset and size the loader uses must be an integer in
// [0, 2^32 - 1], every index (tinygltf keeps them as int) one in [0, 2^31 - 1], and mode one in
// [0, 6]; anything else is named.
void checkJsonIntegers(const std::string& path, const Json& root) {
  auto check = [&](const Json& value, const std::string& where, uint64_t hi) {
    bool ok = false;
    if (value.is_number_unsigned())
      ok = value.get<uint64_t>() <= hi;
    else if (value.is_number_integer())
      ok = value.get<int64_t>() >= 0 && uint64_t(value.get<int64_t>()) <= hi;
    // A float, even 2.0, is refused too: tinygltf would drop it as it drops a string.
    if (!ok)
      throw InputError(path + ": " + where + " = " + json_input::oneLine(value.dump()) +
                       " is not an integer in [0, " + std::to_string(hi) + "]");
  };
  constexpr uint64_t kU32 = 0xFFFFFFFFu, kIndex = 0x7FFFFFFFu;
  auto limitOf = [&](const std::string& name) {
    return name == "byteOffset" || name == "byteLength" || name == "byteStride" || name == "count"
               ? kU32
               : kIndex;
  };
  auto fields = [&](const char* list, std::initializer_list<const char*> names,
                    const char* arrayName = nullptr) {
    auto items = root.find(list);
    if (items == root.end() || !items->is_array())
      return;
    for (size_t i = 0; i < items->size(); ++i) {
      const Json& item = (*items)[i];
      if (!item.is_object())
        continue;
      std::string where = std::string(list) + "[" + std::to_string(i) + "].";
      for (const char* name : names) {
        auto value = item.find(name);
        if (value != item.end())
          check(*value, where + name, limitOf(name));
      }
      if (arrayName) {
        auto array = item.find(arrayName);
        if (array != item.end() && array->is_array())
          for (size_t k = 0; k < array->size(); ++k)
            check((*array)[k], where + arrayName + "[" + std::to_string(k) + "]", kIndex);
      }
    }
  };
  fields("accessors", {"bufferView", "byteOffset", "componentType", "count"});
  fields("bufferViews", {"buffer", "byteOffset", "byteLength", "byteStride"});
  fields("buffers", {"byteLength"});
  fields("nodes", {"mesh", "skin"}, "children");
  fields("scenes", {}, "nodes");
  fields("skins", {"inverseBindMatrices", "skeleton"}, "joints");
  auto scene = root.find("scene");
  if (scene != root.end())
    check(*scene, "scene", kIndex);
  auto meshes = root.find("meshes");
  if (meshes != root.end() && meshes->is_array())
    for (size_t m = 0; m < meshes->size(); ++m) {
      const Json& mesh = (*meshes)[m];
      auto primitives = mesh.is_object() ? mesh.find("primitives") : mesh.end();
      if (primitives == mesh.end() || !primitives->is_array())
        continue;
      for (size_t p = 0; p < primitives->size(); ++p) {
        const Json& primitive = (*primitives)[p];
        if (!primitive.is_object())
          continue;
        std::string where =
            "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "].";
        for (const char* name : {"indices", "material", "mode"}) {
          auto value = primitive.find(name);
          if (value != primitive.end())
            check(*value, where + name, name == std::string("mode") ? 6 : kIndex);
        }
        auto attributes = primitive.find("attributes");
        if (attributes != primitive.end() && attributes->is_object())
          for (auto a = attributes->begin(); a != attributes->end(); ++a)
            check(a.value(), where + "attributes." + a.key(), kIndex);
      }
    }
}

// Parses the JSON (to report malformed JSON in one line) and checks every buffer and image URI.
void checkJson(const std::string& path, std::string_view text) {
  json_input::checkNesting(text, kMaxJsonNesting, path);
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& error) {
    throw InputError(path + ": malformed JSON: " + json_input::errorText(error));
  }
  if (!root.is_object())
    throw InputError(path + ": malformed JSON: the top level is not an object");
  checkJsonIntegers(path, root);
  // Extensions that change where the geometry is: without them the accessors would be read wrong.
  auto required = root.find("extensionsRequired");
  if (required != root.end() && required->is_array())
    for (const Json& name : *required)
      if (name.is_string())
        for (const char* geometry :
             {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression",
              "KHR_mesh_quantization", "EXT_mesh_gpu_instancing"})
          if (name.get<std::string>() == geometry)
            throw InputError(path + ": requires the extension " + geometry +
                             ", which is not supported");
  for (const char* key : {"buffers", "images"}) {
    auto list = root.find(key);
    if (list == root.end() || !list->is_array())
      continue;
    std::string item = key == std::string("buffers") ? "buffer " : "image ";
    for (size_t i = 0; i < list->size(); ++i) {
      const Json& entry = (*list)[i];
      if (!entry.is_object())
        continue;
      auto uri = entry.find("uri");
      if (uri != entry.end() && uri->is_string())
        checkUri(path, item + std::to_string(i), uri->get<std::string>());
    }
  }
}

// tinygltf's file callbacks: reads only inside the folder of the file being loaded, so a URI
// that got past checkUri through a symbolic link is still refused.
struct FolderGuard {
  fs::path folder; // canonical
};

bool guardFileExists(const std::string& file, void*) {
  std::error_code error;
  return fs::is_regular_file(file, error);
}

std::string guardExpandFilePath(const std::string& file, void*) {
  return file;
}

bool guardReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& file,
                        void* user) {
  const auto* guard = static_cast<const FolderGuard*>(user);
  std::error_code error;
  fs::path real = fs::weakly_canonical(file, error);
  if (error) {
    *err += "cannot resolve '" + file + "'";
    return false;
  }
  auto [folderEnd, realIt] =
      std::mismatch(guard->folder.begin(), guard->folder.end(), real.begin(), real.end());
  if (folderEnd != guard->folder.end()) {
    *err += "'" + file + "' resolves outside the file's folder";
    return false;
  }
  std::string bytes;
  try {
    bytes = readWholeFile(real.string());
  } catch (const InputError& e) {
    *err += e.what();
    return false;
  }
  out->assign(bytes.begin(), bytes.end());
  return true;
}

bool guardWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                         void*) {
  *err += "writing is disabled";
  return false;
}

// Images are not needed for a body: keep them undecoded.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

// ---------------------------------------------------------------------------------------------
// Checked reads from the parsed model.

class GltfReader {
public:
  GltfReader(const std::string& path, const tinygltf::Model& model) : path_(path), model_(model) {}

  Body read();

private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

  std::string accessorName(int index) const { return "accessor " + std::to_string(index); }

  // Bytes of bufferView `index` after checking it lies inside its buffer.
  std::string_view bufferView(int index, const std::string& user) const {
    if (index < 0 || size_t(index) >= model_.bufferViews.size())
      fail(user + ": bufferView " + std::to_string(index) + " does not exist (" +
           std::to_string(model_.bufferViews.size()) + " bufferViews)");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(index)];
    std::string name = "bufferView " + std::to_string(index);
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      fail(name + ": buffer " + std::to_string(view.buffer) + " does not exist (" +
           std::to_string(model_.buffers.size()) + " buffers)");
    const std::vector<unsigned char>& data = model_.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
      fail(name + ": byteOffset " + std::to_string(view.byteOffset) + " + byteLength " +
           std::to_string(view.byteLength) + " is past the end of buffer " +
           std::to_string(view.buffer) + " (" + std::to_string(data.size()) + " bytes)");
    return std::string_view(reinterpret_cast<const char*>(data.data()) + view.byteOffset,
                            view.byteLength);
  }

  // Checks that `count` elements of `elementSize` bytes at `offset` with `stride` fit in `bytes`.
  void checkRange(const std::string& name, size_t offset, size_t count, size_t stride,
                  size_t elementSize, std::string_view bytes, const std::string& viewName) const {
    if (count == 0)
      return;
    // Checked in 64 bits after bounding count, so the product cannot wrap.
    bool fits = offset <= bytes.size() && count <= bytes.size() &&
                uint64_t(offset) + uint64_t(count - 1) * stride + elementSize <= bytes.size();
    if (!fits)
      fail(name + ": byteOffset " + std::to_string(offset) + " + count " + std::to_string(count) +
           " * stride " + std::to_string(stride) + " is past the end of " + viewName + " (" +
           std::to_string(bytes.size()) + " bytes)");
  }

  // Element `i` component `c` of a packed or strided array, converted to double; normalized
  // integers map to [0, 1] or [-1, 1] (spec 3.11).
  static double component(const char* element, int componentType, bool normalized, int c) {
    switch (componentType) {
    case kFloat: {
      float v;
      std::memcpy(&v, element + 4 * c, 4);
      return v;
    }
    case kUnsignedInt: {
      uint32_t v;
      std::memcpy(&v, element + 4 * c, 4);
      return v;
    }
    case kUnsignedShort: {
      uint16_t v;
      std::memcpy(&v, element + 2 * c, 2);
      return normalized ? v / 65535.0 : v;
    }
    case kShort: {
      int16_t v;
      std::memcpy(&v, element + 2 * c, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case kUnsignedByte: {
      uint8_t v = uint8_t(element[c]);
      return normalized ? v / 255.0 : v;
    }
    case kByte: {
      int8_t v = int8_t(element[c]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    default:
      return 0.0;
    }
  }

  // Reads accessor `index` as doubles (count * components), after checking its type is
  // `components` and its component type one of `allowed`. Applies sparse substitution.
  std::vector<double> readAccessor(int index, int components, std::initializer_list<int> allowed,
                                   const std::string& role) const {
    std::string name = accessorName(index);
    if (index < 0 || size_t(index) >= model_.accessors.size())
      fail(role + ": " + name + " does not exist (" + std::to_string(model_.accessors.size()) +
           " accessors)");
    const tinygltf::Accessor& accessor = model_.accessors[size_t(index)];
    if (componentCount(accessor.type) != components)
      fail(name + ": " + role + " has type " + typeName(componentCount(accessor.type)) +
           ", needs " + typeName(components));
    if (std::find(allowed.begin(), allowed.end(), accessor.componentType) == allowed.end()) {
      std::string list;
      for (int type : allowed)
        list += (list.empty() ? "" : ", ") + componentTypeName(type);
      fail(name + ": " + role + " component type " + std::to_string(accessor.componentType) + " (" +
           componentTypeName(accessor.componentType) + ") is not supported (need " + list + ")");
    }
    size_t elementSize = componentSize(accessor.componentType) * size_t(components);
    size_t count = accessor.count;
    std::vector<double> values;
    if (accessor.bufferView >= 0) {
      std::string_view bytes = bufferView(accessor.bufferView, name);
      const tinygltf::BufferView& view = model_.bufferViews[size_t(accessor.bufferView)];
      size_t stride = view.byteStride ? view.byteStride : elementSize;
      if (stride < elementSize)
        fail(name + ": bufferView " + std::to_string(accessor.bufferView) + " byteStride " +
             std::to_string(stride) + " is smaller than the element size " +
             std::to_string(elementSize));
      checkRange(name, accessor.byteOffset, count, stride, elementSize, bytes,
                 "bufferView " + std::to_string(accessor.bufferView));
      values.resize(count * size_t(components));
      for (size_t i = 0; i < count; ++i) {
        const char* element = bytes.data() + accessor.byteOffset + i * stride;
        for (int c = 0; c < components; ++c)
          values[i * size_t(components) + size_t(c)] =
              component(element, accessor.componentType, accessor.normalized, c);
      }
    } else {
      // No bufferView: all zeros unless sparse values replace some (spec 3.6.2.3).
      if (count > kMaxUnbackedAccessorValues / size_t(components))
        fail(name + ": count " + std::to_string(count) + " of " + typeName(components) +
             " is too large for an accessor without a bufferView (at most " +
             std::to_string(kMaxUnbackedAccessorValues / size_t(components)) + ")");
      values.assign(count * size_t(components), 0.0);
    }
    if (accessor.sparse.isSparse) {
      const auto& sparse = accessor.sparse;
      size_t sparseCount = size_t(std::max(sparse.count, 0));
      int indexType = sparse.indices.componentType;
      if (indexType != kUnsignedByte && indexType != kUnsignedShort && indexType != kUnsignedInt)
        fail(name + ": sparse index component type " + std::to_string(indexType) +
             " is not supported");
      std::string_view indexBytes = bufferView(sparse.indices.bufferView, name + " sparse indices");
      size_t indexSize = componentSize(indexType);
      checkRange(name + " sparse indices", size_t(sparse.indices.byteOffset), sparseCount,
                 indexSize, indexSize, indexBytes,
                 "bufferView " + std::to_string(sparse.indices.bufferView));
      std::string_view valueBytes = bufferView(sparse.values.bufferView, name + " sparse values");
      checkRange(name + " sparse values", size_t(sparse.values.byteOffset), sparseCount,
                 elementSize, elementSize, valueBytes,
                 "bufferView " + std::to_string(sparse.values.bufferView));
      for (size_t k = 0; k < sparseCount; ++k) {
        size_t target = size_t(component(
            indexBytes.data() + sparse.indices.byteOffset + k * indexSize, indexType, false, 0));
        if (target >= count)
          fail(name + ": sparse index " + std::to_string(target) + " is past the count " +
               std::to_string(count));
        const char* element = valueBytes.data() + sparse.values.byteOffset + k * elementSize;
        for (int c = 0; c < components; ++c)
          values[target * size_t(components) + size_t(c)] =
              component(element, accessor.componentType, accessor.normalized, c);
      }
    }
    return values;
  }

  glm::dmat4 localTransform(size_t nodeIndex) const;
  void buildHierarchy();
  void addPrimitive(size_t nodeIndex, size_t primitiveIndex, TriangleMesh& mesh);
  std::vector<glm::dmat4> jointMatrices(size_t skinIndex) const;
  void readJoints(Body& body) const;

  const std::string& path_;
  const tinygltf::Model& model_;
  std::vector<int> parent_;
  std::vector<glm::dmat4> world_;
};

glm::dmat4 GltfReader::localTransform(size_t nodeIndex) const {
  const tinygltf::Node& node = model_.nodes[nodeIndex];
  std::string name = "node " + std::to_string(nodeIndex);
  auto check = [&](const std::vector<double>& values, size_t needed, const char* what) {
    if (!values.empty() && values.size() != needed)
      fail(name + ": " + what + " has " + std::to_string(values.size()) + " numbers, needs " +
           std::to_string(needed));
    for (double v : values)
      if (!std::isfinite(v))
        fail(name + ": " + what + " is not finite");
  };
  check(node.matrix, 16, "matrix");
  check(node.translation, 3, "translation");
  check(node.rotation, 4, "rotation");
  check(node.scale, 3, "scale");
  if (!node.matrix.empty()) {
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c) // column-major, as glm
      for (int r = 0; r < 4; ++r)
        m[c][r] = node.matrix[size_t(c * 4 + r)];
    return m;
  }
  glm::dmat4 m(1.0);
  if (!node.rotation.empty()) {
    double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
    double length = std::sqrt(x * x + y * y + z * z + w * w);
    if (length > 0.0) {
      x /= length, y /= length, z /= length, w /= length;
    } else {
      w = 1.0;
    }
    // Rotation matrix of the unit quaternion (x, y, z, w), written by columns.
    m[0] = glm::dvec4(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0);
    m[1] = glm::dvec4(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0);
    m[2] = glm::dvec4(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0);
  }
  if (!node.scale.empty()) {
    m[0] *= node.scale[0];
    m[1] *= node.scale[1];
    m[2] *= node.scale[2];
  }
  if (!node.translation.empty())
    m[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
  return m;
}

// parent_ and world_ for every node, checking child indices, single parents and cycles.
void GltfReader::buildHierarchy() {
  size_t count = model_.nodes.size();
  parent_.assign(count, -1);
  for (size_t n = 0; n < count; ++n)
    for (int child : model_.nodes[n].children) {
      if (child < 0 || size_t(child) >= count)
        fail("node " + std::to_string(n) + ": child " + std::to_string(child) +
             " does not exist (" + std::to_string(count) + " nodes)");
      if (parent_[size_t(child)] >= 0 || size_t(child) == n)
        fail("node " + std::to_string(child) + " has more than one parent (node " +
             std::to_string(n) + " and node " + std::to_string(parent_[size_t(child)]) + ")");
      parent_[size_t(child)] = int(n);
    }
  world_.assign(count, glm::dmat4(1.0));
  std::vector<bool> done(count, false);
  std::vector<size_t> stack;
  for (size_t n = 0; n < count; ++n)
    if (parent_[n] < 0)
      stack.push_back(n);
  size_t reached = 0;
  while (!stack.empty()) {
    size_t n = stack.back();
    stack.pop_back();
    done[n] = true;
    ++reached;
    glm::dmat4 local = localTransform(n);
    world_[n] = parent_[n] < 0 ? local : world_[size_t(parent_[n])] * local;
    for (int child : model_.nodes[n].children)
      stack.push_back(size_t(child));
  }
  if (reached < count)
    for (size_t n = 0; n < count; ++n)
      if (!done[n])
        fail("node " + std::to_string(n) + " is part of a cycle in the node hierarchy");
}

void GltfReader::addPrimitive(size_t nodeIndex, size_t primitiveIndex, TriangleMesh& mesh) {
  const tinygltf::Node& node = model_.nodes[nodeIndex];
  const tinygltf::Mesh& source = model_.meshes[size_t(node.mesh)];
  const tinygltf::Primitive& primitive = source.primitives[primitiveIndex];
  std::string where =
      (source.name.empty() ? "mesh " + std::to_string(node.mesh) : "mesh '" + source.name + "'") +
      " primitive " + std::to_string(primitiveIndex);
  int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE ||
      mode == TINYGLTF_MODE_LINE_LOOP || mode == 3 /* LINE_STRIP */)
    return;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    fail(where + ": mode " + std::to_string(mode) + " is not a glTF primitive mode");
  auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end())
    return; // spec 3.7.2.1: a primitive without positions is not rendered
  std::vector<double> raw = readAccessor(position->second, 3, {kFloat}, "POSITION");
  size_t vertexCount = raw.size() / 3;
  for (size_t v = 0; v < vertexCount; ++v)
    if (!std::isfinite(raw[3 * v]) || !std::isfinite(raw[3 * v + 1]) ||
        !std::isfinite(raw[3 * v + 2]))
      fail(where + ": vertex " + std::to_string(v) + " has a non-finite position");

  std::vector<uint32_t> corners;
  if (primitive.indices >= 0) {
    std::vector<double> values = readAccessor(
        primitive.indices, 1, {kUnsignedByte, kUnsignedShort, kUnsignedInt}, "indices");
    corners.resize(values.size());
    for (size_t i = 0; i < values.size(); ++i) {
      if (values[i] >= double(vertexCount))
        fail(accessorName(primitive.indices) + ": index " + std::to_string(uint64_t(values[i])) +
             " is past the vertex count " + std::to_string(vertexCount));
      corners[i] = uint32_t(values[i]);
    }
  } else {
    corners.resize(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i)
      corners[i] = uint32_t(i);
  }

  // Corner lists of every mode as a triangle list (spec 3.7.2.1 gives each mode's triangles).
  std::vector<uint32_t> triangles;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (corners.size() % 3 != 0)
      fail(where + ": " + std::to_string(corners.size()) +
           " corners is not a multiple of 3 for TRIANGLES");
    triangles = std::move(corners);
  } else {
    for (size_t i = 0; i + 2 < corners.size(); ++i) {
      uint32_t a, b, c;
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        a = corners[i];
        b = corners[i + 1 + i % 2];
        c = corners[i + 2 - i % 2];
      } else {
        a = corners[i + 1];
        b = corners[i + 2];
        c = corners[0];
      }
      triangles.insert(triangles.end(), {a, b, c});
    }
  }

  // World positions: skinned (linear blend skinning in the scene's pose) or node transform.
  std::vector<glm::dvec3> world(vertexCount);
  bool flip = false;
  auto joints = primitive.attributes.find("JOINTS_0");
  auto weights = primitive.attributes.find("WEIGHTS_0");
  if (node.skin >= 0 && joints != primitive.attributes.end() &&
      weights != primitive.attributes.end()) {
    if (size_t(node.skin) >= model_.skins.size())
      fail("node " + std::to_string(nodeIndex) + ": skin " + std::to_string(node.skin) +
           " does not exist (" + std::to_string(model_.skins.size()) + " skins)");
    std::vector<glm::dmat4> skinMatrices = jointMatrices(size_t(node.skin));
    std::vector<double> jointIndex =
        readAccessor(joints->second, 4, {kUnsignedByte, kUnsignedShort}, "JOINTS_0");
    std::vector<double> jointWeight =
        readAccessor(weights->second, 4, {kFloat, kUnsignedByte, kUnsignedShort}, "WEIGHTS_0");
    if (jointIndex.size() / 4 < vertexCount || jointWeight.size() / 4 < vertexCount)
      fail(where + ": JOINTS_0 or WEIGHTS_0 has fewer elements than POSITION (" +
           std::to_string(vertexCount) + ")");
    for (size_t v = 0; v < vertexCount; ++v) {
      glm::dvec4 p(raw[3 * v], raw[3 * v + 1], raw[3 * v + 2], 1.0);
      glm::dvec4 sum(0.0);
      double total = 0.0;
      for (size_t k = 0; k < 4; ++k) {
        double w = jointWeight[4 * v + k];
        if (w == 0.0)
          continue;
        size_t j = size_t(jointIndex[4 * v + k]);
        if (j >= skinMatrices.size())
          fail(accessorName(joints->second) + ": joint " + std::to_string(j) +
               " is past the skin's joint count " + std::to_string(skinMatrices.size()));
        sum += w * (skinMatrices[j] * p);
        total += w;
      }
      world[v] = total > 0.0 ? glm::dvec3(sum) / total : glm::dvec3(p);
    }
  } else {
    const glm::dmat4& m = world_[nodeIndex];
    for (size_t v = 0; v < vertexCount; ++v)
      world[v] = glm::dvec3(m * glm::dvec4(raw[3 * v], raw[3 * v + 1], raw[3 * v + 2], 1.0));
    flip = glm::determinant(glm::dmat3(m)) < 0.0;
  }

  size_t base = mesh.positions.size();
  if (base + vertexCount >= std::numeric_limits<uint32_t>::max())
    fail(where + ": the merged mesh has more vertices than uint32 indices address");
  for (size_t v = 0; v < vertexCount; ++v) {
    glm::vec3 p(world[v]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail(where + ": vertex " + std::to_string(v) +
           " has a non-finite position after its node transform");
    mesh.positions.push_back(p);
  }
  mesh.indices.reserve(mesh.indices.size() + triangles.size());
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    // A mirroring transform turns counter-clockwise into clockwise: swap two corners back.
    mesh.indices.push_back(uint32_t(base) + triangles[t]);
    mesh.indices.push_back(uint32_t(base) + triangles[t + (flip ? 2 : 1)]);
    mesh.indices.push_back(uint32_t(base) + triangles[t + (flip ? 1 : 2)]);
  }
}

// jointWorld * inverseBindMatrix for each joint of a skin (spec 3.8.3).
std::vector<glm::dmat4> GltfReader::jointMatrices(size_t skinIndex) const {
  const tinygltf::Skin& skin = model_.skins[skinIndex];
  std::string name = "skin " + std::to_string(skinIndex);
  std::vector<double> inverseBind;
  if (skin.inverseBindMatrices >= 0) {
    inverseBind = readAccessor(skin.inverseBindMatrices, 16, {kFloat}, "inverseBindMatrices");
    if (inverseBind.size() / 16 < skin.joints.size())
      fail(name + ": " + std::to_string(inverseBind.size() / 16) + " inverseBindMatrices for " +
           std::to_string(skin.joints.size()) + " joints");
  }
  std::vector<glm::dmat4> matrices;
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    int node = skin.joints[j];
    if (node < 0 || size_t(node) >= model_.nodes.size())
      fail(name + ": joint " + std::to_string(j) + " is node " + std::to_string(node) +
           ", which does not exist (" + std::to_string(model_.nodes.size()) + " nodes)");
    glm::dmat4 ibm(1.0);
    if (!inverseBind.empty())
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
          ibm[c][r] = inverseBind[16 * j + size_t(c * 4 + r)];
    matrices.push_back(world_[size_t(node)] * ibm);
  }
  return matrices;
}

void GltfReader::readJoints(Body& body) const {
  std::map<int, int> jointOfNode; // node index -> index in body.joints
  std::vector<int> nodeOfJoint;
  for (size_t s = 0; s < model_.skins.size(); ++s) {
    const tinygltf::Skin& skin = model_.skins[s];
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      int node = skin.joints[j];
      if (node < 0 || size_t(node) >= model_.nodes.size())
        fail("skin " + std::to_string(s) + ": joint " + std::to_string(j) + " is node " +
             std::to_string(node) + ", which does not exist (" +
             std::to_string(model_.nodes.size()) + " nodes)");
      if (jointOfNode.emplace(node, int(nodeOfJoint.size())).second)
        nodeOfJoint.push_back(node);
    }
  }
  // The nearest ancestor that is a joint, for every node, parents before children, so a deep
  // chain of nodes costs O(nodes), not O(nodes * depth).
  std::vector<int> nearestJoint(model_.nodes.size(), -2); // -2: not computed yet
  std::vector<size_t> chain;
  auto jointAbove = [&](size_t node) {
    chain.clear();
    int up = parent_[node];
    while (up >= 0 && nearestJoint[size_t(up)] == -2) {
      chain.push_back(size_t(up));
      up = parent_[size_t(up)];
    }
    int found = up < 0 ? -1 : nearestJoint[size_t(up)];
    // Resolve the chain from the top down: each node's answer is itself if it is a joint.
    for (auto n = chain.rbegin(); n != chain.rend(); ++n) {
      auto joint = jointOfNode.find(int(*n));
      if (joint != jointOfNode.end())
        found = joint->second;
      nearestJoint[*n] = found;
    }
    return found;
  };
  for (size_t j = 0; j < nodeOfJoint.size(); ++j) {
    size_t node = size_t(nodeOfJoint[j]);
    Joint joint;
    joint.name =
        model_.nodes[node].name.empty() ? "joint" + std::to_string(j) : model_.nodes[node].name;
    joint.position = glm::vec3(world_[node][3]);
    joint.parent = jointAbove(node);
    body.joints.push_back(joint);
  }
}

Body GltfReader::read() {
  Body body;
  buildHierarchy();
  // The scene to show: the default one, else scene 0, else every root node.
  std::vector<int> roots;
  if (!model_.scenes.empty()) {
    int scene = model_.defaultScene;
    if (scene >= int(model_.scenes.size()))
      fail("the default scene " + std::to_string(scene) + " does not exist (" +
           std::to_string(model_.scenes.size()) + " scenes)");
    roots = model_.scenes[size_t(std::max(scene, 0))].nodes;
  } else {
    for (size_t n = 0; n < model_.nodes.size(); ++n)
      if (parent_[n] < 0)
        roots.push_back(int(n));
  }
  std::vector<size_t> stack;
  for (auto root = roots.rbegin(); root != roots.rend(); ++root) {
    if (*root < 0 || size_t(*root) >= model_.nodes.size())
      fail("scene node " + std::to_string(*root) + " does not exist (" +
           std::to_string(model_.nodes.size()) + " nodes)");
    stack.push_back(size_t(*root));
  }
  // Visited in depth-first order, children in file order, so the merged mesh is deterministic.
  std::vector<bool> seen(model_.nodes.size(), false);
  while (!stack.empty()) {
    size_t n = stack.back();
    stack.pop_back();
    if (seen[n])
      fail("node " + std::to_string(n) + " is listed twice in the scene");
    seen[n] = true;
    const tinygltf::Node& node = model_.nodes[n];
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model_.meshes.size())
        fail("node " + std::to_string(n) + ": mesh " + std::to_string(node.mesh) +
             " does not exist (" + std::to_string(model_.meshes.size()) + " meshes)");
      for (size_t p = 0; p < model_.meshes[size_t(node.mesh)].primitives.size(); ++p)
        addPrimitive(n, p, body.mesh);
    }
    for (auto child = node.children.rbegin(); child != node.children.rend(); ++child)
      stack.push_back(size_t(*child));
  }
  if (body.mesh.indices.empty())
    fail("no triangles in the scene (no primitive of mode TRIANGLES, TRIANGLE_STRIP or "
         "TRIANGLE_FAN with positions)");
  readJoints(body);
  return body;
}

} // namespace

Body loadGltf(const std::string& path) {
  std::string bytes = readWholeFile(path);
  // The first bytes decide, so a text glTF named .glb still loads; but a .glb that is neither
  // is reported as a broken GLB, not as malformed JSON.
  bool binary = bytes.size() >= 4 && readU32(bytes, 0) == kGlbMagic;
  const std::string extension = lowerExtension(path);
  size_t firstText = bytes.find_first_not_of(" \t\r\n");
  bool looksLikeJson = firstText != std::string::npos && bytes[firstText] == '{';
  if (!binary && extension == ".glb" && !looksLikeJson)
    binary = true; // glbJson reports the short file or the missing magic
  std::string_view json = binary ? glbJson(path, bytes) : std::string_view(bytes);
  checkJson(path, json);

  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw InputError(path + ": larger than 4 GiB");
  FolderGuard guard;
  std::error_code error;
  fs::path folder = fs::absolute(path, error).parent_path();
  guard.folder = fs::weakly_canonical(folder, error);
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(
      {guardFileExists, guardExpandFilePath, guardReadWholeFile, guardWriteWholeFile, &guard});
  loader.SetImageLoader(skipImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = binary
                ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                              reinterpret_cast<const unsigned char*>(bytes.data()),
                                              (unsigned int)bytes.size(), folder.string())
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                             (unsigned int)bytes.size(), folder.string());
  if (!ok)
    throw InputError(
        path + ": " +
        (err.empty() ? std::string("tinygltf cannot parse the file") : json_input::oneLine(err)));
  Body body = GltfReader(path, model).read();
  body.name = fs::path(path).stem().string();
  return body;
}

} // namespace gs

// ---------------------------------------------------------------------------------------------
// Writer. One buffer; each attribute gets its own tightly packed bufferView, every one a multiple
// of 4 bytes long, so all views and accessors stay 4-byte aligned without padding.

namespace gs {

namespace {

std::string base64(const std::string& bytes) {
  static const char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8 |
                 uint32_t(uint8_t(bytes[i + 2]));
    out += kDigits[v >> 18 & 63];
    out += kDigits[v >> 12 & 63];
    out += kDigits[v >> 6 & 63];
    out += kDigits[v & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size())
      v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out += kDigits[v >> 18 & 63];
    out += kDigits[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kDigits[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

class GltfWriter {
public:
  Json build(const ExportScene& scene) {
    Json meshes = Json::array(), materials = Json::array(), nodes = Json::array(),
         sceneNodes = Json::array();
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
      const ExportMesh& mesh = scene.meshes[m];
      std::string name = mesh.name.empty() ? "mesh" + std::to_string(m) : mesh.name;
      Json attributes = Json::object();
      attributes["POSITION"] = addPositions(mesh.positions);
      if (!mesh.normals.empty()) {
        std::vector<glm::vec3> normals(mesh.normals.size());
        std::transform(mesh.normals.begin(), mesh.normals.end(), normals.begin(),
                       detail::exportNormal);
        attributes["NORMAL"] =
            addArray(normals.data(), normals.size(), "VEC3", kFloat, sizeof(glm::vec3), 34962);
      }
      if (!mesh.uvs.empty())
        attributes["TEXCOORD_0"] =
            addArray(mesh.uvs.data(), mesh.uvs.size(), "VEC2", kFloat, sizeof(glm::vec2), 34962);
      int indices = addArray(mesh.indices.data(), mesh.indices.size(), "SCALAR", kUnsignedInt,
                             sizeof(uint32_t), 34963);
      auto unit = [](float v) { return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f; };
      Json material = {{"name", name},
                       {"pbrMetallicRoughness",
                        {{"baseColorFactor",
                          {unit(mesh.baseColor.x), unit(mesh.baseColor.y), unit(mesh.baseColor.z),
                           unit(mesh.baseColor.w)}},
                         {"metallicFactor", unit(mesh.metallic)},
                         {"roughnessFactor", unit(mesh.roughness)}}},
                       {"doubleSided", mesh.doubleSided}};
      if (mesh.baseColor.w < 1.0f)
        material["alphaMode"] = "BLEND";
      materials.push_back(material);
      meshes.push_back({{"name", name},
                        {"primitives",
                         {{{"attributes", attributes},
                           {"indices", indices},
                           {"material", int(m)},
                           {"mode", 4}}}}});
      sceneNodes.push_back(int(nodes.size()));
      nodes.push_back({{"name", name}, {"mesh", int(m)}});
    }
    // Joints: node k of the hierarchy is joint k, translation relative to its parent joint.
    size_t firstJoint = nodes.size();
    for (const Joint& joint : scene.joints) {
      glm::vec3 t = joint.position;
      if (joint.parent >= 0)
        t -= scene.joints[size_t(joint.parent)].position;
      Json node = {{"name", joint.name}};
      if (t != glm::vec3(0.0f))
        node["translation"] = {t.x, t.y, t.z};
      nodes.push_back(node);
    }
    for (size_t j = 0; j < scene.joints.size(); ++j) {
      int parent = scene.joints[j].parent;
      if (parent < 0)
        sceneNodes.push_back(int(firstJoint + j));
      else
        nodes[firstJoint + size_t(parent)]["children"].push_back(int(firstJoint + j));
    }

    Json root = {{"asset", {{"version", "2.0"}, {"generator", scene.generator}}}};
    // Empty arrays are invalid glTF: a top-level array is written only when it has items.
    if (!nodes.empty()) {
      root["scene"] = 0;
      root["scenes"] = {{{"nodes", sceneNodes}}};
      root["nodes"] = nodes;
    }
    if (!meshes.empty()) {
      root["meshes"] = meshes;
      root["materials"] = materials;
      root["accessors"] = accessors_;
      root["bufferViews"] = bufferViews_;
      root["buffers"] = {{{"byteLength", binary_.size()}}};
    }
    return root;
  }

  std::string& binary() { return binary_; }

private:
  int addView(const void* data, size_t bytes, int target) {
    Json view = {{"buffer", 0}, {"byteLength", bytes}, {"target", target}};
    if (!binary_.empty())
      view["byteOffset"] = binary_.size();
    binary_.append(static_cast<const char*>(data), bytes);
    bufferViews_.push_back(view);
    return int(bufferViews_.size() - 1);
  }

  int addArray(const void* data, size_t count, const char* type, int componentType,
               size_t elementSize, int target) {
    int view = addView(data, count * elementSize, target);
    accessors_.push_back(
        {{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}});
    return int(accessors_.size() - 1);
  }

  int addPositions(const std::vector<glm::vec3>& positions) {
    int accessor =
        addArray(positions.data(), positions.size(), "VEC3", kFloat, sizeof(glm::vec3), 34962);
    Bounds bounds;
    for (glm::vec3 p : positions)
      bounds.extend(p);
    accessors_[size_t(accessor)]["min"] = {bounds.min.x, bounds.min.y, bounds.min.z};
    accessors_[size_t(accessor)]["max"] = {bounds.max.x, bounds.max.y, bounds.max.z};
    return accessor;
  }

  Json accessors_ = Json::array();
  Json bufferViews_ = Json::array();
  std::string binary_;
};

void appendU32(std::string& out, uint32_t value) {
  char bytes[4];
  std::memcpy(bytes, &value, 4);
  out.append(bytes, 4);
}

} // namespace

void saveGltf(const ExportScene& scene, const std::string& path) {
  for (size_t m = 0; m < scene.meshes.size(); ++m)
    detail::checkExportMesh(scene.meshes[m], m, path);
  detail::checkExportJoints(scene.joints, path);
  checkOutputFile(path, "glTF", {".glb", ".gltf"});
  const std::string extension = lowerExtension(path);
  GltfWriter writer;
  Json root = writer.build(scene);
  std::string& binary = writer.binary();
  // Invalid UTF-8 in a name becomes U+FFFD instead of an exception.
  auto dump = [](const Json& json) {
    return json.dump(-1, ' ', false, Json::error_handler_t::replace);
  };
  if (extension == ".gltf") {
    if (root.contains("buffers"))
      root["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(binary);
    std::string text = dump(root);
    writeFileAtomically(
        path, [&](std::ostream& out) { out.write(text.data(), std::streamsize(text.size())); });
    return;
  }
  std::string json = dump(root);
  json.append((4 - json.size() % 4) % 4, ' '); // spec 4.4.3: JSON chunk padded with spaces
  binary.append((4 - binary.size() % 4) % 4, '\0');
  uint64_t total = 12 + 8 + json.size() + (binary.empty() ? 0 : 8 + binary.size());
  if (total > std::numeric_limits<uint32_t>::max())
    throw InputError(path + ": the scene needs " + std::to_string(total) +
                     " bytes, more than a .glb can hold (4 GiB)");
  std::string header;
  appendU32(header, kGlbMagic);
  appendU32(header, 2);
  appendU32(header, uint32_t(total));
  appendU32(header, uint32_t(json.size()));
  appendU32(header, kGlbChunkJson);
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(header.data(), std::streamsize(header.size()));
    out.write(json.data(), std::streamsize(json.size()));
    if (!binary.empty()) {
      std::string chunk;
      appendU32(chunk, uint32_t(binary.size()));
      appendU32(chunk, kGlbChunkBin);
      out.write(chunk.data(), 8);
      out.write(binary.data(), std::streamsize(binary.size()));
    }
  });
}

} // namespace gs
