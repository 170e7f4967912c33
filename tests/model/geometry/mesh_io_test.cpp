#include "model/geometry/mesh_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/core/random.h"
#include "tests/model/core/cpu_time.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() / ("n3dmm_mesh_io_" + std::string(info->name()) + "_" +
                                              std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  fs::path writeBytes(const std::string& name, const std::string& bytes) {
    const fs::path path = directory_ / name;
    std::ofstream stream(path, std::ios::binary);
    stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }

  Mesh readBytes(const std::string& name, const std::string& bytes) {
    return readMesh(writeBytes(name, bytes));
  }

  // Expects reading the bytes to throw with a message naming the file and containing every fragment.
  void expectRefused(const std::string& name, const std::string& bytes,
                     const std::vector<std::string>& fragments) {
    expectRefusedPath(writeBytes(name, bytes), fragments);
  }

  static void expectRefusedPath(const fs::path& path, const std::vector<std::string>& fragments) {
    try {
      const Mesh mesh = readMesh(path);
      ADD_FAILURE() << path << " was accepted with " << mesh.vertexCount() << " vertices";
    } catch (const std::runtime_error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(path.filename().string()), std::string::npos) << message;
      for (const std::string& fragment : fragments) {
        EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << message;
      }
    }
  }

  fs::path directory_;
};

std::vector<float> positionsOf(std::initializer_list<float> values) {
  return std::vector<float>(values);
}

// Encodes scalars for hand-made binary PLY files in either byte order.
class PlyBytes {
 public:
  explicit PlyBytes(bool bigEndian) : bigEndian_(bigEndian) {}

  template <typename T>
  PlyBytes& add(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    const uint16_t one = 1;
    char firstByte = 0;
    std::memcpy(&firstByte, &one, 1);
    const bool hostLittle = firstByte == 1;
    if (bigEndian_ == hostLittle) std::reverse(raw, raw + sizeof(T));
    bytes_.append(raw, sizeof(T));
    return *this;
  }

  const std::string& bytes() const { return bytes_; }

 private:
  bool bigEndian_;
  std::string bytes_;
};

// ------------------------------------------------------------------------------------------- OBJ

TEST_F(MeshIoTest, ObjReadsEveryFaceFormAndIgnoresOtherStatements) {
  const std::string text =
      "# exported by hand\r\n"
      "mtllib box.mtl\r\n"
      "o box\r\n"
      "v 0 0 0 1.0 0.5 0.5 0.5\r\n"  // w and colour ignored
      "v 1 0 0\r\n"
      "v 1 1 0   \r\n"
      "\r\n"
      "v 0 1 0\t# trailing comment\r\n"
      "v +0.5 -2.5e-1 1E1\r\n"
      "vt 0 0\r\nvn 0 0 1\r\ng side\r\ns off\r\nusemtl red\r\nl 1 2\r\np 3\r\n"
      "f 1 2 3\r\n"
      "f 1/1 3/1 4/1\r\n"
      "f 1//1 2//1 5//1\r\n"
      "f 2/1/1 3/1/1 5/1/1\r\n"
      "f -2 -4 \\\r\n"
      "  -1\r\n"      // continued line
      "f 1 2 3 4 5";  // polygon, no final newline
  const Mesh mesh = readBytes("forms.obj", text);
  EXPECT_EQ(mesh.positions, positionsOf({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, -0.25f, 10}));
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}, {1, 2, 4},
                                          {3, 1, 4}, {0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  EXPECT_EQ(mesh.triangles, expected);
}

TEST_F(MeshIoTest, ObjAcceptsIndicesOfVerticesDeclaredLaterAndUppercaseExtension) {
  const Mesh mesh = readBytes("later.OBJ", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(mesh.vertexCount(), 3u);
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}}));
}

