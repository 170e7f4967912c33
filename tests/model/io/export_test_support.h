#pragma once
// Shared by the export tests (model and CLI): reading glTF accessors back through tinygltf, canonical
// triangle lists for comparing faces that a reader may have rotated, and running the Khronos glTF-Validator.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "model/geometry/mesh.h"
#include "model/io/tinygltf.h"

namespace n3dmm::testing {

// The accessor's values as floats (float components only; tightly packed views, as n3dmm writes them).
inline std::vector<float> gltfFloats(const tinygltf::Model& model, int accessorIndex) {
  const tinygltf::Accessor& accessor = model.accessors.at(static_cast<size_t>(accessorIndex));
  EXPECT_EQ(accessor.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& view = model.bufferViews.at(static_cast<size_t>(accessor.bufferView));
  const tinygltf::Buffer& buffer = model.buffers.at(static_cast<size_t>(view.buffer));
  const size_t components = static_cast<size_t>(tinygltf::GetNumComponentsInType(static_cast<uint32_t>(accessor.type)));
  std::vector<float> values(accessor.count * components);
  const size_t offset = view.byteOffset + accessor.byteOffset;
  EXPECT_LE(offset + values.size() * sizeof(float), buffer.data.size());
  if (offset + values.size() * sizeof(float) <= buffer.data.size()) {
    std::memcpy(values.data(), buffer.data.data() + offset, values.size() * sizeof(float));
  }
  return values;
}

inline std::vector<Triangle> gltfTriangles(const tinygltf::Model& model, int accessorIndex) {
  const tinygltf::Accessor& accessor = model.accessors.at(static_cast<size_t>(accessorIndex));
  const tinygltf::BufferView& view = model.bufferViews.at(static_cast<size_t>(accessor.bufferView));
  const unsigned char* data = model.buffers.at(static_cast<size_t>(view.buffer)).data.data() + view.byteOffset +
                              accessor.byteOffset;
  std::vector<Triangle> triangles(accessor.count / 3);
  for (size_t i = 0; i < accessor.count; ++i) {
    int32_t index = -1;
    if (accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      uint16_t value = 0;
      std::memcpy(&value, data + 2 * i, 2);
      index = value;
    } else if (accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      uint32_t value = 0;
      std::memcpy(&value, data + 4 * i, 4);
      index = static_cast<int32_t>(value);
    } else {
      ADD_FAILURE() << "unexpected index component type " << accessor.componentType;
    }
    triangles[i / 3][i % 3] = index;
  }
  return triangles;
}

// Loads a .glb or .gltf; fails the test (and returns an empty model) when tinygltf refuses it.
inline tinygltf::Model loadGltf(const std::filesystem::path& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  const bool binary = path.extension() == ".glb";
  const bool loaded = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path.string())
                             : loader.LoadASCIIFromFile(&model, &error, &warning, path.string());
  EXPECT_TRUE(loaded) << path << ": " << error;
  EXPECT_EQ(warning, "") << path;
  return model;
}

// Each triangle rotated so that its smallest index comes first: the same faces with the same orientation
// compare equal even when a reader starts a face at another corner.
inline std::vector<Triangle> canonicalTriangles(std::vector<Triangle> triangles) {
  for (Triangle& t : triangles) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return triangles;
}

struct ValidatorRun {
  int status = -1;
  std::string output;
};

// Runs tools/gltf-validator/validate.js under node on the file. A missing node or npm install is an
// error with the fix in the message, never a skip: the validator is part of the test suite.
inline ValidatorRun runGltfValidator(const std::filesystem::path& file) {
  ValidatorRun run;
  const std::string node = N3DMM_NODE;
  const std::filesystem::path tool = N3DMM_GLTF_VALIDATOR_DIR;
  if (node.empty()) {
    run.output = "node was not found when CMake configured the tests: run scripts/install-deps.sh (installs nodejs "
                 "and npm and the validator), then re-run cmake";
    return run;
  }
  if (!std::filesystem::exists(tool / "node_modules" / "gltf-validator" / "package.json")) {
    run.output = (tool / "node_modules").string() +
                 " is missing: run scripts/install-deps.sh (it runs npm ci --prefix tools/gltf-validator)";
    return run;
  }
  const std::string command =
      "'" + node + "' '" + (tool / "validate.js").string() + "' '" + file.string() + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    run.output = "cannot start " + command;
    return run;
  }
  std::array<char, 4096> buffer{};
  size_t read = 0;
  while ((read = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), read);
  const int status = pclose(pipe);
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// The validator passed the file with no errors and no warnings (infos and hints allowed).
inline void expectValidGltf(const std::filesystem::path& file) {
  const ValidatorRun run = runGltfValidator(file);
  EXPECT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find(": 0 errors, 0 warnings"), std::string::npos) << run.output;
}

}  // namespace n3dmm::testing
