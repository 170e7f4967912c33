#include "model/data/dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/core/random.h"
#include "model/data/npy.h"
#include "model/geometry/mesh_io.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

// A 3 x 3 grid of vertices, 8 triangles: small enough to reason about, big enough to have interior faces.
Mesh gridTemplate() {
  Mesh mesh;
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 3; ++x) {
      mesh.positions.insert(mesh.positions.end(), {static_cast<float>(x), static_cast<float>(y), 0.0f});
    }
  }
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 2; ++x) {
      const int32_t a = y * 3 + x, b = a + 1, c = a + 3, d = a + 4;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  }
  return mesh;
}

constexpr size_t kVertices = 9;

// Sample i of a split: the template moved by a pattern unique to (split, i).
std::vector<float> samplePositions(const Mesh& templateMesh, int split, size_t i) {
  std::vector<float> positions = templateMesh.positions;
  for (size_t k = 0; k < positions.size(); ++k) {
    positions[k] += 0.125f * static_cast<float>(split + 1) + 0.03125f * static_cast<float>(i * (k % 7 + 1));
  }
  return positions;
}

MeshSet makeSet(const Mesh& templateMesh, int split, size_t count, size_t attributeCount) {
  MeshSet set;
  set.count = count;
  for (size_t i = 0; i < count; ++i) {
    const std::vector<float> positions = samplePositions(templateMesh, split, i);
    set.positions.insert(set.positions.end(), positions.begin(), positions.end());
    set.labels.push_back((split == 0 ? "train/" : "test/") + std::to_string(i));
    for (size_t a = 0; a < attributeCount; ++a) {
      set.attributes.push_back(
          static_cast<float>(split * 1000 + static_cast<int>(i) * 10 + static_cast<int>(a)));
    }
  }
  return set;
}

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() / ("n3dmm_dataset_" + std::string(info->name()) + "_" +
                                              std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  // A Neural3DMM folder with 6 train and 3 test meshes and two attributes.
  fs::path writeNeural3dmmFolder(bool attributes = true) {
    const fs::path folder = directory_ / "n3dmm";
    const std::vector<std::string> names =
        attributes ? std::vector<std::string>{"jaw", "smile"} : std::vector<std::string>{};
    writeNeural3dmmDataset(folder, template_, names, makeSet(template_, 0, 6, names.size()),
                           makeSet(template_, 1, 3, names.size()));
    return folder;
  }

  void writeMeshAt(const fs::path& path, const Mesh& mesh) {
    fs::create_directories(path.parent_path());
    writeMesh(path, mesh);
  }

  Mesh movedMesh(size_t i) const {
    Mesh mesh = template_;
    mesh.positions = samplePositions(template_, 0, i);
    return mesh;
  }

  void writeText(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream stream(path, std::ios::binary);
    stream << text;
  }

  fs::path directory_;
  Mesh template_ = gridTemplate();
};

// Expects loadDataset to throw a message containing every fragment.
void expectLoadFails(const DatasetSource& source, const std::vector<std::string>& fragments) {
  try {
    loadDataset(source);
    ADD_FAILURE() << "the dataset was accepted";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    for (const std::string& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << message;
    }
  }
}

DatasetSource folderSource(const fs::path& directory, int testEvery = 10) {
  DatasetSource source;
  source.directory = directory;
  source.testEvery = testEvery;
  return source;
}

// ------------------------------------------------------------------------ layout (a): Neural3DMM

TEST_F(DatasetTest, Neural3dmmWriteThenLoadRoundTripsEverything) {
  const fs::path folder = writeNeural3dmmFolder();
  for (const char* file : {"template.obj", "train.npy", "test.npy", "train_attributes.npy",
                           "test_attributes.npy", "attributes.txt"}) {
    EXPECT_TRUE(fs::is_regular_file(folder / file)) << file;
  }
  const Dataset dataset = loadDataset(folderSource(folder));
  EXPECT_EQ(dataset.templateMesh.positions, template_.positions);
  EXPECT_EQ(dataset.templateMesh.triangles, template_.triangles);
  EXPECT_EQ(dataset.vertexCount(), kVertices);
  EXPECT_EQ(dataset.attributeNames, (std::vector<std::string>{"jaw", "smile"}));

  const MeshSet expectedTrain = makeSet(template_, 0, 6, 2), expectedTest = makeSet(template_, 1, 3, 2);
  EXPECT_EQ(dataset.train.count, 6u);
  EXPECT_EQ(dataset.train.positions, expectedTrain.positions);
  EXPECT_EQ(dataset.train.attributes, expectedTrain.attributes);
  EXPECT_EQ(dataset.train.labels, expectedTrain.labels);
  EXPECT_EQ(dataset.test.count, 3u);
  EXPECT_EQ(dataset.test.positions, expectedTest.positions);
  EXPECT_EQ(dataset.test.attributes, expectedTest.attributes);
  EXPECT_EQ(dataset.test.labels, (std::vector<std::string>{"test/0", "test/1", "test/2"}));
  EXPECT_EQ(dataset.validation.count, 0u);
  EXPECT_NE(dataset.description.find(folder.string()), std::string::npos) << dataset.description;
  EXPECT_EQ(dataset.test.mesh(2, kVertices)[0], expectedTest.positions[2 * kVertices * 3]);
}

