// The file browser's uses in the explorer, each with its mode, title, file types and suggested name.
#include "ui/browse_purpose.h"

#include <vector>

namespace n3dmm {
namespace {

struct BrowseSetup {
  FileBrowser::Mode mode;
  const char* title;
  std::vector<std::string> extensions;
  const char* suggestedName;
};

BrowseSetup setupFor(BrowsePurpose purpose) {
  using Mode = FileBrowser::Mode;
  switch (purpose) {
    case BrowsePurpose::OpenModel: return {Mode::OpenFile, "Open a model file (.n3dmm)", {"n3dmm"}, ""};
    case BrowsePurpose::OpenDataset:
      return {Mode::ChooseFolder,
              "Choose a dataset folder (template.obj + train.npy/test.npy, or a folder tree of meshes)",
              {},
              ""};
    case BrowsePurpose::TrainingData: return {Mode::ChooseFolder, "Choose the training data folder", {}, ""};
    case BrowsePurpose::SaveScreenshot:
      return {Mode::SaveFile, "Save a screenshot (.png)", {"png"}, "n3dmm-screenshot.png"};
    case BrowsePurpose::ExportMesh:
      return {Mode::SaveFile, "Export the mesh (.obj, .ply, .glb or .gltf)", {"obj", "ply", "glb", "gltf"},
              "n3dmm-mesh.glb"};
    case BrowsePurpose::ExportWalk:
      return {Mode::SaveFile, "Export the interpolation walk (.glb or .gltf)", {"glb", "gltf"}, "n3dmm-walk.glb"};
    case BrowsePurpose::Turntable: return {Mode::ChooseFolder, "Choose a folder for the turntable frames", {}, ""};
  }
  return {Mode::OpenFile, "Open a file", {}, ""};
}

}  // namespace

void openFileBrowser(FileBrowser& browser, BrowsePurpose purpose, const std::string& folder) {
  const BrowseSetup setup = setupFor(purpose);
  browser.open(setup.mode, setup.title, folder, setup.extensions, setup.suggestedName);
}

}  // namespace n3dmm
