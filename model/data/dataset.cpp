#include "model/data/dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "model/core/atomic_file.h"
#include "model/core/random.h"
#include "model/data/npy.h"
#include "model/geometry/mesh_io.h"

namespace n3dmm {
namespace fs = std::filesystem;
namespace {

const char* const kMeshExtensions[] = {".obj", ".ply", ".off"};

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool isMeshFile(const fs::path& path) {
  const std::string extension = lowercase(path.extension().string());
  return std::find(std::begin(kMeshExtensions), std::end(kMeshExtensions), extension) !=
         std::end(kMeshExtensions);
}

bool isFile(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

bool isDirectory(const fs::path& path) {
  std::error_code error;
  return fs::is_directory(path, error);
}

std::string shapeText(const std::vector<size_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) text += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

std::string triangleText(const Triangle& triangle) {
  return "(" + std::to_string(triangle[0]) + ", " + std::to_string(triangle[1]) + ", " +
         std::to_string(triangle[2]) + ")";
}

// directory/template.obj, .ply or .off (in that order of preference), or an empty path.
fs::path findTemplate(const fs::path& directory) {
  for (const char* extension : kMeshExtensions) {
    fs::path candidate = directory / (std::string("template") + extension);
    if (isFile(candidate)) return candidate;
  }
  return {};
}

// Reads a (N, V, 3) positions array into a split labelled "<splitName>/i".
MeshSet readPositionsNpy(const fs::path& path, size_t vertexCount, const std::string& splitName,
                         const NpyReadProgress& progress = {}) {
  NpyArray array = readNpy(path, progress);
  const std::vector<size_t>& shape = array.shape;
  if (shape.size() != 3 || shape[1] != vertexCount || shape[2] != 3) {
    std::string message = path.string() + ": expected shape (N, " + std::to_string(vertexCount) +
                          ", 3), got " + shapeText(shape);
    if (shape.size() == 3 && shape[2] != 3) message += " (the last dimension must be x, y, z)";
    if (shape.size() == 3 && shape[1] != vertexCount) {
      message += " (the template has " + std::to_string(vertexCount) + " vertices)";
    }
    throw std::runtime_error(message);
  }
  if (shape[0] == 0) {
    throw std::runtime_error(path.string() + ": the " + splitName + " split is empty (shape " +
                             shapeText(shape) + ")");
  }
  MeshSet set;
  set.count = shape[0];
  set.positions = std::move(array.values);
  for (size_t i = 0; i < set.positions.size(); ++i) {
    if (!std::isfinite(set.positions[i])) {
      const size_t mesh = i / (vertexCount * 3), vertex = i / 3 % vertexCount;
      throw std::runtime_error(path.string() + ": mesh " + std::to_string(mesh) + ", vertex " +
                               std::to_string(vertex) + " has a non-finite coordinate (" +
                               std::to_string(set.positions[i]) + ")");
    }
  }
  set.labels.reserve(set.count);
  for (size_t i = 0; i < set.count; ++i) set.labels.push_back(splitName + "/" + std::to_string(i));
  return set;
}

void readAttributesNpy(const fs::path& path, size_t attributeCount, MeshSet& set) {
  NpyArray array = readNpy(path);
  if (array.shape.size() != 2 || array.shape[0] != set.count || array.shape[1] != attributeCount) {
    throw std::runtime_error(path.string() + ": expected shape (" + std::to_string(set.count) + ", " +
                             std::to_string(attributeCount) + ") (one row per mesh, one column per name in " +
                             "attributes.txt), got " + shapeText(array.shape));
  }
  for (size_t i = 0; i < array.values.size(); ++i) {
    if (!std::isfinite(array.values[i])) {
      throw std::runtime_error(path.string() + ": mesh " + std::to_string(i / attributeCount) +
                               ", attribute " + std::to_string(i % attributeCount) + " is not finite");
    }
  }
  set.attributes = std::move(array.values);
}

std::vector<std::string> readAttributeNames(const fs::path& path) {
  std::istringstream stream(readFileBytes(path));
  std::vector<std::string> names;
  std::string line;
  while (std::getline(stream, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    names.push_back(line);
  }
  while (!names.empty() && names.back().empty()) names.pop_back();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) {
      throw std::runtime_error(path.string() + ": line " + std::to_string(i + 1) + " is empty");
    }
  }
  if (names.empty()) throw std::runtime_error(path.string() + ": no attribute names");
  return names;
}

// Layout (a) and (c): the template and two (N, V, 3) arrays, attributes when all three files exist.
Dataset loadNpyDataset(const fs::path& templatePath, const fs::path& trainNpy, const fs::path& testNpy,
                       const fs::path& attributeDirectory, const DatasetProgress& progress) {
  Dataset dataset;
  dataset.templateMesh = readMesh(templatePath);
  const size_t vertexCount = dataset.vertexCount();
  if (vertexCount == 0) throw std::runtime_error(templatePath.string() + ": the template has no vertices");
  // The two position arrays are nearly all of the bytes: the share done is theirs.
  std::error_code error;
  const double trainBytes = static_cast<double>(fs::file_size(trainNpy, error));
  const double testBytes = error ? 0.0 : static_cast<double>(fs::file_size(testNpy, error));
  const double totalBytes = std::max(1.0, trainBytes + testBytes);
  const auto reporter = [&](const fs::path& file, double before) -> NpyReadProgress {
    if (!progress) return {};
    return [&progress, file, before, totalBytes](uint64_t done, uint64_t) {
      progress(std::min(1.0, (before + static_cast<double>(done)) / totalBytes), file.filename().string());
    };
  };
  dataset.train = readPositionsNpy(trainNpy, vertexCount, "train", reporter(trainNpy, 0.0));
  dataset.test = readPositionsNpy(testNpy, vertexCount, "test", reporter(testNpy, trainBytes));
  if (progress) progress(1.0, testNpy.filename().string());  // the headers' bytes are not counted as read

  if (!attributeDirectory.empty()) {
    const fs::path names = attributeDirectory / "attributes.txt";
    const fs::path trainAttributes = attributeDirectory / "train_attributes.npy";
    const fs::path testAttributes = attributeDirectory / "test_attributes.npy";
    const bool any = isFile(names) || isFile(trainAttributes) || isFile(testAttributes);
    if (any) {
      for (const fs::path& required : {names, trainAttributes, testAttributes}) {
        if (!isFile(required)) {
          throw std::runtime_error(required.string() + ": missing; attributes need attributes.txt, " +
                                   "train_attributes.npy and test_attributes.npy together");
        }
      }
      dataset.attributeNames = readAttributeNames(names);
      readAttributesNpy(trainAttributes, dataset.attributeNames.size(), dataset.train);
      readAttributesNpy(testAttributes, dataset.attributeNames.size(), dataset.test);
    }
  }
  return dataset;
}

// Checks a mesh of a folder tree against the template and appends its positions to the split.
void appendTreeMesh(const fs::path& path, const std::string& label, const Mesh& templateMesh, MeshSet& set) {
  Mesh mesh = readMesh(path);
  if (mesh.vertexCount() != templateMesh.vertexCount()) {
    throw std::runtime_error(path.string() + ": expected " + std::to_string(templateMesh.vertexCount()) +
                             " vertices (the template's), got " + std::to_string(mesh.vertexCount()));
  }
  if (mesh.triangleCount() != templateMesh.triangleCount()) {
    throw std::runtime_error(path.string() + ": expected " + std::to_string(templateMesh.triangleCount()) +
                             " triangles (the template's), got " + std::to_string(mesh.triangleCount()));
  }
  for (size_t f = 0; f < mesh.triangleCount(); ++f) {
    if (mesh.triangles[f] != templateMesh.triangles[f]) {
      throw std::runtime_error(path.string() + ": face " + std::to_string(f) + " is " +
                               triangleText(mesh.triangles[f]) + ", the template's face " +
                               std::to_string(f) + " is " + triangleText(templateMesh.triangles[f]) +
                               " (every mesh must share the template's topology)");
    }
  }
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!std::isfinite(mesh.positions[i])) {
      throw std::runtime_error(path.string() + ": vertex " + std::to_string(i / 3) +
                               " has a non-finite coordinate");
    }
  }
  set.positions.insert(set.positions.end(), mesh.positions.begin(), mesh.positions.end());
  set.labels.push_back(label);
  ++set.count;
}