TEST_F(MeshIoTest, ObjMalformedInputIsRefusedWithLineNumbers) {
  const std::string square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  expectRefused("number.obj", "v 0 0 0\nv 1 x 0\n", {"line 2", "'x'"});
  expectRefused("glued.obj", "v 0 0 0\nv 1 2.5.3 0\n", {"line 2", "'2.5.3'"});
  expectRefused("short.obj", "v 0 0\n", {"line 1", "expected 3 coordinates", "found 2"});
  expectRefused("zero.obj", square + "f 0 1 2\n", {"line 5", "index 0"});
  expectRefused("beyond.obj", square + "f 1 2 3\nf 1 2 9\n", {"line 6", "index 9", "4 vertices"});
  expectRefused("relative.obj", square + "f -1 -2 -5\n", {"line 5", "-5", "4 vertices so far"});
  expectRefused("huge.obj", square + "f 1 2 99999999999\n", {"line 5", "99999999999"});
  expectRefused("cornerless.obj", square + "f 1 2\n", {"line 5", "at least 3 vertices, found 2"});
  expectRefused("empty_face.obj", square + "f\n", {"line 5", "found 0"});
  expectRefused("badcorner.obj", square + "f 1 2 a/1\n", {"line 5", "'a/1'"});
  expectRefused("nan.obj", "v 0 nan 0\n", {"line 1", "finite y"});
  expectRefused("inf.obj", "v 0 0 -inf\n", {"line 1", "finite z"});
  expectRefused("overflow.obj", "v 1e39 0 0\n", {"line 1", "finite x"});
  expectRefused("overflow_double.obj", "v 0 1e400 0\n", {"line 1", "'1e400'"});
  expectRefused("novertex.obj", "# nothing\nvt 0 0\n", {"no", "'v'"});
  expectRefused("empty.obj", "", {"found none"});
  expectRefused("repeat.obj", square + "f 1 2 3\nf 1 2 3 2\n",
                {"line 6", "face 2", "vertex 2 more than once", "topology"});
  expectRefused("utf16.obj", std::string("\xff\xfev\0 \0", 6), {"UTF-16"});
}

TEST_F(MeshIoTest, ObjTinyValuesFlushTowardsZeroInsteadOfFailing) {
  const Mesh mesh = readBytes("tiny.obj", "v 1e-40 -1e-50 1e-300\n");
  ASSERT_EQ(mesh.positions.size(), 3u);
  EXPECT_EQ(mesh.positions[0], 1e-40f);  // subnormal float, still exact
  EXPECT_EQ(mesh.positions[1], 0.0f);
  EXPECT_TRUE(std::signbit(mesh.positions[1]));
  EXPECT_EQ(mesh.positions[2], 0.0f);
}

TEST_F(MeshIoTest, ObjWithTwentyEightThousandVerticesReadsInUnderFiftyMilliseconds) {
  Random random(7);
  Mesh mesh;
  const int side = 168;  // 168 * 168 = 28,224 vertices
  for (int row = 0; row < side; ++row) {
    for (int column = 0; column < side; ++column) {
      mesh.positions.push_back(static_cast<float>(column + random.uniform(-0.3, 0.3)));
      mesh.positions.push_back(static_cast<float>(row + random.uniform(-0.3, 0.3)));
      mesh.positions.push_back(static_cast<float>(random.normal()));
    }
  }
  for (int row = 0; row + 1 < side; ++row) {
    for (int column = 0; column + 1 < side; ++column) {
      const int32_t corner = row * side + column;
      mesh.triangles.push_back({corner, corner + 1, corner + side + 1});
      mesh.triangles.push_back({corner, corner + side + 1, corner + side});
    }
  }
  const fs::path path = directory_ / "grid.obj";
  writeMesh(path, mesh);
  // The reading thread's CPU time (a loaded machine does not inflate it), best of three against cache effects.
  double bestMilliseconds = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double start = n3dmm::testing::threadCpuSeconds();
    const Mesh read = readMesh(path);
    bestMilliseconds = std::min(bestMilliseconds, 1000 * (n3dmm::testing::threadCpuSeconds() - start));
    ASSERT_EQ(read.positions, mesh.positions);
    ASSERT_EQ(read.triangles, mesh.triangles);
  }
  RecordProperty("bestMilliseconds", std::to_string(bestMilliseconds));
  EXPECT_LT(bestMilliseconds, 50.0);
}

// ------------------------------------------------------------------------------------------- PLY

