// The model file's sections, by group. Index:
// [SECTION] Section names
// [SECTION] Validation helpers
// [SECTION] Writing helpers
// [SECTION] Reading helpers
// [SECTION] The template mesh
// [SECTION] The hierarchy: levels, kept vertices, up-sampling
// [SECTION] The spirals of every level
// [SECTION] The per-vertex normalisation
// [SECTION] The autoencoder: network, latent statistics, mixture, latent GAN, semantic directions
// [SECTION] The generator: network and prior
// [SECTION] The PCA baseline
// [SECTION] Metadata
// [SECTION] The sample meshes (labels, attributes)
// [SECTION] The table of section groups
// [SECTION] Public functions
// [SECTION] Metadata helpers
#include "model/format/checkpoint.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <unordered_set>

// Triangles are copied to and from flat int32 arrays.
static_assert(sizeof(n3dmm::Triangle) == 3 * sizeof(int32_t), "Triangle must be three packed int32 values");

namespace n3dmm {
namespace {

// [SECTION] Section names
// One place for the writer, the reader and the validator's messages.
constexpr char kTemplatePositions[] = "template/positions";
constexpr char kTemplateTriangles[] = "template/triangles";
constexpr char kLevelCount[] = "hierarchy/level_count";
constexpr char kComponentCount[] = "hierarchy/component_count";
constexpr char kNormalisationMean[] = "normalisation/mean";
constexpr char kNormalisationStd[] = "normalisation/std";
constexpr char kAutoencoder[] = "autoencoder";
constexpr char kGenerator[] = "generator";
constexpr char kSemanticNames[] = "autoencoder/semantic/names";
constexpr char kSemanticDirections[] = "autoencoder/semantic/directions";
// Per direction: the attribute's mean, low, high, then the direction's r2.
constexpr char kSemanticStatistics[] = "autoencoder/semantic/statistics";
constexpr char kSemanticReadout[] =
    "autoencoder/semantic/readout";  // [count, d + 1]: readout, then intercept
constexpr char kPcaMean[] = "pca/mean";
constexpr char kPcaComponents[] = "pca/components";
constexpr char kPcaVariances[] = "pca/variances";
constexpr char kPcaTotalVariance[] = "pca/total_variance";
constexpr char kMetadataPrefix[] = "metadata/";
constexpr char kSamplePositions[] = "samples/positions";
constexpr char kSampleLabels[] = "samples/labels";
constexpr char kSampleAttributes[] = "samples/attributes";
constexpr char kSampleAttributeNames[] = "samples/attribute_names";

std::string levelSection(size_t level, const char* field) {
  return "hierarchy/level/" + std::to_string(level) + "/" + field;
}
std::string keptSection(size_t index) {
  return "hierarchy/kept_vertices/" + std::to_string(index);
}
std::string upSection(size_t index, const char* field) {
  return "hierarchy/up/" + std::to_string(index) + "/" + field;
}
std::string spiralSection(size_t level, const char* field) {
  return "spirals/" + std::to_string(level) + "/" + field;
}
std::string partSection(const char* part, const char* field) {
  return std::string(part) + "/" + field;
}
std::string latentGanLayerSection(size_t layer, const char* field) {
  return "autoencoder/latent/gan/layer/" + std::to_string(layer) + "/" + field;
}
std::string weightPrefix(const char* part) {
  return std::string(part) + "/weights/";
}

[[noreturn]] void fail(const std::string& source, const std::string& section, const std::string& message) {
  throw std::runtime_error(source + ": section '" + section + "': " + message);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Validation helpers

void checkIndexRange(const std::string& source, const std::string& section, const int32_t* values,
                     size_t count, int64_t bound, const char* what) {
  for (size_t i = 0; i < count; ++i) {
    if (values[i] < 0 || values[i] >= bound) {
      fail(source, section,
           std::string(what) + " " + std::to_string(i) + " is " + std::to_string(values[i]) +
               ", expected 0 to " + std::to_string(bound - 1));
    }
  }
}

void checkMesh(const std::string& source, const std::string& positionsSection,
               const std::string& trianglesSection, const Mesh& mesh) {
  if (mesh.positions.size() % 3 != 0) {
    fail(source, positionsSection,
         std::to_string(mesh.positions.size()) + " coordinates, not a multiple of 3");
  }
  if (mesh.vertexCount() == 0) fail(source, positionsSection, "no vertices");
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!std::isfinite(mesh.positions[i])) {
      fail(source, positionsSection,
           "coordinate " + std::to_string(i % 3) + " of vertex " + std::to_string(i / 3) + " is not finite");
    }
  }
  const auto vertexCount = static_cast<int64_t>(mesh.vertexCount());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (size_t k = 0; k < 3; ++k) {
      const int32_t vertex = mesh.triangles[t][k];
      if (vertex < 0 || vertex >= vertexCount) {
        fail(source, trianglesSection,
             "corner " + std::to_string(3 * t + k) + " is " + std::to_string(vertex) + ", expected 0 to " +
                 std::to_string(vertexCount - 1));
      }
    }
  }
}

void checkSparse(const std::string& source, size_t index, const SparseMatrix& matrix, size_t rows,
                 size_t cols) {
  const std::string rowStart = upSection(index, "row_start");
  if (matrix.rows != rows || matrix.cols != cols) {
    fail(source, rowStart,
         "up-sampling matrix is " + std::to_string(matrix.rows) + " x " + std::to_string(matrix.cols) +
             ", the levels need " + std::to_string(rows) + " x " + std::to_string(cols));
  }
  if (matrix.rowStart.size() != rows + 1) {
    fail(source, rowStart,
         std::to_string(matrix.rowStart.size()) + " row offsets, expected " + std::to_string(rows + 1));
  }
  if (matrix.rowStart[0] != 0) fail(source, rowStart, "the first row offset is not 0");
  for (size_t r = 0; r < rows; ++r) {
    if (matrix.rowStart[r + 1] < matrix.rowStart[r])
      fail(source, rowStart, "offsets decrease at row " + std::to_string(r));
  }
  const auto nonZeros = static_cast<size_t>(matrix.rowStart[rows]);
  if (matrix.columns.size() != nonZeros) {
    fail(source, upSection(index, "columns"),
         std::to_string(matrix.columns.size()) + " columns, the row offsets end at " +
             std::to_string(nonZeros));
  }
  if (matrix.values.size() != nonZeros) {
    fail(
        source, upSection(index, "values"),
        std::to_string(matrix.values.size()) + " values, the row offsets end at " + std::to_string(nonZeros));
  }
  checkIndexRange(source, upSection(index, "columns"), matrix.columns.data(), nonZeros,
                  static_cast<int64_t>(cols), "entry");
  for (size_t k = 0; k < nonZeros; ++k) {
    if (!std::isfinite(matrix.values[k]))
      fail(source, upSection(index, "values"), "value " + std::to_string(k) + " is not finite");
  }
}

