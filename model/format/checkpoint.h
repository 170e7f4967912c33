#pragma once
// The .n3dmm model file: everything the explorer, the CLI and a resumed training need, with no dataset on
// disk. Stored as sections of an archive (model/format/archive.h); a file holds an autoencoder, a
// generator (GAN), or both, over one shared template, hierarchy, spirals and normalisation.
#include <torch/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "model/geometry/mesh.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/spiral_ordering.h"
#include "model/nn/architecture.h"
#include "model/nn/pca.h"
#include "model/format/archive.h"
#include "model/latent/latent_gan.h"
#include "model/latent/latent_mixture.h"
#include "model/latent/semantic_directions.h"

namespace n3dmm {

// Tensors by name, in the order module.named_parameters() then named_buffers() give them.
using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

// Where a training run stands, so that it can be resumed exactly.
struct TrainingState {
  std::string optimizerState;  // opaque: torch::serialize::OutputArchive::save_to bytes; may be empty
  int64_t epoch = 0;
  int64_t stepInEpoch = 0;
  int64_t globalStep = 0;
  double learningRate = 0;
  double bestValidationError = -1;  // < 0 before the first validation
  int64_t bestEpoch = -1;
  uint64_t seed = 0;
  double secondsTrained = 0;
  std::vector<double> trainLossPerEpoch;
  std::vector<double> validationErrorPerEpoch;
};

// The encoder's codes of the training set: mean [d] and covariance [d, d], float32 or float64.
struct LatentStatistics {
  torch::Tensor mean;
  torch::Tensor covariance;
};

struct AutoencoderPart {
  Architecture architecture;
  NamedTensors weights;  // at least one
  TrainingState training;
  LatentStatistics latentStatistics;  // d = architecture.latentSize
  // Optional (files before it have none): a Gaussian mixture on the training codes, for sampling.
  std::optional<LatentMixture> latentMixture;
  // Optional (files before it have none): a latent WGAN-GP generator on the training codes, for sampling.
  std::optional<LatentGan> latentGan;
  // Optional, from the training set's attributes: unique non-empty names, d values each, all finite,
  // low <= mean <= high and r2 in [0, 1].
  std::vector<SemanticDirection> semanticDirections;
};

// The distribution a generator samples its codes from: kind (e.g. "normal") with mean and scale [d].
struct LatentPrior {
  std::string kind = "normal";
  torch::Tensor mean;
  torch::Tensor scale;  // every value > 0
};

struct GeneratorPart {
  Architecture architecture;
  NamedTensors weights;  // at least one; generator and discriminator, as the GAN names them
  TrainingState training;
  LatentPrior prior;  // d = architecture.latentSize
};

struct Checkpoint {
  Mesh templateMesh;
  MeshHierarchy hierarchy;         // levels[0].mesh is the template (stored once)
  std::vector<SpiralSet> spirals;  // one per hierarchy level
  Normalisation normalisation;     // V * 3 each, std > 0
  std::optional<AutoencoderPart> autoencoder;
  std::optional<GeneratorPart> generator;  // at least one of the two parts
  std::optional<PcaModel> pca;
  // Ordered keys (unique, non-empty): dataset, epochs, test_error_network, test_error_pca, training_seconds,
  // command_line, n3dmm_version, created, ... as the writer chooses.
  std::vector<std::pair<std::string, std::string>> metadata;
  // Test meshes to show without the dataset (count 0: none); attributes empty or count * names.size().
  MeshSet sampleMeshes;
  std::vector<std::string> sampleAttributeNames;
};

// Sets key to value in the metadata list, replacing an existing entry (the list keeps its order).
void setMetadata(std::vector<std::pair<std::string, std::string>>& metadata, const std::string& key,
                 const std::string& value);
// The value of key in the metadata list; empty when it has none.
std::string metadataValue(const std::vector<std::pair<std::string, std::string>>& metadata, const std::string& key);
// A number as metadata stores it ("%.6f").
std::string metadataNumber(double value);

// Checks every size and cross-reference (mesh and spiral indices, kept vertices, sampling matrices,
// normalisation, tensor shapes against the template's vertex count and the architectures' latent sizes).
// Throws std::runtime_error "<sourceName>: section '<name>': ..." naming the section that holds the fault.
void validateCheckpoint(const Checkpoint& checkpoint, const std::string& sourceName);

// The archive of a checkpoint, validated first (so that a file that cannot be loaded is never written).
ArchiveWriter encodeCheckpoint(const Checkpoint& checkpoint, const std::string& sourceName);
// Reads and validates a checkpoint from a parsed archive; the entry point for fuzzing the content layer.
Checkpoint decodeCheckpoint(const ArchiveReader& archive);

// Writes atomically: on any failure an existing file at path is left untouched.
void saveCheckpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
// Throws std::runtime_error naming the file and the section on any malformed or inconsistent content.
Checkpoint loadCheckpoint(const std::filesystem::path& path);

}  // namespace n3dmm