TEST_F(DatasetTest, Neural3dmmWithoutAttributesWritesAndLoadsNone) {
  const fs::path folder = writeNeural3dmmFolder(false);
  EXPECT_FALSE(fs::exists(folder / "attributes.txt"));
  EXPECT_FALSE(fs::exists(folder / "train_attributes.npy"));
  const Dataset dataset = loadDataset(folderSource(folder));
  EXPECT_TRUE(dataset.attributeNames.empty());
  EXPECT_TRUE(dataset.train.attributes.empty());
  EXPECT_TRUE(dataset.test.attributes.empty());
  EXPECT_EQ(dataset.train.count, 6u);
}

TEST_F(DatasetTest, Neural3dmmReadsFloat64Arrays) {
  const fs::path folder = writeNeural3dmmFolder(false);
  // Replace train.npy by a hand-made float64 file of the same values.
  const NpyArray train = readNpy(folder / "train.npy");
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (6, 9, 3), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = "\x93NUMPY\x01";
  bytes += '\0';
  bytes += static_cast<char>(header.size());
  bytes += '\0';
  bytes += header;
  for (float value : train.values) {
    const double d = value;
    bytes.append(reinterpret_cast<const char*>(&d), sizeof(d));
  }
  writeText(folder / "train.npy", bytes);
  const Dataset dataset = loadDataset(folderSource(folder));
  EXPECT_EQ(dataset.train.positions, train.values);
}

TEST_F(DatasetTest, WriteRefusesInconsistentSets) {
  MeshSet train = makeSet(template_, 0, 2, 1);
  train.positions.pop_back();
  EXPECT_THROW(writeNeural3dmmDataset(directory_ / "w", template_, {"a"}, train, makeSet(template_, 1, 2, 1)),
               std::runtime_error);
  // Attributes without names.
  EXPECT_THROW(writeNeural3dmmDataset(directory_ / "w", template_, {}, makeSet(template_, 0, 2, 1),
                                      makeSet(template_, 1, 2, 1)),
               std::runtime_error);
  EXPECT_THROW(writeNeural3dmmDataset(directory_ / "w", template_, {"a\nb"}, makeSet(template_, 0, 2, 1),
                                      makeSet(template_, 1, 2, 1)),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(directory_ / "w" / "train.npy"));
}

TEST_F(DatasetTest, Neural3dmmRefusesWrongVertexCount) {
  const fs::path folder = writeNeural3dmmFolder();
  const std::vector<float> values(4 * 8 * 3, 0.5f);
  writeNpy(folder / "train.npy", {4, 8, 3}, values.data());
  expectLoadFails(folderSource(folder),
                  {(folder / "train.npy").string(), "expected shape (N, 9, 3), got (4, 8, 3)"});
}

TEST_F(DatasetTest, Neural3dmmRefusesLastDimensionOtherThanThree) {
  const fs::path folder = writeNeural3dmmFolder();
  const std::vector<float> values(3 * 9 * 4, 0.5f);
  writeNpy(folder / "test.npy", {3, 9, 4}, values.data());
  expectLoadFails(folderSource(folder), {"test.npy", "expected shape (N, 9, 3), got (3, 9, 4)", "x, y, z"});
  writeNpy(folder / "test.npy", {3, 27}, values.data());
  expectLoadFails(folderSource(folder), {"test.npy", "expected shape (N, 9, 3), got (3, 27)"});
}

TEST_F(DatasetTest, Neural3dmmRefusesEmptySplits) {
  const fs::path folder = writeNeural3dmmFolder(false);
  writeNpy(folder / "train.npy", {0, 9, 3}, nullptr);
  expectLoadFails(folderSource(folder), {"train.npy", "train split is empty"});
  writeNeural3dmmFolder(false);
  writeNpy(folder / "test.npy", {0, 9, 3}, nullptr);
  expectLoadFails(folderSource(folder), {"test.npy", "test split is empty"});
}