TEST_F(MeshIoTest, PlyAsciiSkipsOtherElementsAndPropertiesInAnyOrder) {
  const std::string text =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "comment made by hand\r\n"
      "obj_info nothing useful\r\n"
      "element material 2\r\n"
      "property list uchar float weights\r\n"
      "property uchar index\r\n"
      "element vertex 4\r\n"
      "property uchar red\r\n"
      "property float32 z\r\n"
      "property list int int16 neighbours\r\n"
      "property double x\r\n"
      "property short y\r\n"
      "element face 2\r\n"
      "property int flags\r\n"
      "property list uint8 int32 vertex_index\r\n"
      "property list uchar float texcoord\r\n"
      "element edge 1\r\n"
      "property int vertex1\r\n"
      "property int vertex2\r\n"
      "end_header\r\n"
      "3 0.1 0.2 0.3 7\r\n"
      "0 5\r\n"
      "255 0.5 2 1 2 0.25 -3\r\n"
      "0 1.5 0 2.0 4\r\n"
      "1 1 1 7 1.0e1 5\r\n"
      "2 2 3 0 1 2 -1 0\r\n"
      "0 4 0 1 2 3 0\r\n"
      "1 3 3 2 1 6 0 0 1 0 1 1\r\n"
      "0 1\r\n";
  const Mesh mesh = readBytes("ascii.ply", text);
  EXPECT_EQ(mesh.positions, positionsOf({0.25f, -3, 0.5f, 2, 4, 1.5f, 10, 5, 1, -1, 0, 2}));
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {3, 2, 1}}));
}

void addBinaryPly(PlyBytes& data) {
  // element vertex 3: x double, skip int8, y int16, list(uint16) of uint32, z float, skip uint8/uint16/int32
  const double xs[3] = {0.125, -1.5, 1e30};
  const int16_t ys[3] = {-7, 300, 0};
  const float zs[3] = {0.1f, -0.0f, 3.5f};
  for (int v = 0; v < 3; ++v) {
    data.add(xs[v]).add(int8_t{-1}).add(ys[v]);
    data.add(uint16_t{2}).add(uint32_t{9}).add(uint32_t{8});
    data.add(zs[v]).add(uint8_t{200}).add(uint16_t{60000}).add(int32_t{-5});
  }
  // element face 2: float skipped, list(uint32 count) of uint16 indices, list(int8) of double skipped
  data.add(1.0f).add(uint32_t{3}).add(uint16_t{0}).add(uint16_t{1}).add(uint16_t{2});
  data.add(int8_t{1}).add(2.0);
  data.add(2.0f).add(uint32_t{3}).add(uint16_t{2}).add(uint16_t{1}).add(uint16_t{0});
  data.add(int8_t{0});
  // element extra 1: every remaining type
  data.add(int32_t{1}).add(uint32_t{2}).add(int16_t{3}).add(uint8_t{4}).add(int8_t{5});
}

const char* kBinaryPlyHeaderBody =
    "element vertex 3\n"
    "property float64 x\n"
    "property char skipped0\n"
    "property int16 y\n"
    "property list ushort uint vertex_ids\n"
    "property float z\n"
    "property uint8 skipped1\n"
    "property uint16 skipped2\n"
    "property int skipped3\n"
    "element face 2\n"
    "property float32 quality\n"
    "property list uint32 uint16 vertex_indices\n"
    "property list int8 float64 extra\n"
    "element extra 1\n"
    "property int32 a\n"
    "property uint b\n"
    "property short c\n"
    "property uchar d\n"
    "property int8 e\n"
    "end_header\n";

TEST_F(MeshIoTest, PlyBinaryReadsAnyScalarTypesInBothByteOrders) {
  for (const bool bigEndian : {false, true}) {
    PlyBytes data(bigEndian);
    addBinaryPly(data);
    const std::string format = bigEndian ? "binary_big_endian" : "binary_little_endian";
    const Mesh mesh =
        readBytes(format + ".ply", "ply\nformat " + format + " 1.0\n" + kBinaryPlyHeaderBody + data.bytes());
    EXPECT_EQ(mesh.positions, positionsOf({0.125f, -7, 0.1f, -1.5f, 300, -0.0f, 1e30f, 0, 3.5f})) << format;
    EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {2, 1, 0}})) << format;
  }
}