std::string sizesText(const torch::Tensor& tensor) {
  Shape shape;
  for (int64_t extent : tensor.sizes()) shape.push_back(static_cast<uint64_t>(extent));
  return shapeText(shape);
}

void checkFloatTensor(const std::string& source, const std::string& section, const torch::Tensor& tensor,
                      const std::vector<int64_t>& expected) {
  if (!tensor.defined()) fail(source, section, "missing (undefined tensor)");
  if (tensor.scalar_type() != torch::kFloat && tensor.scalar_type() != torch::kDouble) {
    fail(source, section,
         std::string("expected float32 or float64, found ") + c10::toString(tensor.scalar_type()));
  }
  if (tensor.sizes().vec() != expected) {
    Shape expectedShape(expected.begin(), expected.end());
    fail(source, section, "expected shape " + shapeText(expectedShape) + ", found " + sizesText(tensor));
  }
}

void checkArchitecture(const std::string& source, const char* part, const Architecture& architecture,
                       size_t levelCount) {
  const std::string section = partSection(part, "architecture");
  try {
    architecture.validate();
  } catch (const std::invalid_argument& error) {
    fail(source, section, error.what());
  }
  if (architecture.levelCount() != levelCount) {
    fail(source, section,
         std::to_string(architecture.levelCount()) + " levels, the hierarchy has " +
             std::to_string(levelCount));
  }
}

void checkWeights(const std::string& source, const char* part, const NamedTensors& weights) {
  const std::string prefix = weightPrefix(part);
  if (weights.empty()) fail(source, prefix + "*", "no weights");
  std::unordered_set<std::string> names;
  for (const auto& [name, tensor] : weights) {
    const std::string section = prefix + name;
    if (name.empty()) fail(source, section, "empty weight name");
    if (section.size() > kArchiveMaxNameLength || !isValidUtf8(name)) {
      fail(source, section,
           "weight names must be valid UTF-8 of at most " +
               std::to_string(kArchiveMaxNameLength - prefix.size()) + " bytes");
    }
    if (!names.insert(name).second) fail(source, section, "duplicate weight name");
    if (!tensor.defined()) fail(source, section, "undefined tensor");
    const auto type = tensor.scalar_type();
    if (type != torch::kFloat && type != torch::kDouble && type != torch::kInt && type != torch::kLong) {
      fail(source, section,
           std::string("unsupported dtype ") + c10::toString(type) +
               " (expected float32, float64, int32 or int64)");
    }
  }
}

bool hasNul(const std::string& text) {
  return text.find('\0') != std::string::npos;
}

void checkStringList(const std::string& source, const char* section, const std::vector<std::string>& items) {
  for (size_t i = 0; i < items.size(); ++i) {
    if (hasNul(items[i])) fail(source, section, "item " + std::to_string(i) + " contains a NUL character");
  }
}