TEST_F(DatasetTest, Neural3dmmRefusesNonFiniteCoordinates) {
  const fs::path folder = writeNeural3dmmFolder(false);
  MeshSet train = makeSet(template_, 0, 3, 0);
  train.positions[(2 * kVertices + 4) * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
  writeNpy(folder / "train.npy", {3, kVertices, 3}, train.positions.data());
  expectLoadFails(folderSource(folder), {"train.npy", "mesh 2, vertex 4", "non-finite"});

  writeNeural3dmmFolder(false);
  MeshSet test = makeSet(template_, 1, 3, 0);
  test.positions[(0 * kVertices + 8) * 3 + 2] = -std::numeric_limits<float>::infinity();
  writeNpy(folder / "test.npy", {3, kVertices, 3}, test.positions.data());
  expectLoadFails(folderSource(folder), {"test.npy", "mesh 0, vertex 8", "non-finite"});
}

TEST_F(DatasetTest, Neural3dmmRefusesMissingPieces) {
  fs::path folder = writeNeural3dmmFolder(false);
  fs::remove(folder / "test.npy");
  expectLoadFails(folderSource(folder), {"test.npy", "missing"});
  folder = writeNeural3dmmFolder(false);
  fs::remove(folder / "train.npy");
  expectLoadFails(folderSource(folder), {"train.npy", "missing"});
  folder = writeNeural3dmmFolder(false);
  fs::remove(folder / "template.obj");
  expectLoadFails(folderSource(folder), {folder.string(), "template.obj, template.ply or template.off"});
}

TEST_F(DatasetTest, Neural3dmmRefusesCorruptFiles) {
  const fs::path folder = writeNeural3dmmFolder(false);
  const std::string bytes = [&] {
    std::ifstream stream(folder / "train.npy", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(stream), {});
  }();
  writeText(folder / "train.npy", bytes.substr(0, bytes.size() - 5));
  expectLoadFails(folderSource(folder), {"train.npy", "truncated data"});
  writeText(folder / "train.npy", "not numpy");
  expectLoadFails(folderSource(folder), {"train.npy", "not an npy file"});
  writeNeural3dmmFolder(false);
  writeText(folder / "template.obj", "v 0 0 0\nf 1 2 3\n");
  expectLoadFails(folderSource(folder), {"template.obj"});
}

TEST_F(DatasetTest, Neural3dmmRefusesMismatchedAttributes) {
  fs::path folder = writeNeural3dmmFolder();
  std::vector<float> values(7 * 2, 1.0f);
  writeNpy(folder / "train_attributes.npy", {7, 2}, values.data());
  expectLoadFails(folderSource(folder), {"train_attributes.npy", "expected shape (6, 2)", "got (7, 2)"});

  folder = writeNeural3dmmFolder();
  values.assign(3 * 3, 1.0f);
  writeNpy(folder / "test_attributes.npy", {3, 3}, values.data());
  expectLoadFails(folderSource(folder), {"test_attributes.npy", "expected shape (3, 2)", "got (3, 3)"});

  folder = writeNeural3dmmFolder();
  writeText(folder / "attributes.txt", "jaw\nsmile\nblink\n");
  expectLoadFails(folderSource(folder), {"train_attributes.npy", "expected shape (6, 3)", "got (6, 2)"});

  folder = writeNeural3dmmFolder();
  fs::remove(folder / "attributes.txt");
  expectLoadFails(folderSource(folder), {"attributes.txt", "missing"});

  folder = writeNeural3dmmFolder();
  fs::remove(folder / "test_attributes.npy");
  expectLoadFails(folderSource(folder), {"test_attributes.npy", "missing"});

  folder = writeNeural3dmmFolder();
  writeText(folder / "attributes.txt", "jaw\n\nsmile\n");
  expectLoadFails(folderSource(folder), {"attributes.txt", "line 2 is empty"});

  folder = writeNeural3dmmFolder();
  writeText(folder / "attributes.txt", "\n\n");  // blank lines only: no names at all
  expectLoadFails(folderSource(folder), {"attributes.txt", ": no attribute names"});

  folder = writeNeural3dmmFolder();
  values.assign(6 * 2, 1.0f);
  values[5] = std::numeric_limits<float>::quiet_NaN();
  writeNpy(folder / "train_attributes.npy", {6, 2}, values.data());
  expectLoadFails(folderSource(folder), {"train_attributes.npy", "mesh 2, attribute 1", "not finite"});
}

TEST_F(DatasetTest, AttributeNamesAcceptCrlfAndNoFinalNewline) {
  const fs::path folder = writeNeural3dmmFolder();
  writeText(folder / "attributes.txt", "jaw\r\nsmile");
  EXPECT_EQ(loadDataset(folderSource(folder)).attributeNames, (std::vector<std::string>{"jaw", "smile"}));
}

TEST_F(DatasetTest, Neural3dmmAcceptsPlyAndOffTemplates) {
  const fs::path folder = writeNeural3dmmFolder(false);
  fs::remove(folder / "template.obj");
  for (const char* name : {"template.ply", "template.off"}) {
    SCOPED_TRACE(name);
    writeMesh(folder / name, template_);
    const Dataset dataset = loadDataset(folderSource(folder));
    EXPECT_EQ(dataset.templateMesh.triangles, template_.triangles);
    EXPECT_EQ(dataset.templateMesh.positions, template_.positions);
    EXPECT_EQ(dataset.train.count, 6u);
    fs::remove(folder / name);
  }
}

// A real mesh from the Assimp test models (installed with libassimp) as the template of both layouts.
TEST_F(DatasetTest, RealMeshTemplateInBothLayouts) {
  const fs::path real = fs::path(N3DMM_ASSIMP_MODELS_DIR) / "OFF" / "Wuson.off";
  ASSERT_TRUE(fs::is_regular_file(real)) << real;
  const Mesh wuson = readMesh(real);
  ASSERT_GT(wuson.vertexCount(), 1000u);

  // COMA layout of binary PLY frames with the real template copied in as template.off.
  const fs::path tree = directory_ / "wuson_tree";
  fs::create_directories(tree);
  fs::copy_file(real, tree / "template.off");
  Random random(11);
  std::vector<std::vector<float>> frames;
  for (int frame = 0; frame < 6; ++frame) {
    Mesh moved = wuson;
    for (float& value : moved.positions) value += static_cast<float>(random.normal() * 0.01);
    frames.push_back(moved.positions);
    writeMeshAt(tree / "wuson" / "walk" / ("frame" + std::to_string(frame) + ".ply"), moved);
  }
  Dataset dataset = loadDataset(folderSource(tree, 3));
  EXPECT_EQ(dataset.templateMesh.triangles, wuson.triangles);
  EXPECT_EQ(dataset.test.labels, (std::vector<std::string>{"wuson/walk/frame2", "wuson/walk/frame5"}));
  ASSERT_EQ(dataset.train.count, 4u);
  EXPECT_EQ(std::vector<float>(dataset.train.mesh(3, wuson.vertexCount()),
                               dataset.train.mesh(3, wuson.vertexCount()) + wuson.positions.size()),
            frames[4]);

  // Written back as a Neural3DMM folder, it loads with the same meshes.
  const fs::path folder = directory_ / "wuson_n3dmm";
  writeNeural3dmmDataset(folder, dataset.templateMesh, {}, dataset.train, dataset.test);
  const Dataset reloaded = loadDataset(folderSource(folder));
  EXPECT_EQ(reloaded.templateMesh.triangles, wuson.triangles);
  EXPECT_EQ(reloaded.train.positions, dataset.train.positions);
  EXPECT_EQ(reloaded.test.positions, dataset.test.positions);

  // A frame of the real mesh with one face rewound is named.
  Mesh rewound = wuson;
  std::swap(rewound.triangles[1000][0], rewound.triangles[1000][1]);
  writeMeshAt(tree / "wuson" / "walk" / "frame3.ply", rewound);
  expectLoadFails(folderSource(tree, 3), {"frame3.ply", "face 1000 is", "template's face 1000 is"});
}

// --------------------------------------------------------------------- layout (b): folder tree

TEST_F(DatasetTest, MeshTreeSplitsEveryTestEveryThMeshInSortedOrder) {
  // COMA layout subject/expression/frame.obj, written out of order to check the sort.
  std::vector<std::string> relative;
  for (const char* subject : {"s2", "s1"}) {
    for (const char* expression : {"smile", "frown"}) {
      for (int frame = 2; frame >= 0; --frame) {
        relative.push_back(std::string(subject) + "/" + expression + "/" + "00" + std::to_string(frame));
      }
    }
  }
  std::vector<std::string> sorted = relative;
  std::sort(sorted.begin(), sorted.end());
  for (const std::string& name : relative) {
    const size_t index = static_cast<size_t>(std::find(sorted.begin(), sorted.end(), name) - sorted.begin());
    writeMeshAt(directory_ / "coma" / (name + ".obj"), movedMesh(index));
  }
  writeText(directory_ / "coma" / "README.txt", "not a mesh");
  fs::create_symlink(directory_ / "coma" / "gone.obj", directory_ / "coma" / "s1" / "broken.obj");

  const Dataset dataset = loadDataset(folderSource(directory_ / "coma", 4));
  // No template.*: the first mesh in sorted order is the template and also a sample.
  EXPECT_EQ(dataset.templateMesh.positions, movedMesh(0).positions);
  EXPECT_EQ(dataset.templateMesh.triangles, template_.triangles);
  ASSERT_EQ(dataset.train.count + dataset.test.count, 12u);
  EXPECT_EQ(dataset.test.labels, (std::vector<std::string>{sorted[3], sorted[7], sorted[11]}));
  EXPECT_EQ(dataset.test.labels[0], "s1/smile/000");
  ASSERT_EQ(dataset.train.count, 9u);
  EXPECT_EQ(dataset.train.labels[0], "s1/frown/000");
  for (size_t i = 0, trainIndex = 0, testIndex = 0; i < 12; ++i) {
    const MeshSet& set = (i + 1) % 4 == 0 ? dataset.test : dataset.train;
    const size_t local = (i + 1) % 4 == 0 ? testIndex++ : trainIndex++;
    const std::vector<float> expected = movedMesh(i).positions;
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), set.mesh(local, kVertices))) << sorted[i];
  }
  EXPECT_TRUE(dataset.attributeNames.empty());
}

