// OBJ and PLY export read back by an independent reader (OpenMesh) and by n3dmm's own, the heatmap
// colours and raw errors, input validation, and atomic writes on unwritable paths and full disks.

// OpenMesh's vector types leave their components uninitialised by design, and its property containers
// copy a default-constructed one; GCC 12 reports that from inside the standard library. First, so that it
// covers the standard headers too.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "model/io/export_mesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "model/core/atomic_file.h"
#include "model/geometry/mesh_io.h"
#include "model/geometry/vertex_normals.h"
#include "model/io/obj_export.h"
#include "model/io/ply_export.h"
#include "model/format/checkpoint.h"
#include "tests/model/geometry/test_meshes.h"
#include "tests/model/io/export_test_support.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

struct FloatColourTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3f Color;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Color);
};
struct ByteColourTraits : OpenMesh::DefaultTraits {
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Color);
};
using FloatColourMesh = OpenMesh::TriMesh_ArrayKernelT<FloatColourTraits>;
using ByteColourMesh = OpenMesh::TriMesh_ArrayKernelT<ByteColourTraits>;

// The bundled default model: its template and one of its bundled test meshes, the real export input.
const Checkpoint& defaultCheckpoint() {
  static const Checkpoint checkpoint =
      loadCheckpoint(fs::path(N3DMM_SOURCE_DIR) / "resources" / "default-face-model.n3dmm");
  return checkpoint;
}

// A face of the default model with errors that vary over it (distance from the first vertex, in data
// units) so that the heatmap spans the colour map.
ExportMesh faceHeatmapMesh(ColourMap map = ColourMap::Viridis) {
  const Checkpoint& checkpoint = defaultCheckpoint();
  const size_t v = checkpoint.templateMesh.vertexCount();
  const float* sample = checkpoint.sampleMeshes.mesh(3, v);
  std::vector<float> positions(sample, sample + v * 3);
  std::vector<float> errors(v);
  for (size_t i = 0; i < v; ++i) {
    const float dx = positions[3 * i] - positions[0], dy = positions[3 * i + 1] - positions[1];
    errors[i] = std::sqrt(dx * dx + dy * dy) / 50.0f;
  }
  return makeHeatmapExportMesh(std::move(positions), checkpoint.templateMesh.triangles, std::move(errors), 0.0f, 2.0f,
                               map);
}

template <typename OpenMeshType>
OpenMeshType readWithOpenMesh(const fs::path& path, OpenMesh::IO::Options options) {
  OpenMeshType mesh;
  mesh.request_vertex_colors();
  mesh.request_vertex_normals();
  const bool read = OpenMesh::IO::read_mesh(mesh, path.string(), options);
  EXPECT_TRUE(read) << path;
  return mesh;
}

template <typename OpenMeshType>
std::vector<Triangle> openMeshTriangles(const OpenMeshType& mesh) {
  std::vector<Triangle> triangles;
  for (const auto face : mesh.faces()) {
    Triangle t{};
    int corner = 0;
    for (const auto vertex : mesh.fv_range(face)) {
      if (corner < 3) t[static_cast<size_t>(corner)] = vertex.idx();
      ++corner;
    }
    EXPECT_EQ(corner, 3);
    triangles.push_back(t);
  }
  return triangles;
}

class ExportMeshTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("n3dmm-export-" + std::to_string(::getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  fs::path path(const std::string& name) const { return directory_ / name; }
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_)) names.insert(entry.path().filename().string());
    return names;
  }
  fs::path directory_;
};

TEST_F(ExportMeshTest, FormatFollowsTheExtensionCaseInsensitively) {
  EXPECT_EQ(exportFormatForPath("a/face.obj"), ExportFormat::Obj);
  EXPECT_EQ(exportFormatForPath("face.PLY"), ExportFormat::Ply);
  EXPECT_EQ(exportFormatForPath("face.Glb"), ExportFormat::Glb);
  EXPECT_EQ(exportFormatForPath("face.gltf"), ExportFormat::Gltf);
  try {
    exportFormatForPath("face.stl");
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("face.stl"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(".obj, .ply, .glb, .gltf"), std::string::npos) << error.what();
  }
}

