// n3dmm-render: renders meshes or dataset samples side by side into a PNG (README pictures, quick looks
// at a dataset). Offscreen: needs a display, for example `xvfb-run -a n3dmm-render ...` on a server.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/data/dataset.h"
#include "model/geometry/mesh.h"
#include "model/geometry/mesh_io.h"
#include "renderer/gpu_mesh.h"
#include "renderer/offscreen_context.h"
#include "renderer/offscreen_target.h"
#include "renderer/orbit_camera.h"
#include "renderer/scene_renderer.h"
#include "renderer/viewport.h"

namespace {

using namespace n3dmm;

const char* const usage =
    "n3dmm-render: renders meshes side by side into a PNG picture\n"
    "\n"
    "Usage:\n"
    "  n3dmm-render --mesh A.obj [--mesh B.ply ...] --out picture.png [options]\n"
    "  n3dmm-render --data DIR --samples test:0,test:5,train:3 --out picture.png [options]\n"
    "\n"
    "Every tile is framed on the union of all meshes' boxes, so sizes compare across tiles.\n"
    "\n"
    "Options:\n"
    "  --mesh FILE        a mesh to render (.obj, .ply, .off); repeat for more tiles\n"
    "  --data DIR         a dataset directory (Neural3DMM .npy layout or a folder of meshes)\n"
    "  --samples LIST     dataset meshes as split:index, comma-separated (splits: train, test)\n"
    "  --out FILE         the PNG to write (required)\n"
    "  --width N          picture width in pixels (default 1600)\n"
    "  --height N         picture height in pixels (default 600)\n"
    "  --yaw DEG          camera angle around the vertical axis, 0 = front (default 20)\n"
    "  --pitch DEG        camera elevation, positive looks down on the mesh (default 10)\n"
    "  --columns N        tiles per row (default: the layout with the largest tiles)\n"
    "  --wireframe        draw triangle edges over the surface\n"
    "  --flat             flat shading (one normal per triangle)\n"
    "  --part-colours     colour every connected component but the largest off-white (eyeballs)\n"
    "  --help             show this text\n"
    "\n"
    "Rendering needs an OpenGL 3.3 display; on a machine without one run it under xvfb-run -a.\n";

// The largest connected component keeps the surface colour; the others (eyeballs, teeth) turn off-white.
std::vector<float> partColours(const Mesh& mesh, const glm::vec3& surface) {
  const Components components = connectedComponents(mesh.vertexCount(), mesh.triangles);
  std::vector<size_t> sizes(static_cast<size_t>(components.count), 0);
  for (int32_t label : components.labelOfVertex) ++sizes[static_cast<size_t>(label)];
  const auto largest = static_cast<int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  const glm::vec3 part{0.93f, 0.92f, 0.88f};
  std::vector<float> colours;
  colours.reserve(mesh.vertexCount() * 3);
  for (int32_t label : components.labelOfVertex) {
    const glm::vec3& c = label == largest ? surface : part;
    colours.insert(colours.end(), {c.x, c.y, c.z});
  }
  return colours;
}

struct Options {
  std::vector<std::string> meshPaths;
  std::string dataDirectory;
  std::string samples;
  std::string output;
  int width = 1600;
  int height = 600;
  float yawDegrees = 20.0f;
  float pitchDegrees = 10.0f;
  int columns = 0;  // 0: choose
  bool wireframe = false;
  bool flat = false;
  bool partColours = false;
  bool help = false;
};

int parseInteger(const std::string& option, const std::string& text, int minimum, int maximum) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || value < minimum || value > maximum) {
    throw std::runtime_error(option + ": expected an integer in [" + std::to_string(minimum) + ", " +
                             std::to_string(maximum) + "], got '" + text + "'");
  }
  return static_cast<int>(value);
}

float parseAngle(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value) || std::abs(value) > 3600.0) {
    throw std::runtime_error(option + ": expected an angle in degrees, got '" + text + "'");
  }
  return static_cast<float>(value);
}

Options parseOptions(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string option = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(option + " needs a value (see --help)");
      return argv[++i];
    };
    if (option == "--help" || option == "-h") {
      options.help = true;
    } else if (option == "--mesh") {
      options.meshPaths.push_back(value());
    } else if (option == "--data") {
      options.dataDirectory = value();
    } else if (option == "--samples") {
      options.samples = value();
    } else if (option == "--out") {
      options.output = value();
    } else if (option == "--width") {
      options.width = parseInteger(option, value(), 1, OffscreenTarget::maxSide());
    } else if (option == "--height") {
      options.height = parseInteger(option, value(), 1, OffscreenTarget::maxSide());
    } else if (option == "--yaw") {
      options.yawDegrees = parseAngle(option, value());
    } else if (option == "--pitch") {
      options.pitchDegrees = parseAngle(option, value());
    } else if (option == "--columns") {
      options.columns = parseInteger(option, value(), 1, 1000);
    } else if (option == "--wireframe") {
      options.wireframe = true;
    } else if (option == "--flat") {
      options.flat = true;
    } else if (option == "--part-colours") {
      options.partColours = true;
    } else {
      throw std::runtime_error("unknown argument '" + option + "' (see --help)");
    }
  }
  if (options.help) return options;
  if (options.output.empty()) throw std::runtime_error("--out FILE is required (see --help)");
  if (!options.dataDirectory.empty() && options.samples.empty()) {
    throw std::runtime_error("--data needs --samples, e.g. --samples test:0,test:5");
  }
  if (options.dataDirectory.empty() && !options.samples.empty()) {
    throw std::runtime_error("--samples needs --data DIR");
  }
  if (options.meshPaths.empty() && options.dataDirectory.empty()) {
    throw std::runtime_error("nothing to render: give --mesh FILE or --data DIR --samples LIST (see --help)");
  }
  return options;
}