TEST_F(DatasetTest, MeshTreeUsesTemplateFileAndExcludesIt) {
  const fs::path folder = directory_ / "tree";
  writeMeshAt(folder / "template.obj", template_);
  for (size_t i = 0; i < 4; ++i) writeMeshAt(folder / "a" / (std::to_string(i) + ".OBJ"), movedMesh(i));
  const Dataset dataset = loadDataset(folderSource(folder, 2));
  EXPECT_EQ(dataset.templateMesh.positions, template_.positions);
  EXPECT_EQ(dataset.train.labels, (std::vector<std::string>{"a/0", "a/2"}));
  EXPECT_EQ(dataset.test.labels, (std::vector<std::string>{"a/1", "a/3"}));
}

TEST_F(DatasetTest, MeshTreeUsesTrainAndTestFolders) {
  const fs::path folder = directory_ / "split";
  writeMeshAt(folder / "train" / "p1" / "a.obj", movedMesh(0));
  writeMeshAt(folder / "train" / "p1" / "b.obj", movedMesh(1));
  writeMeshAt(folder / "train" / "p2" / "a.obj", movedMesh(2));
  writeMeshAt(folder / "test" / "p3" / "a.obj", movedMesh(3));
  writeMeshAt(folder / "extra" / "ignored.obj", movedMesh(4));
  const Dataset dataset = loadDataset(folderSource(folder));
  EXPECT_EQ(dataset.train.labels, (std::vector<std::string>{"train/p1/a", "train/p1/b", "train/p2/a"}));
  EXPECT_EQ(dataset.test.labels, (std::vector<std::string>{"test/p3/a"}));
  const std::vector<float> expected = movedMesh(3).positions;
  EXPECT_EQ(std::vector<float>(dataset.test.positions), expected);
  EXPECT_NE(dataset.description.find("1 others ignored"), std::string::npos) << dataset.description;
}