TEST_F(ExportMeshTest, GltfIsInMetresFromTheDataUnitsAndObjAndPlyKeepThem) {
  EXPECT_EQ(metresPerUnit("mm"), 0.001);
  EXPECT_EQ(metresPerUnit("Millimetres"), 0.001);
  EXPECT_EQ(metresPerUnit("cm"), 0.01);
  EXPECT_EQ(metresPerUnit("meters"), 1.0);
  EXPECT_EQ(metresPerUnit("inches"), 0.0254);
  EXPECT_FALSE(metresPerUnit("units"));
  EXPECT_FALSE(metresPerUnit(""));
  EXPECT_FALSE(metresPerUnit("parsecs"));

  EXPECT_EQ(exportScaleFor(ExportFormat::Glb, "mm", std::nullopt).factor, 0.001);
  EXPECT_EQ(exportScaleFor(ExportFormat::Gltf, "cm", std::nullopt).factor, 0.01);
  EXPECT_NE(exportScaleFor(ExportFormat::Glb, "mm", std::nullopt).description.find("metres"), std::string::npos);
  const ExportScale unknown = exportScaleFor(ExportFormat::Glb, "units", std::nullopt);
  EXPECT_EQ(unknown.factor, 1.0);
  EXPECT_NE(unknown.description.find("unknown"), std::string::npos) << unknown.description;
  EXPECT_EQ(exportScaleFor(ExportFormat::Obj, "mm", std::nullopt).factor, 1.0);
  EXPECT_EQ(exportScaleFor(ExportFormat::Ply, "mm", std::nullopt).factor, 1.0);
  // An explicit scale wins in every format; a scale that is not a positive number is refused.
  EXPECT_EQ(exportScaleFor(ExportFormat::Glb, "mm", 1.0).factor, 1.0);
  EXPECT_EQ(exportScaleFor(ExportFormat::Obj, "mm", 0.1).factor, 0.1);
  EXPECT_THROW(exportScaleFor(ExportFormat::Obj, "mm", 0.0), std::invalid_argument);
  EXPECT_THROW(exportScaleFor(ExportFormat::Obj, "mm", -2.0), std::invalid_argument);

  std::vector<float> positions = {1000, -2000, 500};
  scaleCoordinates(positions, 0.001);
  EXPECT_EQ(positions, (std::vector<float>{1.0f, -2.0f, 0.5f}));
}

TEST_F(ExportMeshTest, HeatmapMeshHasUnitNormalsAndTheColourMapsColours) {
  const ExportMesh mesh = faceHeatmapMesh(ColourMap::Turbo);
  ASSERT_EQ(mesh.vertexCount(), 6402u);
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  ASSERT_EQ(mesh.colours.size(), mesh.positions.size());
  const std::vector<float> normals = computeVertexNormals(Mesh{mesh.positions, mesh.triangles});
  EXPECT_EQ(mesh.normals, normals);
  for (size_t v = 0; v < mesh.vertexCount(); v += 97) {
    const std::array<float, 3> expected = colourAt(ColourMap::Turbo, mesh.errors[v] / 2.0f);
    for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(mesh.colours[3 * v + c], expected[c], 1e-6f) << v;
  }
  const auto [low, high] = std::minmax_element(mesh.errors.begin(), mesh.errors.end());
  EXPECT_LT(*low, 0.2f);
  EXPECT_GT(*high, 2.0f);  // clamped to the top of the map, the raw value kept
}

