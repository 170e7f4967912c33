#pragma once
// glTF 2.0 export through tinygltf: a static mesh (POSITION with min/max, NORMAL, optional linear
// COLOR_0 and _ERROR, indices, one node in one scene), the same mesh on a turntable (a rotation animation),
// and latent walks baked into one file as morph targets with an animation on their weights. Binary .glb, or .gltf with its buffer in a .bin beside it.
#include <filesystem>
#include <string>
#include <vector>

#include "model/io/export_mesh.h"

namespace n3dmm {

// The buffer file of a .gltf: same folder and stem, extension .bin ("face.gltf" -> "face.bin").
std::filesystem::path gltfBufferPath(const std::filesystem::path& gltfPath);

// Writes a static mesh as .glb or .gltf (+ .bin) by path's extension. COLOR_0 holds the display colours
// converted to linear light (srgbToLinear), _ERROR the raw per-vertex errors (an application-specific
// attribute, ignored by viewers). asset.generator is info.generator, asset.extras the properties and the
// model metadata. Atomic, also for the pair: on failure neither a partial .gltf nor a partial .bin is left.
void writeGltfExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info = {});

// The static mesh of writeGltfExport turning once about the vertical (+y) axis through its bounding box's
// centre every secondsPerTurn (> 0, finite), looping: a parent node at the centre carries a rotation
// animation (quaternions every quarter turn, LINEAR), the mesh's node moves the centre to its origin, so the
// positions are written unchanged. Atomic like writeGltfExport.
void writeTurntableGltf(const std::filesystem::path& path, const ExportMesh& mesh, float secondsPerTurn,
                        const ExportInfo& info = {});

enum class WalkInterpolation { Step, Linear };

// A sequence of meshes in one topology, played in order.
struct MorphWalk {
  std::vector<Triangle> triangles;
  std::vector<std::vector<float>> frames;  // at least 2, each V * 3 finite positions
  std::vector<std::string> frameNames;     // one per frame; the morph targets' names
  float secondsPerFrame = 0.1f;            // > 0
  // Linear blends neighbouring frames (a smooth walk); Step holds each frame until the next.
  WalkInterpolation interpolation = WalkInterpolation::Linear;
  bool morphNormals = true;  // also store normal deltas so that every frame shades correctly
};

// Bakes the walk into one glTF: the base mesh is frame 0, morph target k holds frame k minus frame 0
// (POSITION deltas with min/max, and NORMAL deltas), mesh.extras.targetNames the frame names, and one
// animation whose weights sampler gives keyframe k (time k * secondsPerFrame) weight 1 on target k and
// 0 on the others. .glb or .gltf (+ .bin) by extension; atomic like writeGltfExport.
void writeMorphWalkGltf(const std::filesystem::path& path, const MorphWalk& walk, const ExportInfo& info = {});

}  // namespace n3dmm