TEST_F(DatasetTest, MeshTreeRefusesWrongVertexCount) {
  const fs::path folder = directory_ / "tree";
  for (size_t i = 0; i < 3; ++i) writeMeshAt(folder / (std::to_string(i) + ".obj"), movedMesh(i));
  Mesh smaller = template_;
  smaller.positions.resize(smaller.positions.size() + 3, 0.0f);  // an unreferenced extra vertex
  writeMeshAt(folder / "3.obj", smaller);
  expectLoadFails(folderSource(folder, 2), {(folder / "3.obj").string(), "expected 9 vertices", "got 10"});
}

TEST_F(DatasetTest, MeshTreeRefusesDifferentFaces) {
  const fs::path folder = directory_ / "tree";
  for (size_t i = 0; i < 3; ++i) writeMeshAt(folder / (std::to_string(i) + ".obj"), movedMesh(i));
  Mesh flipped = movedMesh(3);
  std::swap(flipped.triangles[5][1], flipped.triangles[5][2]);
  writeMeshAt(folder / "3.obj", flipped);
  const Triangle original = template_.triangles[5];
  const std::string mine = "(" + std::to_string(original[0]) + ", " + std::to_string(original[2]) + ", " +
                           std::to_string(original[1]) + ")";
  const std::string theirs = "(" + std::to_string(original[0]) + ", " + std::to_string(original[1]) + ", " +
                             std::to_string(original[2]) + ")";
  expectLoadFails(folderSource(folder, 2),
                  {(folder / "3.obj").string(), "face 5 is " + mine, "template's face 5 is " + theirs});

  Mesh fewer = movedMesh(3);
  fewer.triangles.pop_back();
  writeMeshAt(folder / "3.obj", fewer);
  expectLoadFails(folderSource(folder, 2), {(folder / "3.obj").string(), "expected 8 triangles", "got 7"});
}

