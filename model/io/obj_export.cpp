#include "model/io/obj_export.h"

#include "model/core/atomic_file.h"
#include "model/io/export_text.h"

namespace n3dmm {

using export_text::appendFloat;
using export_text::appendInteger;
using export_text::oneLine;

std::string objExportText(const ExportMesh& mesh, const ExportInfo& info) {
  const std::vector<float> normals = exportNormals(mesh);
  const size_t vertexCount = mesh.vertexCount();
  const bool coloured = !mesh.colours.empty();
  std::string out;
  out.reserve(vertexCount * (coloured ? 80 : 56) + mesh.triangles.size() * 40 + 512);
  for (const std::string& line : exportCommentLines(info)) out += "# " + line + "\n";
  out += "# ";
  appendInteger(out, static_cast<int64_t>(vertexCount));
  out += " vertices, ";
  appendInteger(out, static_cast<int64_t>(mesh.triangles.size()));
  out += coloured ? " triangles; vertex colours as 'v x y z r g b' (sRGB, 0-1)\n" : " triangles\n";
  if (!mesh.errors.empty()) out += "# per-vertex errors are not stored in OBJ; export PLY (quality) or glTF\n";
  out += "o ";
  out += oneLine(info.name);
  out += '\n';
  for (size_t v = 0; v < vertexCount; ++v) {
    out += 'v';
    for (size_t axis = 0; axis < 3; ++axis) {
      out += ' ';
      appendFloat(out, mesh.positions[3 * v + axis]);
    }
    if (coloured) {
      for (size_t channel = 0; channel < 3; ++channel) {
        out += ' ';
        appendFloat(out, mesh.colours[3 * v + channel]);
      }
    }
    out += '\n';
  }
  for (size_t v = 0; v < vertexCount; ++v) {
    out += "vn";
    for (size_t axis = 0; axis < 3; ++axis) {
      out += ' ';
      appendFloat(out, normals[3 * v + axis]);
    }
    out += '\n';
  }
  // One smoothing group: Blender and others shade faces outside any group flat, whatever the normals say.
  out += "s 1\n";
  for (const Triangle& triangle : mesh.triangles) {
    out += 'f';
    for (int32_t index : triangle) {
      out += ' ';
      appendInteger(out, int64_t{index} + 1);
      out += "//";
      appendInteger(out, int64_t{index} + 1);
    }
    out += '\n';
  }
  return out;
}

void writeObjExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info) {
  validateExportMesh(mesh, path);
  const std::string text = objExportText(mesh, info);
  writeFileAtomically(path, [&](std::ostream& stream) {
    stream.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

}  // namespace n3dmm