TEST_F(ExportMeshTest, ObjRoundTripsThroughOpenMeshWithColoursAndNormals) {
  const ExportMesh mesh = faceHeatmapMesh();
  ExportInfo info;
  info.properties = {{"source", "bundled:3"}, {"note", "two\nlines"}};
  info.modelMetadata = {{"dataset", "default faces"}};
  const fs::path file = path("face.obj");
  exportMesh(file, mesh, info);
  EXPECT_EQ(files(), std::set<std::string>{"face.obj"});

  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::VertexNormal;
  const FloatColourMesh read = readWithOpenMesh<FloatColourMesh>(file, options);
  ASSERT_EQ(read.n_vertices(), mesh.vertexCount());
  EXPECT_TRUE(options.vertex_has_color());
  EXPECT_TRUE(options.vertex_has_normal());
  for (const auto vertex : read.vertices()) {
    const size_t v = static_cast<size_t>(vertex.idx());
    const OpenMesh::Vec3f p = read.point(vertex);
    const OpenMesh::Vec3f c = read.color(vertex);
    const OpenMesh::Vec3f n = read.normal(vertex);
    for (int axis = 0; axis < 3; ++axis) {
      const size_t i = 3 * v + static_cast<size_t>(axis);
      ASSERT_NEAR(p[axis], mesh.positions[i], 1e-6f) << "vertex " << v;
      ASSERT_NEAR(c[axis], mesh.colours[i], 1e-6f) << "vertex " << v;
      ASSERT_NEAR(n[axis], mesh.normals[i], 1e-6f) << "vertex " << v;
    }
  }
  EXPECT_EQ(testing::canonicalTriangles(openMeshTriangles(read)), testing::canonicalTriangles(mesh.triangles));

  // n3dmm's own dataset reader takes the export too (it ignores colours and normals), bit-exact.
  const Mesh own = readMesh(file);
  EXPECT_EQ(own.positions, mesh.positions);
  EXPECT_EQ(own.triangles, mesh.triangles);

  const std::string text = readFileBytes(file);
  EXPECT_NE(text.find("# source: bundled:3\n"), std::string::npos);
  EXPECT_NE(text.find("# note: two lines\n"), std::string::npos);  // a line break can't end the comment early
  EXPECT_NE(text.find("# model.dataset: default faces\n"), std::string::npos);
  EXPECT_NE(text.find("\nf 1//1 "), std::string::npos);
}

TEST_F(ExportMeshTest, ObjWithoutColoursHasPlainVertexLines) {
  const Checkpoint& checkpoint = defaultCheckpoint();
  const ExportMesh mesh = makeExportMesh(checkpoint.templateMesh.positions, checkpoint.templateMesh.triangles);
  const std::string text = objExportText(mesh, {});
  const size_t first = text.find("\nv ");
  ASSERT_NE(first, std::string::npos);
  const std::string line = text.substr(first + 1, text.find('\n', first + 1) - first - 1);
  EXPECT_EQ(std::count(line.begin(), line.end(), ' '), 3) << line;
  // Faces in one smoothing group, so that importers shade them smooth with the normals given.
  EXPECT_NE(text.find("\ns 1\nf "), std::string::npos);
  const Mesh own = readMesh((writeObjExport(path("t.obj"), mesh), path("t.obj")));
  EXPECT_EQ(own.positions, mesh.positions);
}