TEST_F(DatasetTest, MeshTreeRefusesNonFiniteAndMalformedMeshes) {
  const fs::path folder = directory_ / "tree";
  for (size_t i = 0; i < 3; ++i) writeMeshAt(folder / (std::to_string(i) + ".obj"), movedMesh(i));
  std::string text;
  for (size_t v = 0; v < kVertices; ++v) text += v == 4 ? "v nan 0 0\n" : "v 0 0 0\n";
  for (const Triangle& t : template_.triangles) {
    text += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
            std::to_string(t[2] + 1) + "\n";
  }
  writeText(folder / "3.obj", text);
  expectLoadFails(folderSource(folder, 2), {(folder / "3.obj").string()});
  writeText(folder / "3.obj", "this is not an obj\n");
  expectLoadFails(folderSource(folder, 2), {(folder / "3.obj").string()});
}

TEST_F(DatasetTest, MeshTreeRefusesEmptySplitsAndBadTestEvery) {
  const fs::path folder = directory_ / "tree";
  for (size_t i = 0; i < 3; ++i) writeMeshAt(folder / (std::to_string(i) + ".obj"), movedMesh(i));
  expectLoadFails(folderSource(folder, 10),
                  {folder.string(), "test split is empty", "3 meshes split with testEvery = 10"});
  expectLoadFails(folderSource(folder, 1), {"testEvery must be at least 2", "got 1"});
  expectLoadFails(folderSource(folder, 0), {"testEvery must be at least 2", "got 0"});

  const fs::path split = directory_ / "split";
  writeMeshAt(split / "train" / "a.obj", movedMesh(0));
  fs::create_directories(split / "test");
  writeText(split / "test" / "notes.txt", "no meshes here");
  expectLoadFails(folderSource(split), {split.string(), "test split is empty", "train/ and test/"});
}

// ----------------------------------------------------------------- layout (c): explicit files

TEST_F(DatasetTest, ExplicitFilesLoad) {
  writeMeshAt(directory_ / "meshes" / "face.obj", template_);
  const MeshSet train = makeSet(template_, 0, 4, 0), test = makeSet(template_, 1, 2, 0);
  fs::create_directories(directory_ / "arrays");
  writeNpy(directory_ / "arrays" / "tr.npy", {4, kVertices, 3}, train.positions.data());
  writeNpy(directory_ / "arrays" / "te.npy", {2, kVertices, 3}, test.positions.data());
  DatasetSource source;
  source.templatePath = directory_ / "meshes" / "face.obj";
  source.trainNpy = directory_ / "arrays" / "tr.npy";
  source.testNpy = directory_ / "arrays" / "te.npy";
  const Dataset dataset = loadDataset(source);
  EXPECT_EQ(dataset.train.positions, train.positions);
  EXPECT_EQ(dataset.test.positions, test.positions);
  EXPECT_EQ(dataset.test.labels, (std::vector<std::string>{"test/0", "test/1"}));
  EXPECT_EQ(dataset.templateMesh.triangles, template_.triangles);

  DatasetSource missing = source;
  missing.testNpy.clear();
  expectLoadFails(missing, {"all of train .npy, test .npy and template"});
  DatasetSource both = source;
  both.directory = directory_;
  expectLoadFails(both, {"either a directory or"});
  DatasetSource absent = source;
  absent.trainNpy = directory_ / "arrays" / "nope.npy";
  expectLoadFails(absent, {"nope.npy", "no such file"});
  const std::vector<float> wrong(4 * 10 * 3, 0.0f);
  writeNpy(directory_ / "arrays" / "tr.npy", {4, 10, 3}, wrong.data());
  expectLoadFails(source, {"tr.npy", "expected shape (N, 9, 3), got (4, 10, 3)"});
}

// ------------------------------------------------------------------------- layout detection

TEST_F(DatasetTest, UnrecognisableFolderSaysWhatWasLookedFor) {
  writeText(directory_ / "junk" / "notes.txt", "hello");
  writeText(directory_ / "junk" / "data.csv", "1,2,3");
  expectLoadFails(folderSource(directory_ / "junk"),
                  {(directory_ / "junk").string(), "no dataset found", "train.npy", "test.npy",
                   "template.obj/.ply/.off", ".obj/.ply/.off meshes"});
  fs::create_directories(directory_ / "empty");
  expectLoadFails(folderSource(directory_ / "empty"), {"no dataset found"});
  expectLoadFails(folderSource(directory_ / "absent"), {"absent", "no such directory"});
  expectLoadFails(folderSource(directory_ / "junk" / "notes.txt"), {"notes.txt", "not a directory"});
  expectLoadFails(DatasetSource{}, {"no directory and no files"});
}

TEST_F(DatasetTest, TemplateOnlyFolderIsNotADataset) {
  writeMeshAt(directory_ / "t" / "template.obj", template_);
  expectLoadFails(folderSource(directory_ / "t"), {"no dataset found"});
}

// ----------------------------------------------------------------------------- splitValidation

