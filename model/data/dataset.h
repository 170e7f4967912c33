#pragma once
// Fixed-topology datasets: every sample is the template's vertices moved, faces shared.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

// One split (train, validation or test) of meshes in the template's vertex order.
struct MeshSet {
  std::vector<float> positions;        // count * vertexCount * 3
  std::vector<std::string> labels;     // one per mesh (relative path for folder trees, "train/17" for npy)
  std::vector<float> attributes;       // count * attributeNames.size(), empty when the dataset has none
  size_t count = 0;

  const float* mesh(size_t index, size_t vertexCount) const {
    return positions.data() + index * vertexCount * 3;
  }
};

// Up to `wanted` meshes of `from` at evenly spaced indices (k * count / wanted), with their labels and,
// when attributeCount > 0 and `from` has them, their attributes.
MeshSet evenlySpacedMeshes(const MeshSet& from, size_t wanted, size_t vertexCount, size_t attributeCount);

struct Dataset {
  Mesh templateMesh;
  std::vector<std::string> attributeNames;  // generating parameters or labels per mesh, when recorded
  MeshSet train;
  MeshSet validation;
  MeshSet test;
  std::string description;                  // where it came from, for summaries and checkpoints

  size_t vertexCount() const { return templateMesh.vertexCount(); }
};

// Where a dataset lives. Either directory (layout detected) or the three explicit files.
//  (a) Neural3DMM layout: directory/template.obj (or .ply/.off), train.npy, test.npy of shape
//      (N, V, 3); optional train_attributes.npy / test_attributes.npy of shape (N, A) with
//      attribute names one per line in attributes.txt.
//  (b) a folder tree of .obj/.ply/.off meshes sharing the template's faces (COMA layout), each
//      labelled by its relative path without extension ("subject/expression/frame"); the template is
//      directory/template.* when present (then not a sample), else the first mesh in sorted path
//      order (also a sample); meshes under directory/train/ and directory/test/ form those splits
//      when both folders exist (meshes elsewhere are ignored), else mesh i (0-based, sorted by path)
//      is a test mesh when (i + 1) % testEvery == 0, so testEvery must be at least 2.
//  (c) explicit train/test .npy files and a template mesh; directory must then be empty.
// A folder with train.npy or test.npy is read as layout (a), else as (b); template.obj is preferred
// over template.ply over template.off.
struct DatasetSource {
  std::filesystem::path directory;
  std::filesystem::path trainNpy;
  std::filesystem::path testNpy;
  std::filesystem::path templatePath;
  int testEvery = 10;
};

// Loads and validates: vertex counts against the template, faces of every mesh against the
// template's (the first differing face is named), finite coordinates, non-empty train and test.
// Throws std::runtime_error naming the file and the expectation.
// progress, when given, hears the share of the loading done (0 to 1, by bytes of the position arrays or
// by mesh files) and what is being read; it may throw to stop the loading (the exception passes through).
using DatasetProgress = std::function<void(double fraction, const std::string& reading)>;
Dataset loadDataset(const DatasetSource& source, const DatasetProgress& progress = {});

// Moves round(fraction * N) train meshes, chosen by Random(seed), with their labels and attributes
// to the end of validation: at least one when N >= 2 and fraction > 0, never the last one. Both
// splits keep their original relative order. Throws for fraction outside [0, 1) or inconsistent sets.
void splitValidation(Dataset& dataset, double fraction, uint64_t seed);

// The unit of a dataset folder's coordinates: the first line of its units.txt (n3dmm synth writes "mm"),
// without trailing space; empty when the file is missing.
std::string datasetFolderUnits(const std::filesystem::path& folder);

// The split sizes, vertex count and hashes of the train and validation coordinates and the template's
// faces: equal on two processes exactly when they train on the same data (distributed ranks check it).
std::vector<int64_t> trainingDataFingerprint(const Dataset& dataset);

// Per-vertex, per-coordinate normalisation fitted on a training split: x' = (x - mean) / std, with
// std the population standard deviation (computed in double) floored at stdFloor > 0 so that
// constant coordinates do not blow up.
struct Normalisation {
  std::vector<float> mean;  // vertexCount * 3
  std::vector<float> std;   // vertexCount * 3, each >= the floor

  static Normalisation fit(const MeshSet& train, size_t vertexCount, float stdFloor = 1e-6f);
  void normalise(float* positions, size_t meshCount) const;    // in place
  void denormalise(float* positions, size_t meshCount) const;  // in place
};

// Writes a dataset in the Neural3DMM layout (a): template.obj, train.npy, test.npy and, when present,
// the attribute arrays and names. Each file is written atomically.
void writeNeural3dmmDataset(const std::filesystem::path& directory, const Mesh& templateMesh,
                            const std::vector<std::string>& attributeNames, const MeshSet& train,
                            const MeshSet& test);

}  // namespace n3dmm