TEST_F(MeshIoTest, PlyMalformedInputIsRefused) {
  const std::string binaryHeader =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list char int vertex_indices\nend_header\n";
  PlyBytes vertices(false);
  for (int i = 0; i < 9; ++i) vertices.add(static_cast<float>(i));
  const std::string good =
      binaryHeader + vertices.bytes() + PlyBytes(false).add(int8_t{3}).add(0).add(1).add(2).bytes();
  ASSERT_EQ(readBytes("good.ply", good).triangleCount(), 1u);

  expectRefused("truncated_vertex.ply", binaryHeader + vertices.bytes().substr(0, 20),
                {"element 'vertex'", "declares 3", "truncated"});
  expectRefused("vertex_twice.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n",
                {"vertex_twice.ply", "line 7", "element 'vertex' is declared twice"});
  expectRefused("face_twice.ply",
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 1\nproperty list uchar int vertex_indices\nelement face 1\n"
                "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n",
                {"face_twice.ply", "line 9", "element 'face' is declared twice"});
  expectRefused("list_coordinate.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty list uchar float y\n"
                "property float z\nend_header\n0 1 0 0\n",
                {"list_coordinate.ply", "line 3", "vertex property 'y' must be a scalar, found a list"});
  // Passes the up-front size check (2 x 13 bytes) but the second vertex ends early.
  expectRefused(
      "truncated_list.ply",
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty list uchar float extra\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n" +
          PlyBytes(false).add(uint8_t{2}).add(0.0f).add(0.0f).add(1.0f).add(2.0f).add(3.0f).bytes() +
          PlyBytes(false).add(uint8_t{0}).add(1.0f).bytes(),
      {"element 'vertex' 1 of 2", "property 'y'", "truncated"});
  // Here the data ends inside a property that is only skipped.
  expectRefused(
      "truncated_skipped.ply",
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty list uchar float extra\n"
      "property float x\nproperty float y\nproperty float z\nproperty float w\nend_header\n" +
          PlyBytes(false).add(uint8_t{1}).add(9.0f).add(0.0f).add(1.0f).add(2.0f).add(3.0f).bytes() +
          PlyBytes(false).add(uint8_t{0}).add(1.0f).add(1.0f).add(1.0f).bytes(),
      {"element 'vertex' 1 of 2", "property 'w'", "truncated"});
  expectRefused(
      "negative_count.ply",
      binaryHeader + vertices.bytes() + PlyBytes(false).add(int8_t{-3}).bytes() + std::string(12, '\0'),
      {"element 'face' 0", "vertex_indices", "-3"});
  expectRefused("absurd_count.ply",
                "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n" +
                    vertices.bytes() +
                    PlyBytes(false).add(uint32_t{4000000000u}).add(0).add(1).add(2).bytes(),
                {"element 'face' 0", "4000000000", "cannot fit"});
  expectRefused("index.ply",
                binaryHeader + vertices.bytes() + PlyBytes(false).add(int8_t{3}).add(0).add(3).add(1).bytes(),
                {"element 'face' 0", "[0, 3)", "found 3"});
  expectRefused(
      "negative_index.ply",
      binaryHeader + vertices.bytes() + PlyBytes(false).add(int8_t{3}).add(0).add(-1).add(1).bytes(),
      {"element 'face' 0", "found -1"});
  expectRefused("repeat.ply",
                binaryHeader + vertices.bytes() + PlyBytes(false).add(int8_t{3}).add(0).add(1).add(1).bytes(),
                {"element 'face' 0", "vertex 1 more than once"});
  expectRefused(
      "two_corners.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
      {"element 'face' 0", "at least 3 vertices, found 2"});
  PlyBytes nan(false);
  for (int i = 0; i < 9; ++i) nan.add(i == 4 ? std::numeric_limits<float>::quiet_NaN() : 0.0f);
  expectRefused("nan.ply",
                binaryHeader + nan.bytes() + PlyBytes(false).add(int8_t{3}).add(0).add(1).add(2).bytes(),
                {"element 'vertex' 1 of 3", "finite y"});
  expectRefused("big_double.ply",
                "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
                "property double z\nend_header\n" +
                    PlyBytes(true).add(0.0).add(0.0).add(1e300).bytes(),
                {"element 'vertex' 0 of 1", "finite z"});
  expectRefused(
      "missing_y.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\nend_header\n1 2\n",
      {"line 3", "'y'"});
  expectRefused("no_vertex.ply",
                "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
                {"element vertex"});
  expectRefused(
      "no_indices.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int corners\nend_header\n0 0 0\n3 0 0 0\n",
      {"line 7", "vertex_indices"});
  expectRefused("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", {"end_header"});
  expectRefused("no_magic.ply", "PLY\nformat ascii 1.0\nend_header\n", {"line 1", "'ply'"});
  expectRefused("format.ply", "ply\nformat binary 1.0\nend_header\n", {"line 2", "'binary'"});
  expectRefused("version.ply", "ply\nformat ascii 2.0\nend_header\n", {"line 2", "'2.0'"});
  expectRefused("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
                {"line 4", "'float128'"});
  expectRefused("float_count.ply",
                "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n",
                {"line 4", "integer list count"});
  expectRefused(
      "ascii_number.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 zero 0\n",
      {"element 'vertex' 0 of 1", "property 'y'", "'zero'"});
  expectRefused(
      "ascii_truncated.ply",
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n1 1\n",
      {"element 'vertex' 1 of 2", "property 'z'", "truncated"});
  // A count the file cannot hold is refused before anything is allocated for it.
  expectRefused(
      "huge_count.ply",
      "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n" +
          vertices.bytes(),
      {"line 3", "2000000000", "36 bytes"});
  expectRefused("too_many.ply",
                "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n0 0 0\n",
                {"line 3", "99999999999"});
  expectRefused("empty.ply", "", {"empty file"});
}