Dataset numberedDataset(size_t trainCount) {
  Dataset dataset;
  dataset.templateMesh = gridTemplate();
  dataset.attributeNames = {"index"};
  dataset.train = makeSet(dataset.templateMesh, 0, trainCount, 1);
  dataset.test = makeSet(dataset.templateMesh, 1, 2, 1);
  return dataset;
}

size_t labelIndex(const std::string& label) {
  return std::stoul(label.substr(label.find('/') + 1));
}

void expectSplitConsistent(const Dataset& dataset, size_t originalCount) {
  const Mesh templateMesh = gridTemplate();
  std::set<std::string> seen;
  for (const MeshSet* set : {&dataset.train, &dataset.validation}) {
    ASSERT_EQ(set->labels.size(), set->count);
    ASSERT_EQ(set->positions.size(), set->count * kVertices * 3);
    ASSERT_EQ(set->attributes.size(), set->count);
    for (size_t i = 0; i < set->count; ++i) {
      const size_t original = labelIndex(set->labels[i]);
      EXPECT_TRUE(seen.insert(set->labels[i]).second) << set->labels[i];
      const std::vector<float> expected = samplePositions(templateMesh, 0, original);
      EXPECT_TRUE(std::equal(expected.begin(), expected.end(), set->mesh(i, kVertices))) << set->labels[i];
      EXPECT_EQ(set->attributes[i], static_cast<float>(original * 10));
      if (i > 0) {
        EXPECT_LT(labelIndex(set->labels[i - 1]), original) << "order within a split is kept";
      }
    }
  }
  EXPECT_EQ(seen.size(), originalCount);
}

TEST_F(DatasetTest, SplitValidationMovesRoundedFractionCarryingEverything) {
  Dataset dataset = numberedDataset(20);
  splitValidation(dataset, 0.25, 7);
  EXPECT_EQ(dataset.validation.count, 5u);
  EXPECT_EQ(dataset.train.count, 15u);
  expectSplitConsistent(dataset, 20);
  EXPECT_EQ(dataset.test.count, 2u);
}

TEST_F(DatasetTest, SplitValidationIsSeededAndDeterministic) {
  Dataset a = numberedDataset(30), b = numberedDataset(30);
  splitValidation(a, 0.2, 42);
  splitValidation(b, 0.2, 42);
  EXPECT_EQ(a.validation.labels, b.validation.labels);
  EXPECT_EQ(a.train.labels, b.train.labels);
  EXPECT_EQ(a.validation.positions, b.validation.positions);
  bool anyDifferent = false;
  for (uint64_t seed = 1; seed < 6; ++seed) {
    Dataset c = numberedDataset(30);
    splitValidation(c, 0.2, seed);
    anyDifferent = anyDifferent || c.validation.labels != a.validation.labels;
  }
  EXPECT_TRUE(anyDifferent) << "the seed must change the split";
}

TEST_F(DatasetTest, SplitValidationEdgeCounts) {
  Dataset dataset = numberedDataset(10);
  splitValidation(dataset, 0.01, 1);  // rounds to 0, but at least one moves
  EXPECT_EQ(dataset.validation.count, 1u);
  expectSplitConsistent(dataset, 10);

  dataset = numberedDataset(2);
  splitValidation(dataset, 0.9, 1);  // rounds to 2, but one must stay in train
  EXPECT_EQ(dataset.validation.count, 1u);
  EXPECT_EQ(dataset.train.count, 1u);
  expectSplitConsistent(dataset, 2);

  dataset = numberedDataset(1);
  splitValidation(dataset, 0.5, 1);
  EXPECT_EQ(dataset.validation.count, 0u);
  EXPECT_EQ(dataset.train.count, 1u);

  dataset = numberedDataset(10);
  splitValidation(dataset, 0.0, 1);
  EXPECT_EQ(dataset.validation.count, 0u);
  EXPECT_EQ(dataset.train.count, 10u);

  dataset = numberedDataset(10);
  dataset.train.labels.pop_back();
  EXPECT_THROW(splitValidation(dataset, 0.5, 1), std::runtime_error);

  dataset = numberedDataset(10);
  EXPECT_THROW(splitValidation(dataset, -0.1, 1), std::runtime_error);
  EXPECT_THROW(splitValidation(dataset, 1.0, 1), std::runtime_error);
  EXPECT_THROW(splitValidation(dataset, std::nan(""), 1), std::runtime_error);
  EXPECT_EQ(dataset.train.count, 10u);
}