struct TreeEntry {
  std::string relative;  // generic form, the sort key
  fs::path path;
};

std::vector<TreeEntry> listMeshes(const fs::path& directory, const fs::path& templatePath) {
  std::vector<TreeEntry> entries;
  std::error_code error;
  fs::recursive_directory_iterator it(directory, fs::directory_options::skip_permission_denied, error);
  if (error) throw std::runtime_error(directory.string() + ": cannot list: " + error.message());
  for (const fs::recursive_directory_iterator end; it != end; it.increment(error)) {
    if (error) throw std::runtime_error(directory.string() + ": cannot list: " + error.message());
    // A broken symlink or unreadable entry is skipped, not fatal: it cannot be a mesh we could read.
    std::error_code entryError;
    if (!it->is_regular_file(entryError) || !isMeshFile(it->path())) continue;
    if (!templatePath.empty() && it->path() == templatePath) continue;
    entries.push_back({it->path().lexically_relative(directory).generic_string(), it->path()});
  }
  if (error) throw std::runtime_error(directory.string() + ": cannot list: " + error.message());
  std::sort(entries.begin(), entries.end(),
            [](const TreeEntry& a, const TreeEntry& b) { return a.relative < b.relative; });
  return entries;
}

std::string labelOf(const std::string& relative) {
  const size_t dot = relative.find_last_of('.');
  return relative.substr(0, dot);
}