TEST_F(MeshIoTest, PlyWithoutFacesIsAPointCloud) {
  const Mesh mesh = readBytes("points.ply",
                              "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                              "property float z\nend_header\n1 2 3\n4 5 6\n");
  EXPECT_EQ(mesh.positions, positionsOf({1, 2, 3, 4, 5, 6}));
  EXPECT_TRUE(mesh.triangles.empty());
}

// ------------------------------------------------------------------------------------------- OFF

TEST_F(MeshIoTest, OffReadsPlainColouredAndNormalVariants) {
  const std::string plain =
      "# a comment before the header\n"
      "OFF\n"
      "\n"
      "5 2 0   # counts\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1e-1\n"
      "4 0 1 2 3\n"
      "3 3 2 4 255 0 0\n";  // face colour ignored
  const Mesh mesh = readBytes("plain.off", plain);
  EXPECT_EQ(mesh.positions, positionsOf({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 0.5f, 0.1f}));
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {3, 2, 4}}));

  const Mesh coloured =
      readBytes("colour.off", "COFF 3 1 0\r\n0 0 0 1 0 0 1\r\n1 0 0 0 1 0 1\r\n0 1 0 0 0 1\r\n3 0 1 2\r\n");
  EXPECT_EQ(coloured.positions, positionsOf({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(coloured.triangles, (std::vector<Triangle>{{0, 1, 2}}));

  const Mesh textured = readBytes("normals.OFF",
                                  "STCNOFF\n3 1\n0 0 0 0 0 1 1 1 1 0 0\n1 0 0 0 0 1 1 1 1 1 0\n"
                                  "0 1 0 0 0 1 1 1 1 0 1\n3 2 1 0\n");
  EXPECT_EQ(textured.positions, positionsOf({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(textured.triangles, (std::vector<Triangle>{{2, 1, 0}}));

  const Mesh homogeneous =
      readBytes("homogeneous.off", "4OFF\n3 1 0\n2 0 0 2\n0 4 0 2\n0 0 1 0.5\n3 0 1 2\n");
  EXPECT_EQ(homogeneous.positions, positionsOf({1, 0, 0, 0, 2, 0, 0, 0, 2}));

  const Mesh headerless = readBytes("headerless.off", "3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(headerless.triangles, (std::vector<Triangle>{{0, 1, 2}}));
}

TEST_F(MeshIoTest, OffMalformedInputIsRefused) {
  const std::string header = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  ASSERT_EQ(readBytes("good.off", header + "3 0 1 2\n").triangleCount(), 1u);
  expectRefused("truncated_vertices.off", "OFF\n3 0 0\n0 0 0\n1 0 0 0 0 0 0 0 0 0 0 0\n",
                {"vertex 2", "truncated"});
  expectRefused("truncated_faces.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0 0 0 0 0 0 0 0 0 0 0 0\n",
                {"face 1", "truncated"});
  expectRefused("index.off", header + "3 0 1 3\n", {"line 6", "face 0", "[0, 3)", "'3'"});
  expectRefused("negative.off", header + "3 0 -1 2\n", {"line 6", "'-1'"});
  expectRefused("corners.off", header + "2 0 1 \n", {"line 6", "at least 3 vertices, found 2"});
  expectRefused("missing_index.off", header + "4 0 1 2\n", {"line 6", "expected 4 vertex indices, found 3"});
  expectRefused("absurd_corners.off", header + "999999999999 0 1 2\n", {"line 6", "999999999999"});
  expectRefused("repeat.off", header + "3 0 1 0\n", {"line 6", "vertex 0 more than once"});
  expectRefused("coordinate.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1     \n3 0 1 2\n",
                {"line 5", "vertex 2", "found 2"});
  expectRefused("number.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 z\n3 0 1 2\n", {"line 5", "'z'"});
  expectRefused("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 nan\n3 0 1 2\n", {"line 5", "finite z"});
  expectRefused("w_zero.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 0\n3 0 1 2\n", {"line 5", "finite"});
  expectRefused("counts.off", "OFF\n3\n", {"line 2", "<vertices> <faces>"});
  expectRefused("no_vertices.off", "OFF\n0 0 0\n", {"line 2", "at least one vertex"});
  expectRefused("keyword.off", "MESH\n3 1 0\n", {"line 1", "'MESH'"});
  expectRefused("binary.off", "OFF BINARY\n", {"binary OFF"});
  expectRefused("ndim.off", "nOFF\n4\n", {"nOFF"});
  expectRefused("huge.off", "OFF\n1000000 2000000 0\n0 0 0\n", {"line 2", "1000000 vertices", "truncated"});
  expectRefused("empty.off", "# only a comment\n", {"empty"});
}

// ------------------------------------------------------------------------------------- writing

Mesh awkwardMesh() {
  Random random(42);
  Mesh mesh;
  // Values whose shortest decimal form needs all 9 digits, plus extremes and signed zero.
  const float special[] = {0.1f,
                           -0.0f,
                           1e-40f,
                           std::numeric_limits<float>::min(),
                           std::numeric_limits<float>::max(),
                           -std::numeric_limits<float>::max(),
                           16777217.0f,
                           3.4028e38f,
                           1.0f / 3.0f};
  for (float value : special) mesh.positions.push_back(value);
  for (int i = 0; i < 3000; ++i)
    mesh.positions.push_back(static_cast<float>(random.normal() * std::pow(10.0, random.uniform(-8, 8))));
  const int32_t vertexCount = static_cast<int32_t>(mesh.vertexCount());
  for (int i = 0; i < 1500; ++i) {
    const int32_t a = static_cast<int32_t>(random.below(static_cast<uint64_t>(vertexCount)));
    mesh.triangles.push_back({a, (a + 1) % vertexCount, (a + 2) % vertexCount});
  }
  return mesh;
}

bool bitIdentical(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST_F(MeshIoTest, EveryFormatRoundTripsBitExact) {
  const Mesh mesh = awkwardMesh();
  for (const std::string name : {"mesh.obj", "mesh.ply", "mesh.off", "MESH.PLY"}) {
    const fs::path path = directory_ / name;
    writeMesh(path, mesh);
    const Mesh read = readMesh(path);
    EXPECT_TRUE(bitIdentical(read.positions, mesh.positions)) << name;
    EXPECT_EQ(read.triangles, mesh.triangles) << name;
  }
  // Overwriting goes through the atomic writer, which leaves no temporary files behind.
  writeMesh(directory_ / "mesh.obj", mesh);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(directory_)) files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 4u);
}

TEST_F(MeshIoTest, WrittenPlyIsBinaryLittleEndianWithFloatPositionsAndUcharIntFaces) {
  Mesh mesh;
  mesh.positions = {1.5f, -2, 0.25f, 0, 1, 0, 1, 0, 0};
  mesh.triangles = {{0, 1, 2}};
  const fs::path path = directory_ / "one.ply";
  writeMesh(path, mesh);
  std::ifstream stream(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  const size_t body = bytes.find("end_header\n") + 11;
  ASSERT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
  ASSERT_NE(bytes.find("property list uchar int vertex_indices\n"), std::string::npos);
  ASSERT_EQ(bytes.size() - body, 9 * 4 + 1 + 3 * 4);
  EXPECT_EQ(bytes.substr(body, 4), std::string("\x00\x00\xc0\x3f", 4));  // 1.5f little-endian
  EXPECT_EQ(bytes.substr(body + 36), std::string("\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00", 13));
}

TEST_F(MeshIoTest, WritingRefusesUnwritableMeshesAndUnknownExtensions) {
  Mesh mesh;
  mesh.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  mesh.triangles = {{0, 1, 3}};
  EXPECT_THROW(writeMesh(directory_ / "bad_index.obj", mesh), std::runtime_error);
  mesh.triangles = {{0, 1, 2}};
  mesh.positions[4] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(writeMesh(directory_ / "inf.ply", mesh), std::runtime_error);
  mesh.positions[4] = 0;
  try {
    writeMesh(directory_ / "mesh.stl", mesh);
    ADD_FAILURE() << "mesh.stl was written";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("mesh.stl"), std::string::npos) << message;
    EXPECT_NE(message.find("'.stl'"), std::string::npos) << message;
    EXPECT_NE(message.find(".obj, .ply, .off"), std::string::npos) << message;
  }
  EXPECT_TRUE(fs::is_empty(directory_));
  expectRefused("mesh.gltf", "{}", {"'.gltf'", ".obj, .ply, .off"});
  expectRefused("noextension", "v 0 0 0\n", {"''", ".obj, .ply, .off"});
  expectRefusedPath(directory_ / "missing.obj", {"cannot open"});
}

// ------------------------------------------------------------------------- real-world files

const fs::path kAssimpModels = N3DMM_ASSIMP_MODELS_DIR;

TEST_F(MeshIoTest, EveryAssimpTestModelLoadsOrFailsWithItsName) {
  ASSERT_TRUE(fs::is_directory(kAssimpModels)) << kAssimpModels << " missing: install assimp-testmodels";
  size_t loaded = 0, refused = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kAssimpModels)) {
    std::string extension = entry.path().extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (!entry.is_regular_file() || (extension != ".obj" && extension != ".ply" && extension != ".off"))
      continue;
    try {
      const Mesh mesh = readMesh(entry.path());
      ++loaded;
      EXPECT_GT(mesh.vertexCount(), 0u) << entry.path();
      EXPECT_TRUE(std::all_of(mesh.positions.begin(), mesh.positions.end(), [](float v) {
        return std::isfinite(v);
      })) << entry.path();
      const int32_t vertexCount = static_cast<int32_t>(mesh.vertexCount());
      for (const Triangle& triangle : mesh.triangles) {
        for (int32_t index : triangle) ASSERT_TRUE(index >= 0 && index < vertexCount) << entry.path();
        EXPECT_TRUE(triangle[0] != triangle[1] && triangle[1] != triangle[2] && triangle[0] != triangle[2])
            << entry.path();
      }
    } catch (const std::runtime_error& error) {
      ++refused;
      EXPECT_NE(std::string(error.what()).find(entry.path().filename().string()), std::string::npos)
          << error.what();
    }
  }
  RecordProperty("loaded", static_cast<int>(loaded));
  RecordProperty("refused", static_cast<int>(refused));
  EXPECT_GE(loaded, 20u);  // the package ships about 25 loadable OBJ/PLY/OFF files
}

TEST_F(MeshIoTest, KnownGoodAssimpModelsLoadWithHandCountedSizes) {
  const Mesh box = readMesh(kAssimpModels / "OBJ" / "box.obj");  // 8 vertices, 6 quads
  EXPECT_EQ(box.vertexCount(), 8u);
  ASSERT_EQ(box.triangleCount(), 12u);
  EXPECT_EQ(std::vector<float>(box.positions.begin(), box.positions.begin() + 3),
            positionsOf({-0.5f, -0.5f, 0.5f}));
  EXPECT_EQ(box.triangles[0], (Triangle{3, 2, 1}));  // "f 4 3 2 1" fanned
  EXPECT_EQ(box.triangles[1], (Triangle{3, 1, 0}));

  const Mesh cube = readMesh(kAssimpModels / "PLY" / "cube.ply");  // ASCII, 8 vertices, 6 quads
  EXPECT_EQ(cube.vertexCount(), 8u);
  ASSERT_EQ(cube.triangleCount(), 12u);
  EXPECT_EQ(std::vector<float>(cube.positions.end() - 3, cube.positions.end()), positionsOf({1, 1, 0}));
  EXPECT_EQ(cube.triangles[2], (Triangle{7, 6, 5}));  // "4 7 6 5 4", first fan triangle

  const Mesh binaryCube = readMesh(kAssimpModels / "PLY" / "cube_binary.ply");  // 8 vertices, 12 triangles
  EXPECT_EQ(binaryCube.vertexCount(), 8u);
  EXPECT_EQ(binaryCube.triangleCount(), 12u);

  const Mesh offCube = readMesh(kAssimpModels / "OFF" / "Cube.off");  // 8 vertices, 6 quads
  EXPECT_EQ(offCube.vertexCount(), 8u);
  ASSERT_EQ(offCube.triangleCount(), 12u);
  EXPECT_EQ(offCube.triangles[11], (Triangle{6, 2, 4}));  // "4 6 0 2 4", second fan triangle

  const Mesh wuson = readMesh(kAssimpModels / "OFF" / "Wuson.off");  // header "3205 3732 0", all triangles
  EXPECT_EQ(wuson.vertexCount(), 3205u);
  EXPECT_EQ(wuson.triangleCount(), 3732u);

  const Mesh wusonPly =
      readMesh(kAssimpModels / "PLY" / "Wuson.ply");  // unprefixed header line, 8 floats per vertex
  EXPECT_EQ(wusonPly.vertexCount(), 11184u);
  EXPECT_EQ(wusonPly.triangleCount(), 3732u);
}

TEST_F(MeshIoTest, KnownBadAssimpModelsAreRefusedQuicklyWithUsefulMessages) {
  // Refused before anything is allocated or read: well under a second of this thread's CPU time.
  const double start = n3dmm::testing::threadCpuSeconds();
  expectRefusedPath(kAssimpModels / "invalid" / "OutOfMemory.off", {"line 2", "vertex count 353535235358"});
  EXPECT_LT(n3dmm::testing::threadCpuSeconds() - start, 1.0);
  expectRefusedPath(kAssimpModels / "OFF" / "invalid.off", {"line 2", "3 vertices and 4 faces"});
  expectRefusedPath(kAssimpModels / "invalid" / "empty.obj", {"'v'"});
  expectRefusedPath(kAssimpModels / "invalid" / "empty.ply", {"empty file"});
  expectRefusedPath(kAssimpModels / "invalid" / "empty.off", {"empty file"});
  expectRefusedPath(kAssimpModels / "invalid" / "malformed.obj", {"line 27", "vertex 8 more than once"});
  expectRefusedPath(kAssimpModels / "invalid" / "malformed2.obj", {"line 23", "found 0"});
  expectRefusedPath(kAssimpModels / "OBJ" / "box_UTF16BE.obj", {"UTF-16"});
  expectRefusedPath(kAssimpModels / "OBJ" / "number_formats.obj", {"line 11", "'3.1+e2'"});
  expectRefusedPath(kAssimpModels / "PLY" / "pond.0.ply", {"element 'vertex' declares 70051", "truncated"});
  expectRefusedPath(kAssimpModels / "PLY" / "issue623.ply", {"element 'vertex' 0 of 24", "vertex_indices"});
}

}  // namespace
}  // namespace n3dmm
