#include "model/io/obj_export.h"

#include "model/core/atomic_file.h"
#include "model/geometry/mesh_io.h"
#include "model/io/export_text.h"

namespace n3dmm {

using export_text::oneLine;

std::string objExportText(const ExportMesh& mesh, const ExportInfo& info) {
  const std::vector<float> normals = exportNormals(mesh);
  const bool coloured = !mesh.colours.empty();
  ObjExtras extras;
  extras.comments = exportCommentLines(info);
  extras.comments.push_back(std::to_string(mesh.vertexCount()) + " vertices, " +
                            std::to_string(mesh.triangles.size()) +
                            (coloured ? " triangles; vertex colours as 'v x y z r g b' (sRGB, 0-1)" : " triangles"));
  if (!mesh.errors.empty()) {
    extras.comments.push_back("per-vertex errors are not stored in OBJ; export PLY (quality) or glTF");
  }
  extras.objectName = oneLine(info.name);
  extras.normals = &normals;
  if (coloured) extras.colours = &mesh.colours;
  return objFileText(mesh.positions, mesh.triangles, extras);
}

void writeObjExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info) {
  validateExportMesh(mesh, path);
  const std::string text = objExportText(mesh, info);
  writeFileAtomically(path, [&](std::ostream& stream) {
    stream.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

}  // namespace n3dmm