// Layout (b): meshes below the directory, split by train/ and test/ or by testEvery.
Dataset loadMeshTree(const fs::path& directory, const std::vector<TreeEntry>& entries,
                     const fs::path& templatePath, int testEvery, const DatasetProgress& progress) {
  Dataset dataset;
  const fs::path templateFile = templatePath.empty() ? entries.front().path : templatePath;
  dataset.templateMesh = readMesh(templateFile);
  if (dataset.vertexCount() == 0) {
    throw std::runtime_error(templateFile.string() + ": the template has no vertices");
  }

  const bool splitFolders = isDirectory(directory / "train") && isDirectory(directory / "test");
  if (!splitFolders && testEvery < 2) {
    throw std::runtime_error(directory.string() +
                             ": testEvery must be at least 2 (every testEvery-th mesh is a " +
                             "test mesh), got " + std::to_string(testEvery));
  }
  size_t ignored = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const TreeEntry& entry = entries[i];
    MeshSet* set = nullptr;
    if (splitFolders) {
      if (entry.relative.rfind("train/", 0) == 0) set = &dataset.train;
      if (entry.relative.rfind("test/", 0) == 0) set = &dataset.test;
    } else {
      set = (i + 1) % static_cast<size_t>(testEvery) == 0 ? &dataset.test : &dataset.train;
    }
    if (set == nullptr) {
      ++ignored;
      continue;
    }
    appendTreeMesh(entry.path, labelOf(entry.relative), dataset.templateMesh, *set);
    if (progress) progress(static_cast<double>(i + 1) / static_cast<double>(entries.size()), entry.relative);
  }
  const std::string rule = splitFolders ? "meshes under train/ and test/"
                                        : std::to_string(entries.size()) +
                                              (entries.size() == 1 ? " mesh" : " meshes") +
                                              " split with testEvery = " + std::to_string(testEvery);
  if (dataset.train.count == 0) {
    throw std::runtime_error(directory.string() + ": the train split is empty (" + rule + ")");
  }
  if (dataset.test.count == 0) {
    throw std::runtime_error(directory.string() + ": the test split is empty (" + rule + ")");
  }
  dataset.description = "mesh folder " + directory.string() + " (template " +
                        templateFile.filename().string() + ", " + rule +
                        (ignored > 0 ? ", " + std::to_string(ignored) + " others ignored" : "") + ")";
  return dataset;
}