// "test:0,train:3" -> the meshes in the dataset's vertex order, sharing the template's triangles.
std::vector<Mesh> datasetSamples(const Dataset& dataset, const std::string& list) {
  std::vector<Mesh> meshes;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    start = comma + 1;
    const size_t colon = item.find(':');
    if (colon == std::string::npos) {
      throw std::runtime_error("--samples: expected split:index (e.g. test:5), got '" + item + "'");
    }
    const std::string split = item.substr(0, colon);
    const MeshSet* set = split == "train" ? &dataset.train : split == "test" ? &dataset.test : nullptr;
    if (set == nullptr) {
      throw std::runtime_error("--samples: expected the split train or test, got '" + split + "' in '" +
                               item + "'");
    }
    const int index = parseInteger("--samples " + item, item.substr(colon + 1), 0, 2147483647);
    if (static_cast<size_t>(index) >= set->count) {
      throw std::runtime_error("--samples: " + item + " is out of range (" + split + " has " +
                               std::to_string(set->count) + " meshes)");
    }
    Mesh mesh;
    const float* positions = set->mesh(static_cast<size_t>(index), dataset.vertexCount());
    mesh.positions.assign(positions, positions + dataset.vertexCount() * 3);
    mesh.triangles = dataset.templateMesh.triangles;
    meshes.push_back(std::move(mesh));
  }
  return meshes;
}

BoundingBox unionBox(const std::vector<Mesh>& meshes) {
  BoundingBox total = boundingBox(meshes.front().positions.data(), meshes.front().vertexCount());
  for (const Mesh& mesh : meshes) {
    const BoundingBox box = boundingBox(mesh.positions.data(), mesh.vertexCount());
    for (int c = 0; c < 3; ++c) {
      total.min[c] = std::min(total.min[c], box.min[c]);
      total.max[c] = std::max(total.max[c], box.max[c]);
    }
  }
  return total;
}

void render(const Options& options) {
  // Fail before the slow part rather than after it.
  const std::filesystem::path outputDirectory = std::filesystem::absolute(options.output).parent_path();
  if (!std::filesystem::is_directory(outputDirectory)) {
    throw std::runtime_error(options.output + ": cannot write: no such directory '" +
                             outputDirectory.string() + "'");
  }
  std::vector<Mesh> meshes;
  for (const std::string& path : options.meshPaths) meshes.push_back(readMesh(path));
  if (!options.dataDirectory.empty()) {
    DatasetSource source;
    source.directory = options.dataDirectory;
    for (Mesh& mesh : datasetSamples(loadDataset(source), options.samples)) meshes.push_back(std::move(mesh));
  }

  const int count = static_cast<int>(meshes.size());
  const int columns = options.columns > 0 ? std::min(options.columns, count)
                                          : bestColumnCount(options.width, options.height, count);
  const std::vector<Viewport> tiles = tileViewports(options.width, options.height, count, columns);
  const int minimumTile = 8;
  if (tiles.front().width < minimumTile || tiles.front().height < minimumTile) {
    throw std::runtime_error(std::to_string(count) + " tiles do not fit in " + std::to_string(options.width) +
                             " x " + std::to_string(options.height) + " pixels (each tile needs at least " +
                             std::to_string(minimumTile) + " x " + std::to_string(minimumTile) + ")");
  }

  OffscreenContext context;
  SceneRenderer renderer;
  std::vector<GpuMesh> gpuMeshes(meshes.size());
  MeshStyle style;
  style.flatShading = options.flat;
  style.wireframe = options.wireframe;
  for (size_t i = 0; i < meshes.size(); ++i) {
    gpuMeshes[i].upload(meshes[i]);
    if (options.partColours) {
      const std::vector<float> colours = partColours(meshes[i], style.colour);
      gpuMeshes[i].setVertexColours(colours.data(), meshes[i].vertexCount());
    }
  }
  style.useVertexColours = options.partColours;
  // One camera for every tile: the same framing makes sizes comparable.
  OrbitCamera camera;
  camera.setYaw(glm::radians(options.yawDegrees));
  camera.setPitch(glm::radians(options.pitchDegrees));
  camera.frame(unionBox(meshes), tiles.front().aspect());

  OffscreenTarget target(options.width, options.height);
  const Image image = target.render([&] {
    renderer.drawBackground(Background{}, Viewport{0, 0, options.width, options.height});
    for (size_t i = 0; i < tiles.size(); ++i) {
      Scene scene;
      scene.items.push_back(SceneItem{&gpuMeshes[i], style, glm::mat4(1.0f)});
      renderer.drawScene(scene, camera, tiles[i]);
    }
  });
  savePng(options.output, image);
  std::cout << "wrote " << options.output << " (" << options.width << " x " << options.height << ", " << count
            << (count == 1 ? " mesh" : " meshes") << ")\n";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parseOptions(argc, argv);
    if (options.help) {
      std::cout << usage;
      return 0;
    }
    render(options);
    return 0;
  } catch (const std::exception& error) {
    std::cerr << "n3dmm-render: " << error.what() << "\n";
    return 1;
  }
}