void checkSemanticDirections(const std::string& source, const std::vector<SemanticDirection>& directions,
                             int64_t latentSize) {
  std::unordered_set<std::string> names;
  for (size_t k = 0; k < directions.size(); ++k) {
    const SemanticDirection& direction = directions[k];
    const std::string which = "direction " + std::to_string(k);
    if (direction.name.empty()) fail(source, kSemanticNames, which + " has an empty name");
    if (hasNul(direction.name)) fail(source, kSemanticNames, which + " contains a NUL character");
    if (!names.insert(direction.name).second)
      fail(source, kSemanticNames, "duplicate name '" + direction.name + "'");
    // One value per latent dimension, each finite: the direction, and the readout beside it.
    for (const auto& [section, values] : {std::pair{kSemanticDirections, &direction.direction},
                                          std::pair{kSemanticReadout, &direction.readout}}) {
      if (values->size() != static_cast<size_t>(latentSize)) {
        fail(source, section,
             which + " has " + std::to_string(values->size()) + " values, expected " + std::to_string(latentSize));
      }
      for (size_t i = 0; i < values->size(); ++i) {
        if (!std::isfinite((*values)[i]))
          fail(source, section, which + ", value " + std::to_string(i) + " is not finite");
      }
    }
    if (!std::isfinite(direction.readoutIntercept))
      fail(source, kSemanticReadout, which + ": the intercept is not finite");
    if (!std::isfinite(direction.mean) || !std::isfinite(direction.low) || !std::isfinite(direction.high) ||
        !(direction.low <= direction.mean && direction.mean <= direction.high)) {
      fail(source, kSemanticStatistics,
           which + ": mean " + std::to_string(direction.mean) + ", low " + std::to_string(direction.low) +
               ", high " + std::to_string(direction.high) + ", expected finite with low <= mean <= high");
    }
    if (!(direction.r2 >= 0 && direction.r2 <= 1)) {
      fail(source, kSemanticStatistics, which + ": r2 " + std::to_string(direction.r2) + ", expected 0 to 1");
    }
  }
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Writing helpers

void addInt64(ArchiveWriter& writer, const std::string& name, int64_t value) {
  writer.addInt64s(name, {}, {value});
}
void addDouble(ArchiveWriter& writer, const std::string& name, double value) {
  writer.addDoubles(name, {}, {value});
}

void addMesh(ArchiveWriter& writer, const std::string& positions, const std::string& triangles,
             const Mesh& mesh) {
  writer.addFloats(positions, {mesh.vertexCount(), 3}, mesh.positions);
  std::vector<int32_t> corners(mesh.triangles.size() * 3);
  if (!corners.empty()) std::memcpy(corners.data(), mesh.triangles.data(), corners.size() * sizeof(int32_t));
  writer.addInt32s(triangles, {mesh.triangleCount(), 3}, corners);
}

// Items each followed by NUL, which no label or name may contain (validated).
std::string joinedStrings(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += item + '\0';
  return text;
}

void addDoubleList(ArchiveWriter& writer, const std::string& name, const std::vector<double>& values) {
  writer.addDoubles(name, {values.size()}, values);
}

void addTraining(ArchiveWriter& writer, const char* part, const TrainingState& training) {
  writer.addBytes(partSection(part, "training/optimizer"), training.optimizerState);
  addInt64(writer, partSection(part, "training/epoch"), training.epoch);
  addInt64(writer, partSection(part, "training/step_in_epoch"), training.stepInEpoch);
  addInt64(writer, partSection(part, "training/global_step"), training.globalStep);
  addDouble(writer, partSection(part, "training/learning_rate"), training.learningRate);
  addDouble(writer, partSection(part, "training/best_validation_error"), training.bestValidationError);
  addInt64(writer, partSection(part, "training/best_epoch"), training.bestEpoch);
  int64_t seed = 0;
  std::memcpy(&seed, &training.seed, sizeof(seed));  // the same 64 bits, whatever the sign
  addInt64(writer, partSection(part, "training/seed"), seed);
  addDouble(writer, partSection(part, "training/seconds_trained"), training.secondsTrained);
  addDoubleList(writer, partSection(part, "training/train_loss_per_epoch"), training.trainLossPerEpoch);
  addDoubleList(writer, partSection(part, "training/validation_error_per_epoch"),
                training.validationErrorPerEpoch);
}

void addNetwork(ArchiveWriter& writer, const char* part, const Architecture& architecture,
                const NamedTensors& weights, const TrainingState& training) {
  writer.addText(partSection(part, "architecture"), architecture.toText());
  for (const auto& [name, tensor] : weights) writer.addTensor(weightPrefix(part) + name, tensor);
  addTraining(writer, part, training);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Reading helpers

int64_t readInt64(const ArchiveReader& archive, const std::string& name) {
  return archive.int64s(name, Shape{}).front();
}
double readDouble(const ArchiveReader& archive, const std::string& name) {
  return archive.doubles(name, Shape{}).front();
}

size_t readCount(const ArchiveReader& archive, const std::string& name) {
  const int64_t value = readInt64(archive, name);
  if (value < 0) fail(archive.sourceName(), name, "negative count " + std::to_string(value));
  return static_cast<size_t>(value);
}

Mesh readMesh(const ArchiveReader& archive, const std::string& positions, const std::string& triangles) {
  Mesh mesh;
  mesh.positions = archive.floats(positions, Shape{kAnyExtent, 3});
  const std::vector<int32_t> corners = archive.int32s(triangles, Shape{kAnyExtent, 3});
  mesh.triangles.resize(corners.size() / 3);
  if (!corners.empty()) std::memcpy(mesh.triangles.data(), corners.data(), corners.size() * sizeof(int32_t));
  return mesh;
}

std::vector<std::string> readStrings(const ArchiveReader& archive, const std::string& name) {
  const std::string text = archive.text(name);
  if (!text.empty() && text.back() != '\0')
    fail(archive.sourceName(), name, "the last item is not NUL-terminated");
  std::vector<std::string> items;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\0', start);
    items.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return items;
}

Architecture readArchitecture(const ArchiveReader& archive, const char* part) {
  const std::string section = partSection(part, "architecture");
  const std::string text = archive.text(section);
  try {
    return Architecture::fromText(text);
  } catch (const std::exception& error) {
    fail(archive.sourceName(), section, error.what());
  }
}

NamedTensors readWeights(const ArchiveReader& archive, const char* part) {
  const std::string prefix = weightPrefix(part);
  NamedTensors weights;
  for (const std::string& name : archive.sectionNames()) {
    if (name.compare(0, prefix.size(), prefix) == 0)
      weights.emplace_back(name.substr(prefix.size()), archive.tensor(name));
  }
  return weights;
}

TrainingState readTraining(const ArchiveReader& archive, const char* part) {
  TrainingState training;
  training.optimizerState = archive.bytes(partSection(part, "training/optimizer"));
  training.epoch = readInt64(archive, partSection(part, "training/epoch"));
  training.stepInEpoch = readInt64(archive, partSection(part, "training/step_in_epoch"));
  training.globalStep = readInt64(archive, partSection(part, "training/global_step"));
  training.learningRate = readDouble(archive, partSection(part, "training/learning_rate"));
  training.bestValidationError = readDouble(archive, partSection(part, "training/best_validation_error"));
  training.bestEpoch = readInt64(archive, partSection(part, "training/best_epoch"));
  const int64_t seed = readInt64(archive, partSection(part, "training/seed"));
  std::memcpy(&training.seed, &seed, sizeof(seed));
  training.secondsTrained = readDouble(archive, partSection(part, "training/seconds_trained"));
  training.trainLossPerEpoch =
      archive.doubles(partSection(part, "training/train_loss_per_epoch"), Shape{kAnyExtent});
  training.validationErrorPerEpoch =
      archive.doubles(partSection(part, "training/validation_error_per_epoch"), Shape{kAnyExtent});
  return training;
}

// The counterpart of addNetwork, for an AutoencoderPart or a GeneratorPart.
template <typename Part>
void readNetwork(const ArchiveReader& archive, const char* name, Part& part) {
  part.architecture = readArchitecture(archive, name);
  part.weights = readWeights(archive, name);
  part.training = readTraining(archive, name);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The template mesh

void validateTemplate(const Checkpoint& checkpoint, const std::string& source) {
  checkMesh(source, kTemplatePositions, kTemplateTriangles, checkpoint.templateMesh);
}

void encodeTemplate(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  addMesh(writer, kTemplatePositions, kTemplateTriangles, checkpoint.templateMesh);
}

void decodeTemplate(const ArchiveReader& archive, Checkpoint& checkpoint) {
  checkpoint.templateMesh = readMesh(archive, kTemplatePositions, kTemplateTriangles);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The hierarchy: levels, kept vertices, up-sampling

void validateLevels(const Checkpoint& checkpoint, const std::string& source) {
  const MeshHierarchy& hierarchy = checkpoint.hierarchy;
  const size_t vertexCount = checkpoint.templateMesh.vertexCount(), levelCount = hierarchy.levels.size();
  if (levelCount == 0) fail(source, kLevelCount, "the hierarchy has no levels");
  if (hierarchy.levels[0].mesh.positions != checkpoint.templateMesh.positions ||
      hierarchy.levels[0].mesh.triangles != checkpoint.templateMesh.triangles) {
    fail(source, kTemplatePositions, "hierarchy level 0 is not the template mesh");
  }
  if (hierarchy.componentCount < 1 || static_cast<size_t>(hierarchy.componentCount) > vertexCount) {
    fail(source, kComponentCount,
         std::to_string(hierarchy.componentCount) + " components, expected 1 to " +
             std::to_string(vertexCount));
  }
  if (hierarchy.keptVertices.size() != levelCount - 1 || hierarchy.down.size() != levelCount - 1 ||
      hierarchy.up.size() != levelCount - 1) {
    fail(source, kLevelCount,
         std::to_string(levelCount) + " levels need " + std::to_string(levelCount - 1) +
             " kept-vertex lists and sampling matrices, found " +
             std::to_string(hierarchy.keptVertices.size()) + ", " + std::to_string(hierarchy.down.size()) +
             " down and " + std::to_string(hierarchy.up.size()) + " up");
  }
  for (size_t level = 0; level < levelCount; ++level) {
    const HierarchyLevel& current = hierarchy.levels[level];
    if (level > 0) {
      checkMesh(source, levelSection(level, "positions"), levelSection(level, "triangles"), current.mesh);
    }
    const std::string componentSection = levelSection(level, "component_of_vertex");
    if (current.componentOfVertex.size() != current.mesh.vertexCount()) {
      fail(source, componentSection,
           std::to_string(current.componentOfVertex.size()) + " labels for " +
               std::to_string(current.mesh.vertexCount()) + " vertices");
    }
    checkIndexRange(source, componentSection, current.componentOfVertex.data(),
                    current.componentOfVertex.size(), hierarchy.componentCount, "label");
  }
}

void validateSampling(const Checkpoint& checkpoint, const std::string& source) {
  const MeshHierarchy& hierarchy = checkpoint.hierarchy;
  for (size_t i = 0; i + 1 < hierarchy.levels.size(); ++i) {
    const size_t fineCount = hierarchy.levels[i].mesh.vertexCount();
    const size_t coarseCount = hierarchy.levels[i + 1].mesh.vertexCount();
    const std::vector<int32_t>& kept = hierarchy.keptVertices[i];
    if (kept.size() != coarseCount) {
      fail(source, keptSection(i),
           std::to_string(kept.size()) + " kept vertices, level " + std::to_string(i + 1) + " has " +
               std::to_string(coarseCount));
    }
    checkIndexRange(source, keptSection(i), kept.data(), kept.size(), static_cast<int64_t>(fineCount),
                    "entry");
    // Down-sampling is not stored but rebuilt from the kept vertices, so it must be exactly that selection.
    const SparseMatrix& down = hierarchy.down[i];
    bool selects = down.rows == coarseCount && down.cols == fineCount && down.columns == kept &&
                   down.rowStart.size() == coarseCount + 1 && down.values.size() == coarseCount;
    for (size_t r = 0; selects && r <= coarseCount; ++r)
      selects = down.rowStart[r] == static_cast<int32_t>(r);
    for (size_t r = 0; selects && r < coarseCount; ++r) selects = down.values[r] == 1.0f;
    if (!selects)
      fail(source, keptSection(i), "the down-sampling matrix does not select exactly the kept vertices");
    checkSparse(source, i, hierarchy.up[i], fineCount, coarseCount);
  }
}

void validateHierarchy(const Checkpoint& checkpoint, const std::string& source) {
  validateLevels(checkpoint, source);
  validateSampling(checkpoint, source);
}

void encodeHierarchy(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  const MeshHierarchy& hierarchy = checkpoint.hierarchy;
  addInt64(writer, kLevelCount, static_cast<int64_t>(hierarchy.levels.size()));
  writer.addInt32s(kComponentCount, {}, {hierarchy.componentCount});
  for (size_t level = 0; level < hierarchy.levels.size(); ++level) {
    const HierarchyLevel& current = hierarchy.levels[level];
    if (level > 0)
      addMesh(writer, levelSection(level, "positions"), levelSection(level, "triangles"), current.mesh);
    writer.addInt32s(levelSection(level, "component_of_vertex"), {current.componentOfVertex.size()},
                     current.componentOfVertex);
  }
  for (size_t i = 0; i < hierarchy.keptVertices.size(); ++i) {
    writer.addInt32s(keptSection(i), {hierarchy.keptVertices[i].size()}, hierarchy.keptVertices[i]);
    const SparseMatrix& up = hierarchy.up[i];
    writer.addInt32s(upSection(i, "row_start"), {up.rowStart.size()}, up.rowStart);
    writer.addInt32s(upSection(i, "columns"), {up.columns.size()}, up.columns);
    writer.addFloats(upSection(i, "values"), {up.values.size()}, up.values);
  }
}

void decodeHierarchy(const ArchiveReader& archive, Checkpoint& checkpoint) {
  // Every level has sections of its own, so a count beyond the section count is refused before any loop.
  const int64_t levelCount = readInt64(archive, kLevelCount);
  if (levelCount < 1 || static_cast<uint64_t>(levelCount) > archive.sectionCount()) {
    fail(archive.sourceName(), kLevelCount,
         std::to_string(levelCount) + " levels, expected 1 to " + std::to_string(archive.sectionCount()));
  }
  const auto levels = static_cast<size_t>(levelCount);
  MeshHierarchy& hierarchy = checkpoint.hierarchy;
  hierarchy.componentCount = archive.int32s(kComponentCount, Shape{}).front();
  for (size_t level = 0; level < levels; ++level) {
    HierarchyLevel current;
    current.mesh =
        level == 0 ? checkpoint.templateMesh
                   : readMesh(archive, levelSection(level, "positions"), levelSection(level, "triangles"));
    current.componentOfVertex =
        archive.int32s(levelSection(level, "component_of_vertex"), Shape{current.mesh.vertexCount()});
    hierarchy.levels.push_back(std::move(current));
  }
  for (size_t i = 0; i + 1 < levels; ++i) {
    const size_t fineCount = hierarchy.levels[i].mesh.vertexCount();
    const size_t coarseCount = hierarchy.levels[i + 1].mesh.vertexCount();
    hierarchy.keptVertices.push_back(archive.int32s(keptSection(i), Shape{coarseCount}));
    hierarchy.down.push_back(selectionMatrix(hierarchy.keptVertices.back(), fineCount));
    SparseMatrix up;
    up.rows = fineCount;
    up.cols = coarseCount;
    up.rowStart = archive.int32s(upSection(i, "row_start"), Shape{fineCount + 1});
    up.columns = archive.int32s(upSection(i, "columns"), Shape{kAnyExtent});
    up.values = archive.floats(upSection(i, "values"), Shape{up.columns.size()});
    hierarchy.up.push_back(std::move(up));
  }
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The spirals of every level

void validateSpirals(const Checkpoint& checkpoint, const std::string& source) {
  const size_t levelCount = checkpoint.hierarchy.levels.size();
  if (checkpoint.spirals.size() != levelCount) {
    fail(source, kLevelCount,
         std::to_string(levelCount) + " levels but " + std::to_string(checkpoint.spirals.size()) +
             " spiral sets");
  }
  for (size_t level = 0; level < levelCount; ++level) {
    const SpiralSet& spirals = checkpoint.spirals[level];
    const size_t levelVertices = checkpoint.hierarchy.levels[level].mesh.vertexCount();
    const std::string indices = spiralSection(level, "indices");
    if (spirals.vertexCount != levelVertices) {
      fail(source, indices,
           "spirals for " + std::to_string(spirals.vertexCount) + " vertices, the level has " +
               std::to_string(levelVertices));
    }
    if (spirals.length < 1)
      fail(source, indices, "spiral length " + std::to_string(spirals.length) + ", expected >= 1");
    if (spirals.indices.size() != levelVertices * static_cast<size_t>(spirals.length)) {
      fail(source, indices,
           std::to_string(spirals.indices.size()) + " indices, expected " + std::to_string(levelVertices) +
               " x " + std::to_string(spirals.length));
    }
    // The value V is the dummy zero vertex that pads short spirals.
    checkIndexRange(source, indices, spirals.indices.data(), spirals.indices.size(),
                    static_cast<int64_t>(levelVertices) + 1, "index");
    checkIndexRange(source, spiralSection(level, "references"), spirals.references.data(),
                    spirals.references.size(), static_cast<int64_t>(levelVertices), "reference");
    if (spirals.paddedCount > levelVertices || spirals.truncatedCount > levelVertices) {
      fail(source, spiralSection(level, "padded_count"), "more padded or truncated spirals than vertices");
    }
  }
}

void encodeSpirals(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  for (size_t level = 0; level < checkpoint.spirals.size(); ++level) {
    const SpiralSet& spirals = checkpoint.spirals[level];
    writer.addInt32s(spiralSection(level, "indices"),
                     {spirals.vertexCount, static_cast<uint64_t>(spirals.length)}, spirals.indices);
    writer.addInt32s(spiralSection(level, "references"), {spirals.references.size()}, spirals.references);
    addDouble(writer, spiralSection(level, "natural_length_mean"), spirals.meanNaturalLength);
    addDouble(writer, spiralSection(level, "natural_length_std"), spirals.stdNaturalLength);
    addInt64(writer, spiralSection(level, "padded_count"), static_cast<int64_t>(spirals.paddedCount));
    addInt64(writer, spiralSection(level, "truncated_count"), static_cast<int64_t>(spirals.truncatedCount));
  }
}

void decodeSpirals(const ArchiveReader& archive, Checkpoint& checkpoint) {
  for (const HierarchyLevel& level : checkpoint.hierarchy.levels) {
    const size_t index = checkpoint.spirals.size();
    SpiralSet spirals;
    const std::string indices = spiralSection(index, "indices");
    spirals.vertexCount = level.mesh.vertexCount();
    spirals.indices = archive.int32s(indices, Shape{spirals.vertexCount, kAnyExtent});
    const uint64_t length = archive.shape(indices)[1];
    if (length > static_cast<uint64_t>(INT_MAX))
      fail(archive.sourceName(), indices, "spiral length " + std::to_string(length) + " is too large");
    spirals.length = static_cast<int>(length);
    spirals.references = archive.int32s(spiralSection(index, "references"), Shape{kAnyExtent});
    spirals.meanNaturalLength = readDouble(archive, spiralSection(index, "natural_length_mean"));
    spirals.stdNaturalLength = readDouble(archive, spiralSection(index, "natural_length_std"));
    spirals.paddedCount = readCount(archive, spiralSection(index, "padded_count"));
    spirals.truncatedCount = readCount(archive, spiralSection(index, "truncated_count"));
    checkpoint.spirals.push_back(std::move(spirals));
  }
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The per-vertex normalisation

void validateNormalisation(const Checkpoint& checkpoint, const std::string& source) {
  const Normalisation& normalisation = checkpoint.normalisation;
  const size_t values = checkpoint.templateMesh.vertexCount() * 3;
  if (normalisation.mean.size() != values) {
    fail(source, kNormalisationMean,
         std::to_string(normalisation.mean.size()) + " values, expected " + std::to_string(values));
  }
  if (normalisation.std.size() != values) {
    fail(source, kNormalisationStd,
         std::to_string(normalisation.std.size()) + " values, expected " + std::to_string(values));
  }
  for (size_t i = 0; i < values; ++i) {
    if (!std::isfinite(normalisation.mean[i]))
      fail(source, kNormalisationMean, "value " + std::to_string(i) + " is not finite");
    if (!(normalisation.std[i] > 0) || !std::isfinite(normalisation.std[i])) {
      fail(source, kNormalisationStd,
           "value " + std::to_string(i) + " is " + std::to_string(normalisation.std[i]) +
               ", expected a finite value > 0");
    }
  }
}

void encodeNormalisation(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  const size_t vertexCount = checkpoint.templateMesh.vertexCount();
  writer.addFloats(kNormalisationMean, {vertexCount, 3}, checkpoint.normalisation.mean);
  writer.addFloats(kNormalisationStd, {vertexCount, 3}, checkpoint.normalisation.std);
}

void decodeNormalisation(const ArchiveReader& archive, Checkpoint& checkpoint) {
  const uint64_t vertexCount = checkpoint.templateMesh.vertexCount();
  checkpoint.normalisation.mean = archive.floats(kNormalisationMean, Shape{vertexCount, 3});
  checkpoint.normalisation.std = archive.floats(kNormalisationStd, Shape{vertexCount, 3});
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The autoencoder: network, latent statistics, mixture, latent GAN, semantic directions

void validateAutoencoder(const Checkpoint& checkpoint, const std::string& source) {
  // A model file is a network: an autoencoder, a generator or both.
  if (!checkpoint.autoencoder && !checkpoint.generator) {
    throw std::runtime_error(source +
                             ": holds neither an autoencoder (section 'autoencoder/architecture') nor a "
                             "generator (section 'generator/architecture')");
  }
  if (!checkpoint.autoencoder) return;
  const AutoencoderPart& part = *checkpoint.autoencoder;
  checkArchitecture(source, kAutoencoder, part.architecture, checkpoint.hierarchy.levels.size());
  checkWeights(source, kAutoencoder, part.weights);
  const int64_t latent = part.architecture.latentSize;
  checkFloatTensor(source, partSection(kAutoencoder, "latent/mean"), part.latentStatistics.mean, {latent});
  checkFloatTensor(source, partSection(kAutoencoder, "latent/covariance"), part.latentStatistics.covariance,
                   {latent, latent});
  checkSemanticDirections(source, part.semanticDirections, latent);
  if (part.latentMixture) {
    const std::string problem = mixtureProblem(*part.latentMixture, latent);
    if (!problem.empty()) fail(source, partSection(kAutoencoder, "latent/mixture"), problem);
  }
  if (part.latentGan) {
    const std::string problem = latentGanProblem(*part.latentGan, latent);
    if (!problem.empty()) fail(source, partSection(kAutoencoder, "latent/gan"), problem);
  }
}

void encodeSemanticDirections(const std::vector<SemanticDirection>& semanticDirections, int64_t latentSize,
                              ArchiveWriter& writer) {
  std::vector<std::string> names;
  std::vector<float> directions, statistics, readouts;
  for (const SemanticDirection& direction : semanticDirections) {
    names.push_back(direction.name);
    directions.insert(directions.end(), direction.direction.begin(), direction.direction.end());
    statistics.insert(statistics.end(), {direction.mean, direction.low, direction.high, direction.r2});
    readouts.insert(readouts.end(), direction.readout.begin(), direction.readout.end());
    readouts.push_back(direction.readoutIntercept);
  }
  const size_t count = semanticDirections.size();
  const auto latent = static_cast<uint64_t>(latentSize);
  writer.addText(kSemanticNames, joinedStrings(names));
  writer.addFloats(kSemanticDirections, {count, latent}, directions);
  writer.addFloats(kSemanticStatistics, {count, 4}, statistics);
  writer.addFloats(kSemanticReadout, {count, latent + 1}, readouts);
}

void encodeAutoencoder(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  if (!checkpoint.autoencoder) return;
  const AutoencoderPart& part = *checkpoint.autoencoder;
  addNetwork(writer, kAutoencoder, part.architecture, part.weights, part.training);
  writer.addTensor(partSection(kAutoencoder, "latent/mean"), part.latentStatistics.mean);
  writer.addTensor(partSection(kAutoencoder, "latent/covariance"), part.latentStatistics.covariance);
  if (part.latentMixture) {
    writer.addTensor(partSection(kAutoencoder, "latent/mixture/weights"), part.latentMixture->weights);
    writer.addTensor(partSection(kAutoencoder, "latent/mixture/means"), part.latentMixture->means);
    writer.addTensor(partSection(kAutoencoder, "latent/mixture/covariances"), part.latentMixture->covariances);
  }
  if (part.latentGan) {
    const LatentGan& gan = *part.latentGan;
    writer.addTensor(partSection(kAutoencoder, "latent/gan/code_mean"), gan.codeMean);
    writer.addTensor(partSection(kAutoencoder, "latent/gan/code_scale"), gan.codeScale);
    for (size_t layer = 0; layer < gan.weights.size(); ++layer) {
      writer.addTensor(latentGanLayerSection(layer, "weight"), gan.weights[layer]);
      writer.addTensor(latentGanLayerSection(layer, "bias"), gan.biases[layer]);
    }
  }
  if (!part.semanticDirections.empty()) {
    encodeSemanticDirections(part.semanticDirections, part.architecture.latentSize, writer);
  }
}

// Optional: files written before semantic directions existed, or from data without attributes, have none.
void decodeSemanticDirections(const ArchiveReader& archive, AutoencoderPart& part) {
  if (!archive.has(kSemanticNames)) return;
  const std::vector<std::string> names = readStrings(archive, kSemanticNames);
  if (names.empty()) fail(archive.sourceName(), kSemanticNames, "no names (the section is written only for some)");
  const size_t count = names.size();
  const std::vector<float> directions = archive.floats(kSemanticDirections, Shape{count, kAnyExtent});
  const std::vector<float> statistics = archive.floats(kSemanticStatistics, Shape{count, 4});
  const size_t width = static_cast<size_t>(archive.shape(kSemanticDirections)[1]);
  for (size_t k = 0; k < count; ++k) {
    SemanticDirection direction;
    direction.name = names[k];
    const auto begin = directions.begin() + static_cast<std::ptrdiff_t>(k * width);
    direction.direction.assign(begin, begin + static_cast<std::ptrdiff_t>(width));
    direction.mean = statistics[4 * k];
    direction.low = statistics[4 * k + 1];
    direction.high = statistics[4 * k + 2];
    direction.r2 = statistics[4 * k + 3];
    part.semanticDirections.push_back(std::move(direction));
  }
  // Optional too: files written before readouts were stored read one unit per step along the direction.
  if (archive.has(kSemanticReadout)) {
    // Sized by the latent code, as the validation after decoding expects of every direction.
    const auto latent = static_cast<size_t>(std::max(0, part.architecture.latentSize));
    const std::vector<float> readouts = archive.floats(kSemanticReadout, Shape{count, latent + 1});
    for (size_t k = 0; k < count; ++k) {
      const auto begin = readouts.begin() + static_cast<std::ptrdiff_t>(k * (latent + 1));
      part.semanticDirections[k].readout.assign(begin, begin + static_cast<std::ptrdiff_t>(latent));
      part.semanticDirections[k].readoutIntercept = readouts[k * (latent + 1) + latent];
    }
    return;
  }
  // Directions of another size than the mean code are left without one; validation names the problem.
  const torch::Tensor meanCode = part.latentStatistics.mean.to(torch::kFloat32).contiguous().view(-1);
  if (meanCode.numel() == static_cast<int64_t>(width)) {
    const std::vector<float> mean(meanCode.data_ptr<float>(), meanCode.data_ptr<float>() + width);
    for (SemanticDirection& direction : part.semanticDirections) deriveReadout(direction, mean);
  }
}

void decodeAutoencoder(const ArchiveReader& archive, Checkpoint& checkpoint) {
  if (!archive.has(partSection(kAutoencoder, "architecture"))) return;
  AutoencoderPart part;
  readNetwork(archive, kAutoencoder, part);
  part.latentStatistics.mean = archive.tensor(partSection(kAutoencoder, "latent/mean"));
  part.latentStatistics.covariance = archive.tensor(partSection(kAutoencoder, "latent/covariance"));
  // Optional: files written before latent mixtures existed have none.
  if (archive.has(partSection(kAutoencoder, "latent/mixture/weights"))) {
    LatentMixture mixture;
    mixture.weights = archive.tensor(partSection(kAutoencoder, "latent/mixture/weights"));
    mixture.means = archive.tensor(partSection(kAutoencoder, "latent/mixture/means"));
    mixture.covariances = archive.tensor(partSection(kAutoencoder, "latent/mixture/covariances"));
    part.latentMixture = std::move(mixture);
  }
  // Optional: files written before latent GANs existed, or trained with --latent-gan-steps 0, have none.
  if (archive.has(partSection(kAutoencoder, "latent/gan/code_mean"))) {
    LatentGan gan;
    gan.codeMean = archive.tensor(partSection(kAutoencoder, "latent/gan/code_mean"));
    gan.codeScale = archive.tensor(partSection(kAutoencoder, "latent/gan/code_scale"));
    for (size_t layer = 0; archive.has(latentGanLayerSection(layer, "weight")); ++layer) {
      gan.weights.push_back(archive.tensor(latentGanLayerSection(layer, "weight")));
      gan.biases.push_back(archive.tensor(latentGanLayerSection(layer, "bias")));
    }
    part.latentGan = std::move(gan);
  }
  decodeSemanticDirections(archive, part);
  checkpoint.autoencoder = std::move(part);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The generator: network and prior

void validateGenerator(const Checkpoint& checkpoint, const std::string& source) {
  if (!checkpoint.generator) return;
  const GeneratorPart& part = *checkpoint.generator;
  checkArchitecture(source, kGenerator, part.architecture, checkpoint.hierarchy.levels.size());
  checkWeights(source, kGenerator, part.weights);
  const int64_t latent = part.architecture.latentSize;
  if (part.prior.kind.empty()) fail(source, partSection(kGenerator, "prior/kind"), "empty prior kind");
  checkFloatTensor(source, partSection(kGenerator, "prior/mean"), part.prior.mean, {latent});
  const std::string scaleSection = partSection(kGenerator, "prior/scale");
  checkFloatTensor(source, scaleSection, part.prior.scale, {latent});
  const torch::Tensor scale = part.prior.scale.detach().to(torch::kCPU);
  if (!(scale > 0).all().item<bool>() || !torch::isfinite(scale).all().item<bool>()) {
    fail(source, scaleSection, "every scale must be finite and > 0");
  }
}

void encodeGenerator(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  if (!checkpoint.generator) return;
  const GeneratorPart& part = *checkpoint.generator;
  addNetwork(writer, kGenerator, part.architecture, part.weights, part.training);
  writer.addText(partSection(kGenerator, "prior/kind"), part.prior.kind);
  writer.addTensor(partSection(kGenerator, "prior/mean"), part.prior.mean);
  writer.addTensor(partSection(kGenerator, "prior/scale"), part.prior.scale);
}

void decodeGenerator(const ArchiveReader& archive, Checkpoint& checkpoint) {
  if (!archive.has(partSection(kGenerator, "architecture"))) return;
  GeneratorPart part;
  readNetwork(archive, kGenerator, part);
  part.prior.kind = archive.text(partSection(kGenerator, "prior/kind"));
  part.prior.mean = archive.tensor(partSection(kGenerator, "prior/mean"));
  part.prior.scale = archive.tensor(partSection(kGenerator, "prior/scale"));
  checkpoint.generator = std::move(part);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The PCA baseline

void validatePca(const Checkpoint& checkpoint, const std::string& source) {
  if (!checkpoint.pca) return;
  const PcaModel& pca = *checkpoint.pca;
  const auto dimension = static_cast<int64_t>(checkpoint.templateMesh.vertexCount() * 3);
  checkFloatTensor(source, kPcaMean, pca.mean, {dimension});
  if (!pca.components.defined() || pca.components.dim() != 2 || pca.components.size(0) < 1) {
    fail(source, kPcaComponents,
         "expected shape (d, " + std::to_string(dimension) + ") with d >= 1, found " +
             (pca.components.defined() ? sizesText(pca.components) : "nothing"));
  }
  const int64_t componentCount = pca.components.size(0);
  checkFloatTensor(source, kPcaComponents, pca.components, {componentCount, dimension});
  checkFloatTensor(source, kPcaVariances, pca.variances, {componentCount});
}

void encodePca(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  if (!checkpoint.pca) return;
  writer.addTensor(kPcaMean, checkpoint.pca->mean);
  writer.addTensor(kPcaComponents, checkpoint.pca->components);
  writer.addTensor(kPcaVariances, checkpoint.pca->variances);
  writer.addDoubles(kPcaTotalVariance, {1}, {checkpoint.pca->totalVariance});
}

void decodePca(const ArchiveReader& archive, Checkpoint& checkpoint) {
  if (!archive.has(kPcaMean)) return;
  PcaModel pca;
  pca.mean = archive.tensor(kPcaMean);
  pca.components = archive.tensor(kPcaComponents);
  pca.variances = archive.tensor(kPcaVariances);
  pca.totalVariance = archive.doubles(kPcaTotalVariance, Shape{1}).at(0);
  checkpoint.pca = std::move(pca);
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Metadata

void validateMetadata(const Checkpoint& checkpoint, const std::string& source) {
  std::unordered_set<std::string> keys;
  for (const auto& entry : checkpoint.metadata) {
    const std::string section = kMetadataPrefix + entry.first;
    if (entry.first.empty()) fail(source, section, "empty metadata key");
    if (section.size() > kArchiveMaxNameLength || !isValidUtf8(entry.first)) {
      fail(source, section,
           "metadata keys must be valid UTF-8 of at most " +
               std::to_string(kArchiveMaxNameLength - std::strlen(kMetadataPrefix)) + " bytes");
    }
    if (!keys.insert(entry.first).second) fail(source, section, "duplicate metadata key");
  }
}

void encodeMetadata(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  for (const auto& [key, value] : checkpoint.metadata) writer.addText(kMetadataPrefix + key, value);
}

void decodeMetadata(const ArchiveReader& archive, Checkpoint& checkpoint) {
  const size_t metadataPrefixLength = std::strlen(kMetadataPrefix);
  for (const std::string& name : archive.sectionNames()) {
    if (name.compare(0, metadataPrefixLength, kMetadataPrefix) == 0) {
      checkpoint.metadata.emplace_back(name.substr(metadataPrefixLength), archive.text(name));
    }
  }
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The sample meshes (labels, attributes)

void validateSamples(const Checkpoint& checkpoint, const std::string& source) {
  const MeshSet& samples = checkpoint.sampleMeshes;
  const std::vector<std::string>& attributeNames = checkpoint.sampleAttributeNames;
  const size_t vertexCount = checkpoint.templateMesh.vertexCount();
  if (samples.positions.size() != samples.count * vertexCount * 3) {
    fail(source, kSamplePositions,
         std::to_string(samples.positions.size()) + " coordinates for " + std::to_string(samples.count) +
             " meshes of " + std::to_string(vertexCount) + " vertices");
  }
  if (samples.labels.size() != samples.count) {
    fail(source, kSampleLabels,
         std::to_string(samples.labels.size()) + " labels for " + std::to_string(samples.count) + " meshes");
  }
  checkStringList(source, kSampleLabels, samples.labels);
  checkStringList(source, kSampleAttributeNames, attributeNames);
  if (samples.count == 0 && !attributeNames.empty())
    fail(source, kSampleAttributeNames, "attribute names without meshes");
  if (samples.attributes.size() != samples.count * attributeNames.size()) {
    fail(source, kSampleAttributes,
         std::to_string(samples.attributes.size()) + " values for " + std::to_string(samples.count) +
             " meshes and " + std::to_string(attributeNames.size()) + " attribute names");
  }
}

void encodeSamples(const Checkpoint& checkpoint, ArchiveWriter& writer) {
  const MeshSet& samples = checkpoint.sampleMeshes;
  if (samples.count == 0) return;
  writer.addFloats(kSamplePositions, {samples.count, checkpoint.templateMesh.vertexCount(), 3}, samples.positions);
  writer.addText(kSampleLabels, joinedStrings(samples.labels));
  if (!checkpoint.sampleAttributeNames.empty()) {
    writer.addFloats(kSampleAttributes, {samples.count, checkpoint.sampleAttributeNames.size()}, samples.attributes);
    writer.addText(kSampleAttributeNames, joinedStrings(checkpoint.sampleAttributeNames));
  }
}

void decodeSamples(const ArchiveReader& archive, Checkpoint& checkpoint) {
  if (!archive.has(kSamplePositions)) return;
  MeshSet& samples = checkpoint.sampleMeshes;
  const uint64_t vertexCount = checkpoint.templateMesh.vertexCount();
  samples.positions = archive.floats(kSamplePositions, Shape{kAnyExtent, vertexCount, 3});
  samples.count = static_cast<size_t>(archive.shape(kSamplePositions)[0]);
  if (samples.count == 0)
    fail(archive.sourceName(), kSamplePositions, "no meshes (the section is written only for some)");
  samples.labels = readStrings(archive, kSampleLabels);
  if (archive.has(kSampleAttributeNames)) {
    checkpoint.sampleAttributeNames = readStrings(archive, kSampleAttributeNames);
    if (checkpoint.sampleAttributeNames.empty())
      fail(archive.sourceName(), kSampleAttributeNames, "no attribute names");
    samples.attributes =
        archive.floats(kSampleAttributes, Shape{samples.count, checkpoint.sampleAttributeNames.size()});
  }
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] The table of section groups

// One row per group of sections, in file order; each later row may rely on the earlier ones (the levels
// on the template, the spirals on the levels). Adding a field to the format is an edit of one group.
struct SectionGroup {
  void (*validate)(const Checkpoint&, const std::string& source);
  void (*encode)(const Checkpoint&, ArchiveWriter&);
  void (*decode)(const ArchiveReader&, Checkpoint&);
};

constexpr SectionGroup kSectionGroups[] = {
    {validateTemplate, encodeTemplate, decodeTemplate},
    {validateHierarchy, encodeHierarchy, decodeHierarchy},
    {validateSpirals, encodeSpirals, decodeSpirals},
    {validateNormalisation, encodeNormalisation, decodeNormalisation},
    {validateAutoencoder, encodeAutoencoder, decodeAutoencoder},
    {validateGenerator, encodeGenerator, decodeGenerator},
    {validatePca, encodePca, decodePca},
    {validateMetadata, encodeMetadata, decodeMetadata},
    {validateSamples, encodeSamples, decodeSamples},
};

}  // namespace

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Public functions

void validateCheckpoint(const Checkpoint& checkpoint, const std::string& source) {
  for (const SectionGroup& group : kSectionGroups) group.validate(checkpoint, source);
}

ArchiveWriter encodeCheckpoint(const Checkpoint& checkpoint, const std::string& sourceName) {
  validateCheckpoint(checkpoint, sourceName);
  ArchiveWriter writer;
  for (const SectionGroup& group : kSectionGroups) group.encode(checkpoint, writer);
  return writer;
}

void saveCheckpoint(const std::filesystem::path& path, const Checkpoint& checkpoint) {
  encodeCheckpoint(checkpoint, path.string()).save(path);
}

Checkpoint decodeCheckpoint(const ArchiveReader& archive) {
  Checkpoint checkpoint;
  for (const SectionGroup& group : kSectionGroups) group.decode(archive, checkpoint);
  validateCheckpoint(checkpoint, archive.sourceName());
  return checkpoint;
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Metadata helpers

void setMetadata(std::vector<std::pair<std::string, std::string>>& metadata, const std::string& key,
                 const std::string& value) {
  for (auto& entry : metadata) {
    if (entry.first == key) {
      entry.second = value;
      return;
    }
  }
  metadata.emplace_back(key, value);
}

std::string metadataValue(const std::vector<std::pair<std::string, std::string>>& metadata,
                          const std::string& key) {
  for (const auto& [name, value] : metadata) {
    if (name == key) return value;
  }
  return {};
}

std::string metadataNumber(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6f", value);
  return text;
}

Checkpoint loadCheckpoint(const std::filesystem::path& path) {
  return decodeCheckpoint(ArchiveReader::open(path));
}

}  // namespace n3dmm
