// Body file dispatch and the helpers the glTF and OBJ readers share.
#include "body_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "error.h"
#include "file_util.h"

namespace gs {

std::string readWholeFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw InputError(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path + ": cannot open the file (missing or unreadable)");
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0)
    throw InputError(path + ": cannot read the file");
  // Checked before the allocation: glTF addresses at most 4 GiB, and an OBJ that large would
  // need several times its size in memory once parsed.
  constexpr uint64_t kMaxFileBytes = (uint64_t(1) << 32) - 1;
  if (uint64_t(size) > kMaxFileBytes)
    throw InputError(path + ": the file is " + std::to_string(uint64_t(size)) +
                     " bytes; files up to 4 GiB (" + std::to_string(kMaxFileBytes) +
                     " bytes) are read");
  std::string bytes(size_t(size), '\0');
  if (size > 0 && !in.read(bytes.data(), size))
    throw InputError(path + ": cannot read the file");
  if (bytes.empty())
    throw InputError(path + ": empty file");
  return bytes;
}

Body loadBody(const std::string& path) {
  const std::string extension = lowerExtension(path);
  if (extension == ".gltf" || extension == ".glb")
    return loadGltf(path);
  if (extension == ".obj")
    return loadObj(path);
  throw InputError(path + ": unsupported file type '" + extension + "' (need .gltf, .glb or .obj)");
}

} // namespace gs

namespace gs::detail {

void checkExportMesh(const ExportMesh& mesh, size_t meshIndex, const std::string& path) {
  std::string where = path + ": mesh " + std::to_string(meshIndex) + " '" + mesh.name + "': ";
  size_t n = mesh.positions.size();
  if (!mesh.normals.empty() && mesh.normals.size() != n)
    throw InputError(where + std::to_string(mesh.normals.size()) + " normals for " +
                     std::to_string(n) + " positions");
  if (!mesh.uvs.empty() && mesh.uvs.size() != n)
    throw InputError(where + std::to_string(mesh.uvs.size()) + " uvs for " + std::to_string(n) +
                     " positions");
  if (mesh.indices.empty())
    throw InputError(where + "no triangles");
  if (mesh.indices.size() % 3 != 0)
    throw InputError(where + std::to_string(mesh.indices.size()) +
                     " indices is not a multiple of 3");
  if (n >= std::numeric_limits<uint32_t>::max())
    throw InputError(where + std::to_string(n) + " vertices is more than uint32 indices address");
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] >= n)
      throw InputError(where + "index " + std::to_string(mesh.indices[i]) +
                       " is past the vertex count " + std::to_string(n));
  for (size_t i = 0; i < n; ++i) {
    glm::vec3 p = mesh.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError(where + "vertex " + std::to_string(i) + " has a non-finite position");
  }
  for (size_t i = 0; i < mesh.uvs.size(); ++i)
    if (!std::isfinite(mesh.uvs[i].x) || !std::isfinite(mesh.uvs[i].y))
      throw InputError(where + "vertex " + std::to_string(i) + " has a non-finite uv");
}

void checkExportJoints(const std::vector<Joint>& joints, const std::string& path) {
  for (size_t i = 0; i < joints.size(); ++i) {
    const Joint& joint = joints[i];
    std::string where = path + ": joint " + std::to_string(i) + " '" + joint.name + "': ";
    if (joint.parent < -1 || joint.parent >= int(joints.size()))
      throw InputError(where + "parent " + std::to_string(joint.parent) + " is out of range (" +
                       std::to_string(joints.size()) + " joints)");
    glm::vec3 p = joint.position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError(where + "non-finite position");
    // Walking up more steps than there are joints means the parents form a cycle.
    int steps = 0;
    for (int k = joint.parent; k >= 0; k = joints[size_t(k)].parent)
      if (++steps > int(joints.size()))
        throw InputError(where + "its parents form a cycle");
  }
}

glm::vec3 exportNormal(glm::vec3 n) {
  float length = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  if (!(length > 0.0f) || !std::isfinite(length))
    return glm::vec3(0.0f, 1.0f, 0.0f);
  return n / length;
}

} // namespace gs::detail
