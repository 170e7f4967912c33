#include "model/interop/neural3dmm_import.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

#include "model/data/npy.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/spiral_autoencoder.h"

namespace n3dmm {
namespace {

using nlohmann::json;

struct Arrays {
  std::filesystem::path directory;

  NpyArray read(const std::string& name, size_t columns) const {
    NpyArray array = readNpy(directory / name);
    if (array.shape.size() != 2 || (columns > 0 && array.shape[1] != columns)) {
      throw std::runtime_error(name + ": expected a 2-D array" +
                               (columns > 0 ? " with " + std::to_string(columns) + " columns" : std::string()) +
                               ", got " + std::to_string(array.shape.size()) + " dimensions");
    }
    return array;
  }
};

// A whole number stored as float: the reader writes indices that way (exact below 2^24).
int32_t indexValue(float value, int64_t limit, const std::string& what) {
  if (!(value >= 0) || value != std::floor(value) || value >= static_cast<float>(limit)) {
    throw std::runtime_error(what + ": expected an index in 0.." + std::to_string(limit - 1) + ", got " +
                             std::to_string(value));
  }
  return static_cast<int32_t>(value);
}

// The reference's filter lists: [[channels...], [extra convolution per level...]]; an empty list, null
// or 0 means no extra convolution.
bool noExtra(const json& value) {
  return value.is_null() || (value.is_array() && value.empty()) || (value.is_number() && value.get<double>() == 0);
}

Architecture architectureFrom(const json& manifest) {
  const size_t levels = manifest.at("levels").get<size_t>();
  const json& encoder = manifest.at("filter_sizes_enc");
  const json& decoder = manifest.at("filter_sizes_dec");
  // The reader names the run's params file; older manifests did not.
  const std::string params = manifest.value("params_file", std::string("params"));
  if (levels < 2 || encoder.size() != 2 || decoder.size() != 2 || encoder[0].size() != levels ||
      decoder[0].size() != levels || encoder[1].size() != levels || decoder[1].size() != levels) {
    throw std::runtime_error(params + ": filter_sizes_enc and filter_sizes_dec must be two lists of " +
                             std::to_string(levels) + " entries (one per level)");
  }
  if (encoder[0][0].get<int>() != 3) throw std::runtime_error(params + ": filter_sizes_enc must start with 3 (xyz)");
  for (size_t i = 0; i < levels; ++i) {
    if (!noExtra(encoder[1][i]) || (i + 1 < levels && !noExtra(decoder[1][i]))) {
      throw std::runtime_error(params + ": level " + std::to_string(i) +
                               " has an extra convolution (filter_sizes_enc[1] / filter_sizes_dec[1]), which the "
                               "n3dmm skeleton does not have");
    }
  }
  if (noExtra(decoder[1][levels - 1]) || decoder[1][levels - 1].get<int>() != 3) {
    throw std::runtime_error(params + ": filter_sizes_dec[1] must end with 3 (the final convolution to xyz)");
  }
  Architecture architecture;
  architecture.preset = "neural3dmm";
  architecture.latentSize = manifest.at("nz").get<int>();
  for (size_t i = 1; i < levels; ++i) architecture.encoderFilters.push_back(encoder[0][i].get<int>());
  for (size_t i = 0; i < levels; ++i) architecture.decoderFilters.push_back(decoder[0][i].get<int>());
  architecture.factors = manifest.at("ds_factors").get<std::vector<int>>();
  architecture.hops = manifest.at("step_sizes").get<std::vector<int>>();
  architecture.dilation = manifest.at("dilation").get<std::vector<int>>();
  architecture.decoderDummyVertex = true;
  try {
    architecture.validate();
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error(params + ": " + error.what());
  }
  return architecture;
}

Mesh levelMesh(const Arrays& arrays, size_t level) {
  const std::string suffix = std::to_string(level) + ".npy";
  const NpyArray vertices = arrays.read("vertices" + suffix, 3);
  const NpyArray triangles = arrays.read("triangles" + suffix, 3);
  Mesh mesh;
  mesh.positions = vertices.values;
  const auto count = static_cast<int64_t>(vertices.shape[0]);
  for (size_t t = 0; t < triangles.shape[0]; ++t) {
    Triangle triangle{};
    for (int k = 0; k < 3; ++k) {
      triangle[k] = indexValue(triangles.values[3 * t + k], count, "triangles" + suffix);
    }
    mesh.triangles.push_back(triangle);
  }
  return mesh;
}

// (row, column, value) triplets into compressed rows.
SparseMatrix sparseFrom(const NpyArray& triplets, size_t rows, size_t cols, const std::string& name) {
  std::vector<std::vector<std::pair<int32_t, float>>> entries(rows);
  for (size_t k = 0; k < triplets.shape[0]; ++k) {
    const int32_t r = indexValue(triplets.values[3 * k], static_cast<int64_t>(rows), name + " row");
    const int32_t c = indexValue(triplets.values[3 * k + 1], static_cast<int64_t>(cols), name + " column");
    entries[r].emplace_back(c, triplets.values[3 * k + 2]);
  }
  SparseMatrix matrix;
  matrix.rows = rows;
  matrix.cols = cols;
  matrix.rowStart.push_back(0);
  for (auto& row : entries) {
    std::sort(row.begin(), row.end());
    for (const auto& [c, value] : row) {
      matrix.columns.push_back(c);
      matrix.values.push_back(value);
    }
    matrix.rowStart.push_back(static_cast<int32_t>(matrix.columns.size()));
  }
  return matrix;
}

MeshHierarchy hierarchyFrom(const Arrays& arrays, size_t levels) {
  MeshHierarchy hierarchy;
  for (size_t level = 0; level < levels; ++level) hierarchy.levels.push_back({levelMesh(arrays, level), {}});
  const Components components =
      connectedComponents(hierarchy.levels[0].mesh.vertexCount(), hierarchy.levels[0].mesh.triangles);
  hierarchy.levels[0].componentOfVertex = components.labelOfVertex;
  hierarchy.componentCount = components.count;
  for (size_t level = 0; level + 1 < levels; ++level) {
    const size_t fine = hierarchy.levels[level].mesh.vertexCount(), coarse = hierarchy.levels[level + 1].mesh.vertexCount();
    const std::string downName = "down" + std::to_string(level) + ".npy", upName = "up" + std::to_string(level) + ".npy";
    SparseMatrix down = sparseFrom(arrays.read(downName, 3), coarse, fine, downName);
    std::vector<int32_t> kept(coarse);
    for (size_t r = 0; r < coarse; ++r) {
      if (down.rowStart[r + 1] - down.rowStart[r] != 1 || down.values[down.rowStart[r]] != 1.0f) {
        throw std::runtime_error(downName + ": row " + std::to_string(r) +
                                 " is not a selection (one entry of 1): n3dmm down-samples by keeping vertices");
      }
      kept[r] = down.columns[down.rowStart[r]];
    }
    SparseMatrix up = sparseFrom(arrays.read(upName, 3), fine, coarse, upName);
    for (size_t r = 0; r < fine; ++r) {
      const int32_t count = up.rowStart[r + 1] - up.rowStart[r];
      if (count < 1 || count > 3) {
        throw std::runtime_error(upName + ": row " + std::to_string(r) + " has " + std::to_string(count) +
                                 " weights, expected 1 to 3 (barycentric)");
      }
    }
    std::vector<int32_t> componentOf(coarse);
    for (size_t j = 0; j < coarse; ++j) componentOf[j] = hierarchy.levels[level].componentOfVertex[kept[j]];
    hierarchy.levels[level + 1].componentOfVertex = componentOf;
    hierarchy.keptVertices.push_back(kept);
    hierarchy.down.push_back(std::move(down));
    hierarchy.up.push_back(std::move(up));
  }
  return hierarchy;
}

SpiralSet spiralsFrom(const Arrays& arrays, size_t level, size_t vertexCount, const json& references) {
  const std::string name = "spirals" + std::to_string(level) + ".npy";
  const NpyArray table = arrays.read(name, 0);
  if (table.shape[0] != vertexCount || table.shape[1] < 1) {
    throw std::runtime_error(name + ": expected " + std::to_string(vertexCount) + " rows, got " +
                             std::to_string(table.shape[0]));
  }
  SpiralSet set;
  set.vertexCount = vertexCount;
  set.length = static_cast<int>(table.shape[1]);
  set.indices.reserve(table.values.size());
  for (size_t v = 0; v < vertexCount; ++v) {
    bool padded = false;
    for (size_t l = 0; l < table.shape[1]; ++l) {
      const float value = table.values[v * table.shape[1] + l];
      if (value == -1.0f) {  // the dummy vertex
        set.indices.push_back(static_cast<int32_t>(vertexCount));
        padded = true;
      } else {
        set.indices.push_back(indexValue(value, static_cast<int64_t>(vertexCount), name));
      }
    }
    set.paddedCount += padded;
  }
  set.references = references.get<std::vector<int32_t>>();
  return set;
}

torch::Tensor tensorFrom(const NpyArray& array) {
  std::vector<int64_t> shape(array.shape.begin(), array.shape.end());
  return torch::from_blob(const_cast<float*>(array.values.data()), shape, torch::kFloat32).clone();
}

json readManifest(const std::filesystem::path& directory) {
  std::ifstream file(directory / "manifest.json");
  if (!file) throw std::runtime_error((directory / "manifest.json").string() + ": cannot be read");
  try {
    return json::parse(file);
  } catch (const json::exception& error) {
    throw std::runtime_error("manifest.json: " + std::string(error.what()));
  }
}

Normalisation normalisationFrom(const Arrays& arrays, size_t vertexCount) {
  const NpyArray mean = arrays.read("mean.npy", 3), std = arrays.read("std.npy", 3);
  if (mean.shape[0] != vertexCount || std.shape[0] != vertexCount) {
    throw std::runtime_error("mean.npy and std.npy: expected (" + std::to_string(vertexCount) + ", 3) each");
  }
  Normalisation normalisation;
  normalisation.mean = mean.values;
  normalisation.std = std.values;
  // The reference maps 0/0 to 0 where a coordinate never varies; a tiny std decodes the same to 1e-6.
  for (float& value : normalisation.std) value = std::isfinite(value) ? std::max(value, 1e-6f) : 1.0f;
  return normalisation;
}

using Weights = std::map<std::string, torch::Tensor>;

// The reference's weights, under its parameter names.
Weights referenceWeights(const std::filesystem::path& directory, const json& manifest) {
  Weights byName;
  for (const std::string& name : manifest.at("weights").get<std::vector<std::string>>()) {
    byName[name] = tensorFrom(readNpy(directory / ("weight." + name + ".npy")));
  }
  return byName;
}

// Removes the weight from those not yet taken, so that whatever remains at the end was unexpected.
torch::Tensor take(Weights& byName, const std::string& name) {
  auto found = byName.find(name);
  if (found == byName.end()) throw std::runtime_error("checkpoint: missing weight '" + name + "'");
  const torch::Tensor value = found->second;
  byName.erase(found);
  return value;
}

// The reference's weights under the parameter names of n3dmm's skeleton; every one must be used.
Weights convertedWeights(Weights byName, const Architecture& architecture, int64_t coarseVertices) {
  const int64_t coarseChannels = architecture.encoderFilters.back();
  Weights converted;
  const size_t convolutions = architecture.levelCount() - 1;
  for (const char* kind : {"weight", "bias"}) {
    for (size_t i = 0; i < convolutions; ++i) {
      converted["encoder.convs." + std::to_string(i) + ".linear." + kind] =
          take(byName, "conv." + std::to_string(i) + ".conv." + kind);
      converted["decoder.convs." + std::to_string(i) + ".linear." + kind] =
          take(byName, "dconv." + std::to_string(i) + ".conv." + kind);
    }
    converted[std::string("decoder.output.linear.") + kind] =
        take(byName, "dconv." + std::to_string(convolutions) + ".conv." + kind);
    converted[std::string("decoder.input.") + kind] = take(byName, std::string("fc_latent_dec.") + kind);
  }
  const torch::Tensor encoderWeight = take(byName, "fc_latent_enc.weight");
  if (encoderWeight.dim() != 2 || encoderWeight.size(1) != (coarseVertices + 1) * coarseChannels) {
    throw std::runtime_error("checkpoint: fc_latent_enc.weight: expected " +
                             std::to_string((coarseVertices + 1) * coarseChannels) + " columns (" +
                             std::to_string(coarseVertices + 1) + " vertices with the dummy x " +
                             std::to_string(coarseChannels) + " channels), got " + c10::str(encoderWeight.sizes()));
  }
  // The coarsest dummy vertex is always zero: its columns are dropped.
  converted["encoder.output.weight"] = encoderWeight.narrow(1, 0, coarseVertices * coarseChannels).contiguous();
  converted["encoder.output.bias"] = take(byName, "fc_latent_enc.bias");
  if (!byName.empty()) throw std::runtime_error("checkpoint: unexpected weight '" + byName.begin()->first + "'");
  return converted;
}

// The network the model file will rebuild decides the order and the shapes of the weights.
NamedTensors orderedWeights(const Architecture& architecture, const Checkpoint& checkpoint, const Weights& converted) {
  const MeshOperators operators = buildMeshOperators(checkpoint.hierarchy, checkpoint.spirals);
  SpiralAutoencoder network(architecture, operators);
  NamedTensors weights;
  for (const auto& item : network->named_parameters()) {
    const torch::Tensor& value = converted.at(item.key());
    if (value.sizes() != item.value().sizes()) {
      throw std::runtime_error("checkpoint: " + item.key() + ": expected shape " + c10::str(item.value().sizes()) +
                               ", got " + c10::str(value.sizes()) +
                               " (spiral lengths or vertex counts differ from the reference's matrices)");
    }
    weights.emplace_back(item.key(), value);
  }
  return weights;
}

}  // namespace

Checkpoint checkpointFromNeural3dmmArrays(const std::filesystem::path& directory, const std::string& units) {
  const json manifest = readManifest(directory);
  try {
    const Arrays arrays{directory};
    const Architecture architecture = architectureFrom(manifest);
    const size_t levels = architecture.levelCount();
    Checkpoint checkpoint;
    checkpoint.hierarchy = hierarchyFrom(arrays, levels);
    checkpoint.templateMesh = checkpoint.hierarchy.levels[0].mesh;
    for (size_t level = 0; level < levels; ++level) {
      checkpoint.spirals.push_back(spiralsFrom(arrays, level, checkpoint.hierarchy.levels[level].mesh.vertexCount(),
                                               manifest.at("references").at(level)));
    }
    checkpoint.normalisation = normalisationFrom(arrays, checkpoint.templateMesh.vertexCount());

    const int64_t coarseVertices = static_cast<int64_t>(checkpoint.hierarchy.levels.back().mesh.vertexCount());
    const Weights converted = convertedWeights(referenceWeights(directory, manifest), architecture, coarseVertices);
    AutoencoderPart part;
    part.architecture = architecture;
    part.weights = orderedWeights(architecture, checkpoint, converted);
    const int d = architecture.latentSize;
    part.latentStatistics.mean = torch::zeros({d}, torch::kFloat64);
    part.latentStatistics.covariance = torch::eye(d, torch::kFloat64);
    part.training.epoch = manifest.value("epoch", -1) + 1;
    checkpoint.autoencoder = part;
    checkpoint.metadata = {{"dataset", "imported from a Neural3DMM results folder"},
                           {"source", manifest.value("checkpoint", std::string())},
                           {"epochs", std::to_string(part.training.epoch)}};
    if (!units.empty()) checkpoint.metadata.emplace_back("units", units);
    return checkpoint;
  } catch (const json::exception& error) {
    throw std::runtime_error("manifest.json: " + std::string(error.what()));
  }
}

}  // namespace n3dmm
