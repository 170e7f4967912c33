#include "model/io/ply_export.h"

#include <cmath>
#include <cstring>

#include "model/core/atomic_file.h"

namespace n3dmm {
namespace {

void appendLittleEndian(std::string& out, uint32_t bits) {
  for (int shift = 0; shift < 32; shift += 8) out += static_cast<char>((bits >> shift) & 0xffu);
}

void appendFloatBits(std::string& out, float value) {
  uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  appendLittleEndian(out, bits);
}

char colourByte(float c) {
  return static_cast<char>(static_cast<unsigned char>(std::lround(static_cast<double>(c) * 255.0)));
}

}  // namespace

std::string plyExportBytes(const ExportMesh& mesh, const ExportInfo& info) {
  const std::vector<float> normals = exportNormals(mesh);
  const size_t vertexCount = mesh.vertexCount();
  const bool coloured = !mesh.colours.empty();
  const bool hasErrors = !mesh.errors.empty();

  std::string out = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& line : exportCommentLines(info)) out += "comment " + line + "\n";
  if (hasErrors) out += "comment quality: the raw per-vertex error (data units) behind the colours\n";
  out += "element vertex " + std::to_string(vertexCount) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (coloured) out += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  if (hasErrors) out += "property float quality\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";

  const size_t vertexBytes = 24 + (coloured ? 4 : 0) + (hasErrors ? 4 : 0);
  out.reserve(out.size() + vertexCount * vertexBytes + mesh.triangles.size() * 13);
  for (size_t v = 0; v < vertexCount; ++v) {
    for (size_t axis = 0; axis < 3; ++axis) appendFloatBits(out, mesh.positions[3 * v + axis]);
    for (size_t axis = 0; axis < 3; ++axis) appendFloatBits(out, normals[3 * v + axis]);
    if (coloured) {
      for (size_t channel = 0; channel < 3; ++channel) out += colourByte(mesh.colours[3 * v + channel]);
      out += static_cast<char>(static_cast<unsigned char>(255));
    }
    if (hasErrors) appendFloatBits(out, mesh.errors[v]);
  }
  for (const Triangle& triangle : mesh.triangles) {
    out += static_cast<char>(3);
    for (int32_t index : triangle) appendLittleEndian(out, static_cast<uint32_t>(index));
  }
  return out;
}

void writePlyExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info) {
  validateExportMesh(mesh, path);
  const std::string bytes = plyExportBytes(mesh, info);
  writeFileAtomically(path, [&](std::ostream& stream) {
    stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace n3dmm
