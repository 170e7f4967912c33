#include "model/io/gltf_export.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "model/core/atomic_file.h"
#include "model/geometry/vertex_normals.h"
#include "model/io/tinygltf.h"

namespace n3dmm {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& field, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + field + ": " + what);
}

// Accumulates one buffer with its views and accessors. Every view starts on a 4-byte boundary, which
// covers the alignment that glTF requires of each accessor's component type.
class GltfBuilder {
 public:
  GltfBuilder() { model_.buffers.emplace_back(); }

  tinygltf::Model& model() { return model_; }

  // target: TINYGLTF_TARGET_ARRAY_BUFFER or _ELEMENT_ARRAY_BUFFER for geometry, 0 for animation data.
  int addView(const void* bytes, size_t size, int target) {
    std::vector<unsigned char>& data = model_.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    const unsigned char* first = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), first, first + size);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  // count elements of `components` floats each (TINYGLTF_TYPE_SCALAR / VEC3); min/max per component
  // when asked (POSITION and animation inputs need them).
  int addFloats(const float* values, size_t count, int type, int components, bool withBounds, int target) {
    const size_t n = count * static_cast<size_t>(components);
    tinygltf::Accessor accessor;
    accessor.bufferView = addView(values, n * sizeof(float), target);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = count;
    accessor.type = type;
    if (withBounds) {
      accessor.minValues.assign(static_cast<size_t>(components), std::numeric_limits<double>::infinity());
      accessor.maxValues.assign(static_cast<size_t>(components), -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < n; ++i) {
        const size_t c = i % static_cast<size_t>(components);
        accessor.minValues[c] = std::min(accessor.minValues[c], static_cast<double>(values[i]));
        accessor.maxValues[c] = std::max(accessor.maxValues[c], static_cast<double>(values[i]));
      }
    }
    return addAccessor(std::move(accessor));
  }

  // 16-bit indices when every index fits below the primitive-restart value 65535, else 32-bit.
  int addIndices(const std::vector<Triangle>& triangles, size_t vertexCount) {
    tinygltf::Accessor accessor;
    accessor.count = triangles.size() * 3;
    accessor.type = TINYGLTF_TYPE_SCALAR;
    if (vertexCount <= 65535) {
      std::vector<uint16_t> indices;
      indices.reserve(accessor.count);
      for (const Triangle& t : triangles) {
        for (int32_t index : t) indices.push_back(static_cast<uint16_t>(index));
      }
      accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      accessor.bufferView =
          addView(indices.data(), indices.size() * sizeof(uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      std::vector<uint32_t> indices;
      indices.reserve(accessor.count);
      for (const Triangle& t : triangles) {
        for (int32_t index : t) indices.push_back(static_cast<uint32_t>(index));
      }
      accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      accessor.bufferView =
          addView(indices.data(), indices.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    return addAccessor(std::move(accessor));
  }

 private:
  int addAccessor(tinygltf::Accessor accessor) {
    model_.accessors.push_back(std::move(accessor));
    return static_cast<int>(model_.accessors.size() - 1);
  }

  tinygltf::Model model_;
};

tinygltf::Value stringObject(const std::vector<std::pair<std::string, std::string>>& pairs) {
  tinygltf::Value::Object object;
  for (const auto& [key, value] : pairs) object[key] = tinygltf::Value(value);
  return tinygltf::Value(std::move(object));
}

void setAsset(tinygltf::Model& model, const ExportInfo& info) {
  model.asset.version = "2.0";
  model.asset.generator = info.generator;
  tinygltf::Value::Object extras;
  for (const auto& [key, value] : info.properties) extras[key] = tinygltf::Value(value);
  if (!info.modelMetadata.empty()) extras["model"] = stringObject(info.modelMetadata);
  if (!extras.empty()) model.asset.extras = tinygltf::Value(std::move(extras));
}

// A matte, non-metallic surface: glTF's default material is fully metallic, which renders as a dark
// mirror in most viewers. With vertex colours the base colour is white so that COLOR_0 shows as is.
int addMaterial(tinygltf::Model& model, bool coloured) {
  tinygltf::Material material;
  material.name = coloured ? "heatmap" : "surface";
  material.pbrMetallicRoughness.baseColorFactor =
      coloured ? std::vector<double>{1, 1, 1, 1} : std::vector<double>{0.8, 0.8, 0.8, 1};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.7;
  model.materials.push_back(std::move(material));
  return static_cast<int>(model.materials.size() - 1);
}

void addNodeAndScene(tinygltf::Model& model, const std::string& name) {
  tinygltf::Node node;
  node.name = name;
  node.mesh = 0;
  model.nodes.push_back(std::move(node));
  tinygltf::Scene scene;
  scene.name = name;
  scene.nodes = {0};
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;
}

// Reserved URI characters and anything outside printable ASCII are percent-encoded (RFC 3986), so that
// a buffer file name with spaces or non-ASCII letters is still a valid relative URI.
std::string uriEncoded(const std::string& name) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::string glbBytes(const std::filesystem::path& path, tinygltf::Model& model) {
  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, true) || !stream) {
    fail(path, "glTF", "tinygltf could not serialise the model");
  }
  return stream.str();
}

// The JSON chunk of a GLB that tinygltf wrote (the first chunk, by the GLB layout).
std::string glbJson(const std::filesystem::path& path, const std::string& glb) {
  uint32_t jsonLength = 0;
  if (glb.size() < 20) fail(path, "glTF", "tinygltf wrote a truncated GLB");
  std::memcpy(&jsonLength, glb.data() + 12, sizeof(jsonLength));
  if (glb.size() < 20 + static_cast<size_t>(jsonLength)) fail(path, "glTF", "tinygltf wrote a truncated GLB");
  return glb.substr(20, jsonLength);
}

// Writes the model as .glb, or as .gltf whose buffer goes to the .bin beside it. For the pair the .bin
// goes to a pending name first: when the .gltf cannot be written both the old pair and no new file
// remain; only a failure of the final same-folder rename could leave a new .gltf beside an old .bin.
void writeModel(const std::filesystem::path& path, tinygltf::Model& model) {
  const ExportFormat format = exportFormatForPath(path);
  if (format != ExportFormat::Glb && format != ExportFormat::Gltf) {
    fail(path, "format", "expected a .glb or .gltf path for glTF export");
  }
  const std::string glb = glbBytes(path, model);
  if (format == ExportFormat::Glb) {
    writeFileAtomically(path, [&](std::ostream& stream) {
      stream.write(glb.data(), static_cast<std::streamsize>(glb.size()));
    });
    return;
  }

  const std::filesystem::path binPath = gltfBufferPath(path);
  nlohmann::json document = nlohmann::json::parse(glbJson(path, glb));
  document["buffers"][0]["uri"] = uriEncoded(binPath.filename().string());
  const std::string json = document.dump(2) + "\n";
  const std::vector<unsigned char>& data = model.buffers[0].data;

  const std::filesystem::path pendingBin =
      binPath.parent_path() / ("." + binPath.filename().string() + ".pending." + std::to_string(::getpid()));
  try {
    writeFileAtomically(pendingBin, [&](std::ostream& stream) {
      stream.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    });
  } catch (const std::exception& error) {
    // The message names the pending file; name the one the caller asked for.
    throw std::runtime_error(binPath.string() + ": cannot write the glTF buffer: " + error.what());
  }
  try {
    writeFileAtomically(path, [&](std::ostream& stream) {
      stream.write(json.data(), static_cast<std::streamsize>(json.size()));
    });
    std::error_code error;
    std::filesystem::rename(pendingBin, binPath, error);
    if (error) fail(binPath, "rename", "cannot move the buffer into place: " + error.message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(pendingBin, ignored);
    throw;
  }
}

std::vector<float> linearColours(const std::vector<float>& srgb) {
  std::vector<float> linear(srgb.size());
  for (size_t i = 0; i < srgb.size(); ++i) linear[i] = std::clamp(srgbToLinear(srgb[i]), 0.0f, 1.0f);
  return linear;
}

void validateWalk(const std::filesystem::path& path, const MorphWalk& walk) {
  if (walk.frames.size() < 2) {
    fail(path, "walk", "expected at least 2 frames, found " + std::to_string(walk.frames.size()));
  }
  if (walk.frameNames.size() != walk.frames.size()) {
    fail(path, "walk",
         "expected one name per frame (" + std::to_string(walk.frames.size()) + "), found " +
             std::to_string(walk.frameNames.size()));
  }
  if (!(walk.secondsPerFrame > 0) || !std::isfinite(walk.secondsPerFrame)) {
    fail(path, "walk", "expected a positive, finite time per frame, found " + std::to_string(walk.secondsPerFrame));
  }
  ExportMesh base;
  base.positions = walk.frames[0];
  base.triangles = walk.triangles;
  validateExportMesh(base, path);
  for (size_t k = 1; k < walk.frames.size(); ++k) {
    if (walk.frames[k].size() != walk.frames[0].size()) {
      fail(path, "frame " + std::to_string(k),
           "expected " + std::to_string(walk.frames[0].size()) + " floats like frame 0, found " +
               std::to_string(walk.frames[k].size()));
    }
    for (float value : walk.frames[k]) {
      if (!std::isfinite(value)) fail(path, "frame " + std::to_string(k), "expected finite positions");
    }
  }
}

}  // namespace

std::filesystem::path gltfBufferPath(const std::filesystem::path& gltfPath) {
  std::filesystem::path bin = gltfPath;
  bin.replace_extension(".bin");
  return bin;
}

namespace {

// The static mesh, its node and scene, for writeGltfExport and writeTurntableGltf.
void buildStaticMesh(GltfBuilder& builder, const std::filesystem::path& path, const ExportMesh& mesh,
                     const ExportInfo& info) {
  exportFormatForPath(path);
  validateExportMesh(mesh, path);
  const size_t vertexCount = mesh.vertexCount();
  const std::vector<float> normals = exportNormals(mesh);
  tinygltf::Model& model = builder.model();
  setAsset(model, info);
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = builder.addFloats(mesh.positions.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3,
                                                       true, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["NORMAL"] =
      builder.addFloats(normals.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (!mesh.colours.empty()) {
    const std::vector<float> linear = linearColours(mesh.colours);
    primitive.attributes["COLOR_0"] =
        builder.addFloats(linear.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  if (!mesh.errors.empty()) {
    primitive.attributes["_ERROR"] = builder.addFloats(mesh.errors.data(), vertexCount, TINYGLTF_TYPE_SCALAR, 1,
                                                       true, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  primitive.indices = builder.addIndices(mesh.triangles, vertexCount);
  primitive.material = addMaterial(model, !mesh.colours.empty());

  tinygltf::Mesh gltfMesh;
  gltfMesh.name = info.name;
  gltfMesh.primitives.push_back(std::move(primitive));
  model.meshes.push_back(std::move(gltfMesh));
  addNodeAndScene(model, info.name);
}

}  // namespace

void writeGltfExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info) {
  GltfBuilder builder;
  buildStaticMesh(builder, path, mesh, info);
  writeModel(path, builder.model());
}

void writeTurntableGltf(const std::filesystem::path& path, const ExportMesh& mesh, float secondsPerTurn,
                        const ExportInfo& info) {
  if (!(secondsPerTurn > 0) || !std::isfinite(secondsPerTurn)) {
    fail(path, "turntable", "expected a positive, finite time per turn, found " + std::to_string(secondsPerTurn));
  }
  GltfBuilder builder;
  buildStaticMesh(builder, path, mesh, info);
  tinygltf::Model& model = builder.model();
  double low[3], high[3];
  for (int axis = 0; axis < 3; ++axis) low[axis] = high[axis] = mesh.positions[static_cast<size_t>(axis)];
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    for (int axis = 0; axis < 3; ++axis) {
      low[axis] = std::min<double>(low[axis], mesh.positions[3 * v + static_cast<size_t>(axis)]);
      high[axis] = std::max<double>(high[axis], mesh.positions[3 * v + static_cast<size_t>(axis)]);
    }
  }
  const std::vector<double> centre = {0.5 * (low[0] + high[0]), 0.5 * (low[1] + high[1]), 0.5 * (low[2] + high[2])};
  model.nodes[0].translation = {-centre[0], -centre[1], -centre[2]};
  tinygltf::Node turntable;
  turntable.name = info.name + " turntable";
  turntable.translation = centre;
  turntable.children = {0};
  model.nodes.push_back(std::move(turntable));
  const int turntableNode = static_cast<int>(model.nodes.size()) - 1;
  model.scenes[0].nodes = {turntableNode};

  // A key every quarter turn: LINEAR is a slerp, which takes the short way, so a half turn would be ambiguous.
  constexpr size_t kKeys = 5;
  std::vector<float> times(kKeys), rotations;
  for (size_t k = 0; k < kKeys; ++k) {
    const double fraction = static_cast<double>(k) / static_cast<double>(kKeys - 1);
    times[k] = static_cast<float>(fraction * static_cast<double>(secondsPerTurn));
    const double half = fraction * std::acos(-1.0);  // half the angle, for the quaternion (x, y, z, w)
    rotations.insert(rotations.end(), {0.0f, static_cast<float>(std::sin(half)), 0.0f, static_cast<float>(std::cos(half))});
  }
  tinygltf::AnimationSampler sampler;
  sampler.input = builder.addFloats(times.data(), kKeys, TINYGLTF_TYPE_SCALAR, 1, true, 0);
  sampler.output = builder.addFloats(rotations.data(), kKeys, TINYGLTF_TYPE_VEC4, 4, false, 0);
  sampler.interpolation = "LINEAR";
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = turntableNode;
  channel.target_path = "rotation";
  tinygltf::Animation animation;
  animation.name = info.name + " turntable";
  animation.samplers.push_back(std::move(sampler));
  animation.channels.push_back(std::move(channel));
  model.animations.push_back(std::move(animation));
  writeModel(path, model);
}

void writeMorphWalkGltf(const std::filesystem::path& path, const MorphWalk& walk, const ExportInfo& info) {
  exportFormatForPath(path);
  validateWalk(path, walk);
  const std::vector<float>& base = walk.frames[0];
  const size_t vertexCount = base.size() / 3;
  const size_t frameCount = walk.frames.size();

  GltfBuilder builder;
  tinygltf::Model& model = builder.model();
  setAsset(model, info);
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  std::vector<float> baseNormals(base.size());
  computeVertexNormals(base.data(), vertexCount, walk.triangles, baseNormals.data());
  primitive.attributes["POSITION"] =
      builder.addFloats(base.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["NORMAL"] =
      builder.addFloats(baseNormals.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.indices = builder.addIndices(walk.triangles, vertexCount);
  primitive.material = addMaterial(model, false);

  std::vector<float> delta(base.size());
  std::vector<float> normals(base.size());
  tinygltf::Value::Array targetNames;
  for (size_t k = 0; k < frameCount; ++k) {
    const std::vector<float>& frame = walk.frames[k];
    for (size_t i = 0; i < base.size(); ++i) delta[i] = frame[i] - base[i];
    std::map<std::string, int> target;
    target["POSITION"] =
        builder.addFloats(delta.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (walk.morphNormals) {
      computeVertexNormals(frame.data(), vertexCount, walk.triangles, normals.data());
      for (size_t i = 0; i < base.size(); ++i) delta[i] = normals[i] - baseNormals[i];
      target["NORMAL"] =
          builder.addFloats(delta.data(), vertexCount, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    primitive.targets.push_back(std::move(target));
    targetNames.emplace_back(walk.frameNames[k]);
  }

  tinygltf::Mesh gltfMesh;
  gltfMesh.name = info.name;
  gltfMesh.primitives.push_back(std::move(primitive));
  gltfMesh.weights.assign(frameCount, 0.0);  // at rest the mesh shows frame 0, the base
  tinygltf::Value::Object meshExtras;
  meshExtras["targetNames"] = tinygltf::Value(std::move(targetNames));
  gltfMesh.extras = tinygltf::Value(std::move(meshExtras));
  model.meshes.push_back(std::move(gltfMesh));
  addNodeAndScene(model, info.name);

  // Keyframe k at k * secondsPerFrame with weight 1 on target k: LINEAR then blends frame k into k + 1.
  std::vector<float> times(frameCount);
  std::vector<float> weights(frameCount * frameCount, 0.0f);
  for (size_t k = 0; k < frameCount; ++k) {
    times[k] = static_cast<float>(static_cast<double>(k) * static_cast<double>(walk.secondsPerFrame));
    weights[k * frameCount + k] = 1.0f;
  }
  tinygltf::AnimationSampler sampler;
  sampler.input = builder.addFloats(times.data(), frameCount, TINYGLTF_TYPE_SCALAR, 1, true, 0);
  sampler.output = builder.addFloats(weights.data(), weights.size(), TINYGLTF_TYPE_SCALAR, 1, false, 0);
  sampler.interpolation = walk.interpolation == WalkInterpolation::Linear ? "LINEAR" : "STEP";
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  tinygltf::Animation animation;
  animation.name = info.name;
  animation.samplers.push_back(std::move(sampler));
  animation.channels.push_back(std::move(channel));
  model.animations.push_back(std::move(animation));
  writeModel(path, model);
}

}  // namespace n3dmm