// Labels are not checked: the Neural3DMM layout does not store them.
void checkSetSize(const MeshSet& set, size_t vertexCount, size_t attributeCount, const char* name) {
  if (set.positions.size() != set.count * vertexCount * 3 ||
      set.attributes.size() != set.count * attributeCount) {
    throw std::runtime_error(std::string("writeNeural3dmmDataset: ") + name + " has " +
                             std::to_string(set.count) + " meshes but " +
                             std::to_string(set.positions.size()) + " coordinates and " +
                             std::to_string(set.attributes.size()) + " attribute values (expected " +
                             std::to_string(set.count * vertexCount * 3) + " and " +
                             std::to_string(set.count * attributeCount) + ")");
  }
}

std::string countsText(const Dataset& dataset) {
  return " (train " + std::to_string(dataset.train.count) + ", test " + std::to_string(dataset.test.count) +
         ", " + std::to_string(dataset.vertexCount()) + " vertices)";
}

}  // namespace

Dataset loadDataset(const DatasetSource& source, const DatasetProgress& progress) {
  const bool explicitFiles =
      !source.trainNpy.empty() || !source.testNpy.empty() || !source.templatePath.empty();
  if (explicitFiles) {
    if (!source.directory.empty()) {
      throw std::runtime_error(
          "dataset source: give either a directory or the train, test and template files, " +
          std::string("not both (directory '") + source.directory.string() + "')");
    }
    if (source.trainNpy.empty() || source.testNpy.empty() || source.templatePath.empty()) {
      throw std::runtime_error(
          "dataset source: explicit files need all of train .npy, test .npy and template mesh");
    }
    Dataset dataset = loadNpyDataset(source.templatePath, source.trainNpy, source.testNpy, {}, progress);
    dataset.description = "npy files " + source.trainNpy.string() + ", " + source.testNpy.string() +
                          " (template " + source.templatePath.string() + ")" + countsText(dataset);
    return dataset;
  }

  const fs::path& directory = source.directory;
  if (directory.empty()) throw std::runtime_error("dataset source: no directory and no files given");
  if (!isDirectory(directory)) {
    std::error_code error;
    throw std::runtime_error(directory.string() + ": " +
                             (fs::exists(directory, error) ? "not a directory" : "no such directory"));
  }
  const fs::path templatePath = findTemplate(directory);
  const fs::path trainNpy = directory / "train.npy", testNpy = directory / "test.npy";
  const bool haveTrain = isFile(trainNpy), haveTest = isFile(testNpy);
  if (haveTrain || haveTest) {
    if (!haveTrain || !haveTest) {
      throw std::runtime_error((haveTrain ? testNpy : trainNpy).string() +
                               ": missing (the Neural3DMM layout needs train.npy and test.npy)");
    }
    if (templatePath.empty()) {
      throw std::runtime_error(directory.string() +
                               ": the Neural3DMM layout needs template.obj, template.ply " +
                               "or template.off beside train.npy and test.npy");
    }
    Dataset dataset = loadNpyDataset(templatePath, trainNpy, testNpy, directory, progress);
    dataset.description = "Neural3DMM folder " + directory.string() + countsText(dataset);
    return dataset;
  }

  const std::vector<TreeEntry> entries = listMeshes(directory, templatePath);
  if (entries.empty()) {
    throw std::runtime_error(
        directory.string() + ": no dataset found: looked for train.npy, test.npy and " +
        "template.obj/.ply/.off (Neural3DMM layout) and for .obj/.ply/.off meshes in the " +
        "folder tree (COMA layout)");
  }
  return loadMeshTree(directory, entries, templatePath, source.testEvery, progress);
}