TEST_F(ExportMeshTest, PlyRoundTripsThroughOpenMeshWithColoursAndRawErrorsAsQuality) {
  const ExportMesh mesh = faceHeatmapMesh(ColourMap::Magma);
  const fs::path file = path("face.ply");
  exportMesh(file, mesh, ExportInfo{});
  EXPECT_EQ(files(), std::set<std::string>{"face.ply"});

  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::VertexNormal;
  const ByteColourMesh read = readWithOpenMesh<ByteColourMesh>(file, options);
  ASSERT_EQ(read.n_vertices(), mesh.vertexCount());
  EXPECT_TRUE(options.vertex_has_color());
  EXPECT_TRUE(options.vertex_has_normal());
  for (const auto vertex : read.vertices()) {
    const size_t v = static_cast<size_t>(vertex.idx());
    const OpenMesh::Vec3f p = read.point(vertex);
    const OpenMesh::Vec3uc c = read.color(vertex);
    for (int axis = 0; axis < 3; ++axis) {
      const size_t i = 3 * v + static_cast<size_t>(axis);
      ASSERT_NEAR(p[axis], mesh.positions[i], 1e-6f) << "vertex " << v;
      ASSERT_EQ(c[axis], static_cast<unsigned char>(std::lround(mesh.colours[i] * 255.0f))) << "vertex " << v;
      ASSERT_NEAR(read.normal(vertex)[axis], mesh.normals[i], 1e-6f) << "vertex " << v;
    }
  }
  EXPECT_EQ(testing::canonicalTriangles(openMeshTriangles(read)), testing::canonicalTriangles(mesh.triangles));
  const Mesh own = readMesh(file);
  EXPECT_EQ(own.positions, mesh.positions);
  EXPECT_EQ(own.triangles, mesh.triangles);

  // The quality property holds the raw errors bit for bit (OpenMesh reads custom properties only from
  // ASCII PLY, so the record layout is checked here directly).
  const std::string bytes = readFileBytes(file);
  const size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
                        "property uchar green\nproperty uchar blue\nproperty uchar alpha\nproperty float quality\n"
                        "element face " +
                        std::to_string(mesh.triangles.size()) + "\n"),
            std::string::npos)
      << header;
  const size_t stride = 6 * 4 + 4 + 4;
  const char* records = bytes.data() + end + std::strlen("end_header\n");
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    float quality = 0;
    std::memcpy(&quality, records + v * stride + 28, 4);
    ASSERT_EQ(quality, mesh.errors[v]) << v;
    ASSERT_EQ(static_cast<unsigned char>(records[v * stride + 27]), 255u) << v;  // alpha
  }
}

TEST_F(ExportMeshTest, PlyWithoutHeatmapHasNeitherColoursNorQuality) {
  const Checkpoint& checkpoint = defaultCheckpoint();
  const ExportMesh mesh = makeExportMesh(checkpoint.templateMesh.positions, checkpoint.templateMesh.triangles);
  const std::string bytes = plyExportBytes(mesh, {});
  const std::string header = bytes.substr(0, bytes.find("end_header\n"));
  EXPECT_EQ(header.find("red"), std::string::npos);
  EXPECT_EQ(header.find("quality"), std::string::npos);
  EXPECT_EQ(bytes.size(), header.size() + 11 + mesh.vertexCount() * 24 + mesh.triangles.size() * 13);
}

TEST_F(ExportMeshTest, InvalidMeshesAreRefusedNamingFileAndField) {
  const Mesh sphere = testing::sphereMesh(6, 8, 1.0f);
  const ExportMesh good = makeExportMesh(sphere.positions, sphere.triangles);
  const auto expectRefused = [&](ExportMesh mesh, const std::string& field, const std::string& detail) {
    for (const char* name : {"bad.obj", "bad.ply", "bad.glb", "bad.gltf"}) {
      try {
        exportMesh(path(name), mesh);
        ADD_FAILURE() << name << ": expected a throw for " << field;
      } catch (const std::runtime_error& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind(path(name).string() + ": " + field, 0), 0u) << message;
        EXPECT_NE(message.find(detail), std::string::npos) << message;
      }
    }
  };
  ExportMesh mesh = good;
  mesh.positions[7] = std::numeric_limits<float>::quiet_NaN();
  expectRefused(mesh, "positions", "at vertex 2");
  mesh = good;
  mesh.positions.pop_back();
  expectRefused(mesh, "positions", "multiple of 3");
  mesh = good;
  mesh.triangles[4][1] = static_cast<int32_t>(good.vertexCount());
  expectRefused(mesh, "triangle 4", "found " + std::to_string(good.vertexCount()));
  mesh = good;
  mesh.triangles.clear();
  expectRefused(mesh, "triangles", "at least one triangle");
  mesh = good;
  mesh.colours.assign(good.positions.size(), 0.5f);
  mesh.colours[5] = 1.5f;
  expectRefused(mesh, "colours", "[0, 1]");
  mesh = good;
  mesh.colours.assign(6, 0.5f);
  expectRefused(mesh, "colours", "RGB per vertex");
  mesh = good;
  mesh.errors.assign(good.vertexCount() - 1, 0.0f);
  expectRefused(mesh, "errors", "one per vertex");
  mesh = good;
  mesh.normals[0] *= 2.0f;
  mesh.normals[1] *= 2.0f;
  mesh.normals[2] *= 2.0f;
  expectRefused(mesh, "normals", "unit vectors");
  EXPECT_TRUE(files().empty());
}