TEST_F(DatasetTest, SplitValidationOnLoadedNeural3dmmDataset) {
  Dataset dataset = loadDataset(folderSource(writeNeural3dmmFolder()));
  splitValidation(dataset, 0.5, 3);
  EXPECT_EQ(dataset.validation.count, 3u);
  EXPECT_EQ(dataset.train.count, 3u);
  EXPECT_EQ(dataset.validation.attributes.size(), 6u);
  for (size_t i = 0; i < dataset.validation.count; ++i) {
    const size_t original = labelIndex(dataset.validation.labels[i]);
    EXPECT_EQ(dataset.validation.attributes[2 * i + 1], static_cast<float>(original * 10 + 1));
  }
}

// ------------------------------------------------------------------------------- Normalisation

TEST_F(DatasetTest, NormalisationFitsExactMeanAndPopulationStd) {
  // Two vertices, three meshes; coordinates chosen for exact statistics.
  MeshSet set;
  set.count = 3;
  set.positions = {
      1, 10, 5, 0, 1000, -2,  // mesh 0
      2, 14, 5, 0, 1001, -4,  // mesh 1
      3, 12, 5, 0, 1002, -6,  // mesh 2
  };
  const Normalisation n = Normalisation::fit(set, 2);
  const std::vector<float> expectedMean = {2, 12, 5, 0, 1001, -4};
  EXPECT_EQ(n.mean, expectedMean);
  const float s23 = static_cast<float>(std::sqrt(2.0 / 3.0)), s83 = static_cast<float>(std::sqrt(8.0 / 3.0));
  const std::vector<float> expectedStd = {s23, s83, 1e-6f, 1e-6f, s23, 2 * s23};
  EXPECT_EQ(n.std, expectedStd);

  std::vector<float> positions = set.positions;
  n.normalise(positions.data(), 3);
  for (float value : positions) EXPECT_TRUE(std::isfinite(value));
  EXPECT_EQ(positions[2], 0.0f);  // the constant coordinate maps to 0, not NaN
  EXPECT_FLOAT_EQ(positions[0], -1.0f / s23);
  EXPECT_FLOAT_EQ(positions[6 + 1], 2.0f / s83);

  const Normalisation floored = Normalisation::fit(set, 2, 1.0f);
  EXPECT_EQ(floored.std[0], 1.0f);  // 0.816 floored to 1
  EXPECT_EQ(floored.std[1], s83);   // 1.633 stays
}

TEST_F(DatasetTest, NormalisationRoundTripsAndStandardises) {
  Random random(5);
  MeshSet set;
  set.count = 40;
  const size_t vertexCount = 25;
  for (size_t i = 0; i < set.count * vertexCount * 3; ++i) {
    set.positions.push_back(static_cast<float>(100.0 * static_cast<double>(i % 3) + random.normal() * 3.0));
  }
  const Normalisation n = Normalisation::fit(set, vertexCount);
  std::vector<float> positions = set.positions;
  n.normalise(positions.data(), set.count);
  for (size_t k = 0; k < vertexCount * 3; ++k) {
    double sum = 0, squares = 0;
    for (size_t m = 0; m < set.count; ++m) sum += positions[m * vertexCount * 3 + k];
    const double mean = sum / static_cast<double>(set.count);
    for (size_t m = 0; m < set.count; ++m) {
      squares += std::pow(positions[m * vertexCount * 3 + k] - mean, 2);
    }
    EXPECT_NEAR(mean, 0.0, 1e-5);
    EXPECT_NEAR(std::sqrt(squares / static_cast<double>(set.count)), 1.0, 1e-5);
  }
  n.denormalise(positions.data(), set.count);
  for (size_t i = 0; i < positions.size(); ++i) ASSERT_NEAR(positions[i], set.positions[i], 1e-5) << i;
}

TEST_F(DatasetTest, NormalisationIsPreciseFarFromTheOrigin) {
  // Spread 0.001 around 5000: a one-pass float or E[x^2]-E[x]^2 formula would lose it entirely.
  MeshSet set;
  set.count = 4;
  set.positions = {5000.0f, 5000.0f, 5000.0f, 5000.001f, 5000.001f, 5000.001f,
                   5000.0f, 5000.0f, 5000.0f, 5000.001f, 5000.001f, 5000.001f};
  const Normalisation n = Normalisation::fit(set, 1);
  const double spread = static_cast<double>(5000.001f) - 5000.0;
  EXPECT_NEAR(n.std[0], spread / 2, 1e-9);
}

TEST_F(DatasetTest, NormalisationRefusesBadInput) {
  MeshSet empty;
  EXPECT_THROW(Normalisation::fit(empty, 9), std::runtime_error);
  MeshSet set = makeSet(gridTemplate(), 0, 2, 0);
  EXPECT_THROW(Normalisation::fit(set, 8), std::runtime_error);
  EXPECT_THROW(Normalisation::fit(set, 9, 0.0f), std::runtime_error);
  EXPECT_THROW(Normalisation::fit(set, 9, std::nanf("")), std::runtime_error);
}

}  // namespace
}  // namespace n3dmm