void splitValidation(Dataset& dataset, double fraction, uint64_t seed) {
  if (!(fraction >= 0.0 && fraction < 1.0)) {
    throw std::runtime_error("splitValidation: fraction must be in [0, 1), got " + std::to_string(fraction));
  }
  MeshSet& train = dataset.train;
  const size_t count = train.count;
  size_t moved = static_cast<size_t>(std::llround(fraction * static_cast<double>(count)));
  if (fraction > 0.0 && count >= 2) moved = std::max<size_t>(moved, 1);
  moved = count == 0 ? 0 : std::min(moved, count - 1);
  if (moved == 0) return;

  const size_t stride = dataset.vertexCount() * 3, attributeStride = dataset.attributeNames.size();
  const std::vector<const MeshSet*> sets = {&train, &dataset.validation};
  for (const MeshSet* set : sets) {
    if (set->positions.size() != set->count * stride || set->labels.size() != set->count ||
        set->attributes.size() != set->count * attributeStride) {
      throw std::runtime_error("splitValidation: " + std::string(set == &train ? "train" : "validation") +
                               " holds " + std::to_string(set->count) + " meshes but " +
                               std::to_string(set->positions.size()) + " coordinates, " +
                               std::to_string(set->labels.size()) + " labels and " +
                               std::to_string(set->attributes.size()) + " attribute values");
    }
  }
  std::vector<size_t> order(count);
  std::iota(order.begin(), order.end(), size_t{0});
  Random random(seed);
  random.shuffle(order);
  std::vector<bool> toValidation(count, false);
  for (size_t i = 0; i < moved; ++i) toValidation[order[i]] = true;

  MeshSet kept;
  MeshSet& validation = dataset.validation;
  for (size_t i = 0; i < count; ++i) {
    MeshSet& target = toValidation[i] ? validation : kept;
    target.positions.insert(target.positions.end(),
                            train.positions.begin() + static_cast<std::ptrdiff_t>(i * stride),
                            train.positions.begin() + static_cast<std::ptrdiff_t>((i + 1) * stride));
    target.attributes.insert(
        target.attributes.end(), train.attributes.begin() + static_cast<std::ptrdiff_t>(i * attributeStride),
        train.attributes.begin() + static_cast<std::ptrdiff_t>((i + 1) * attributeStride));
    target.labels.push_back(train.labels[i]);
    ++target.count;
  }
  train = std::move(kept);
}

Normalisation Normalisation::fit(const MeshSet& train, size_t vertexCount, float stdFloor) {
  const size_t stride = vertexCount * 3;
  if (train.count == 0) throw std::runtime_error("Normalisation::fit: the training split is empty");
  if (train.positions.size() != train.count * stride) {
    throw std::runtime_error("Normalisation::fit: expected " + std::to_string(train.count * stride) +
                             " coordinates for " + std::to_string(train.count) + " meshes of " +
                             std::to_string(vertexCount) + " vertices, got " +
                             std::to_string(train.positions.size()));
  }
  if (!(stdFloor > 0.0f) || !std::isfinite(stdFloor)) {
    throw std::runtime_error("Normalisation::fit: stdFloor must be positive and finite, got " +
                             std::to_string(stdFloor));
  }
  // Two passes in double: the one-pass sum-of-squares formula loses all precision when the spread is
  // small next to the mean (millimetre faces far from the origin).
  std::vector<double> sum(stride, 0.0), squares(stride, 0.0);
  for (size_t m = 0; m < train.count; ++m) {
    const float* mesh = train.mesh(m, vertexCount);
    for (size_t i = 0; i < stride; ++i) sum[i] += mesh[i];
  }
  const double n = static_cast<double>(train.count);
  for (double& value : sum) value /= n;
  for (size_t m = 0; m < train.count; ++m) {
    const float* mesh = train.mesh(m, vertexCount);
    for (size_t i = 0; i < stride; ++i) {
      const double deviation = mesh[i] - sum[i];
      squares[i] += deviation * deviation;
    }
  }
  Normalisation result;
  result.mean.resize(stride);
  result.std.resize(stride);
  for (size_t i = 0; i < stride; ++i) {
    result.mean[i] = static_cast<float>(sum[i]);
    result.std[i] = std::max(static_cast<float>(std::sqrt(squares[i] / n)), stdFloor);
  }
  return result;
}

void Normalisation::normalise(float* positions, size_t meshCount) const {
  const size_t stride = mean.size();
  for (size_t m = 0; m < meshCount; ++m) {
    float* mesh = positions + m * stride;
    for (size_t i = 0; i < stride; ++i) mesh[i] = (mesh[i] - mean[i]) / std[i];
  }
}