TEST_F(ExportMeshTest, UnwritablePathsThrowAndLeaveNoFile) {
  const ExportMesh mesh = faceHeatmapMesh();
  std::ofstream(path("plain-file")) << "x";
  for (const char* name : {"face.obj", "face.ply", "face.glb", "face.gltf"}) {
    for (const fs::path& target : {path("missing-folder") / name, path("plain-file") / name}) {
      try {
        exportMesh(target, mesh);
        ADD_FAILURE() << "expected a throw for " << target;
      } catch (const std::runtime_error& error) {
        EXPECT_NE(std::string(error.what()).find(target.parent_path().string()), std::string::npos) << error.what();
      }
    }
  }
  EXPECT_EQ(files(), std::set<std::string>{"plain-file"});
}

// Exceeding RLIMIT_FSIZE fails writes exactly as a full disk does (EFBIG instead of ENOSPC).
struct FileSizeLimit {
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved);
    previousHandler = std::signal(SIGXFSZ, SIG_IGN);  // else exceeding the limit kills the process
    rlimit limited = saved;
    limited.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limited);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previousHandler);
  }
  rlimit saved{};
  void (*previousHandler)(int) = nullptr;
};

TEST_F(ExportMeshTest, FullDiskThrowsLeavesTheOldFileAndNoTemporaryFiles) {
  const ExportMesh mesh = faceHeatmapMesh();
  for (const char* name : {"face.obj", "face.ply", "face.glb", "face.gltf"}) {
    const fs::path target = path(name);
    std::ofstream(target) << "old content";
    if (exportFormatForPath(target) == ExportFormat::Gltf) std::ofstream(path("face.bin")) << "old buffer";
    {
      const FileSizeLimit limit(64 * 1024);  // every export of the face is larger
      try {
        exportMesh(target, mesh);
        ADD_FAILURE() << "expected a throw for " << name;
      } catch (const std::runtime_error& error) {
        EXPECT_NE(std::string(error.what()).find("disk full"), std::string::npos) << error.what();
      }
    }
    EXPECT_EQ(readFileBytes(target), "old content") << name;
    if (exportFormatForPath(target) == ExportFormat::Gltf) {
      EXPECT_EQ(readFileBytes(path("face.bin")), "old buffer");
      EXPECT_EQ(files(), (std::set<std::string>{name, "face.bin"}));
      fs::remove(path("face.bin"));
    } else {
      EXPECT_EQ(files(), std::set<std::string>{name});
    }
    fs::remove(target);
  }
}

TEST_F(ExportMeshTest, GltfPairLeavesNoNewBufferWhenTheGltfCannotBeWritten) {
  // The .bin is written first; a .gltf path that is a folder then fails the rename of the .gltf.
  fs::create_directories(path("face.gltf") / "occupied");
  try {
    exportMesh(path("face.gltf"), faceHeatmapMesh());
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("face.gltf"), std::string::npos) << error.what();
  }
  EXPECT_EQ(files(), std::set<std::string>{"face.gltf"});
}

}  // namespace
}  // namespace n3dmm