void Normalisation::denormalise(float* positions, size_t meshCount) const {
  const size_t stride = mean.size();
  for (size_t m = 0; m < meshCount; ++m) {
    float* mesh = positions + m * stride;
    for (size_t i = 0; i < stride; ++i) mesh[i] = mesh[i] * std[i] + mean[i];
  }
}

void writeNeural3dmmDataset(const fs::path& directory, const Mesh& templateMesh,
                            const std::vector<std::string>& attributeNames, const MeshSet& train,
                            const MeshSet& test) {
  const size_t vertexCount = templateMesh.vertexCount();
  checkSetSize(train, vertexCount, attributeNames.size(), "train");
  checkSetSize(test, vertexCount, attributeNames.size(), "test");
  for (const std::string& name : attributeNames) {
    if (name.empty() || name.find_first_of("\r\n") != std::string::npos) {
      throw std::runtime_error((directory / "attributes.txt").string() + ": attribute name '" + name +
                               "' is empty or contains a line break");
    }
  }
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) {
    throw std::runtime_error(directory.string() + ": cannot create the directory: " + error.message());
  }

  writeMesh(directory / "template.obj", templateMesh);
  writeNpy(directory / "train.npy", {train.count, vertexCount, 3}, train.positions.data());
  writeNpy(directory / "test.npy", {test.count, vertexCount, 3}, test.positions.data());
  if (attributeNames.empty()) return;
  const size_t attributeCount = attributeNames.size();
  writeNpy(directory / "train_attributes.npy", {train.count, attributeCount}, train.attributes.data());
  writeNpy(directory / "test_attributes.npy", {test.count, attributeCount}, test.attributes.data());
  writeFileAtomically(directory / "attributes.txt", [&](std::ostream& stream) {
    for (const std::string& name : attributeNames) stream << name << '\n';
  });
}

MeshSet evenlySpacedMeshes(const MeshSet& from, size_t wanted, size_t vertexCount, size_t attributeCount) {
  MeshSet picked;
  const size_t count = std::min(wanted, from.count);
  for (size_t k = 0; k < count; ++k) {
    const size_t index = k * from.count / count;
    const float* mesh = from.mesh(index, vertexCount);
    picked.positions.insert(picked.positions.end(), mesh, mesh + vertexCount * 3);
    picked.labels.push_back(from.labels[index]);
    if (attributeCount > 0 && !from.attributes.empty()) {
      const auto begin = from.attributes.begin() + static_cast<std::ptrdiff_t>(index * attributeCount);
      picked.attributes.insert(picked.attributes.end(), begin, begin + static_cast<std::ptrdiff_t>(attributeCount));
    }
  }
  picked.count = count;
  return picked;
}

namespace {

// FNV-1a over 8-byte words (then the tail bytes): fast on hundreds of MB, and any changed coordinate
// changes it.
int64_t bytesHash(const void* data, size_t size) {
  constexpr uint64_t kPrime = 0x100000001b3ull;
  uint64_t hash = 0xcbf29ce484222325ull;
  const auto* bytes = static_cast<const unsigned char*>(data);
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t word = 0;
    std::memcpy(&word, bytes + i, 8);
    hash = (hash ^ word) * kPrime;
  }
  for (; i < size; ++i) hash = (hash ^ bytes[i]) * kPrime;
  return static_cast<int64_t>(hash);
}

}  // namespace

std::vector<int64_t> trainingDataFingerprint(const Dataset& dataset) {
  const auto& triangles = dataset.templateMesh.triangles;
  return {static_cast<int64_t>(dataset.train.count), static_cast<int64_t>(dataset.validation.count),
          static_cast<int64_t>(dataset.vertexCount()),
          bytesHash(dataset.train.positions.data(), dataset.train.positions.size() * sizeof(float)),
          bytesHash(dataset.validation.positions.data(), dataset.validation.positions.size() * sizeof(float)),
          bytesHash(triangles.data(), triangles.size() * sizeof(triangles[0]))};
}

std::string datasetFolderUnits(const std::filesystem::path& folder) {
  std::ifstream file(folder / "units.txt");
  std::string line;
  std::getline(file, line);
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  return line;
}

}  // namespace n3dmm
