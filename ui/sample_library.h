#pragma once
// The sample library: the meshes to pick (the model file's test meshes, an opened dataset's splits, the
// GAN generator's meshes of this session), their labels and attributes, and the selected one with its
// reconstructions. Selecting a mesh loads its code through the latent editor. Its panel is the Dataset
// section (sample_library_panel.cpp).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "ui/browse_purpose.h"
#include "ui/latent_editor.h"
#include "ui/loaded_model.h"

namespace n3dmm {

class ItemLocator;
class LatentOperations;

// Where a mesh to show comes from: the test meshes stored in the model file, an opened dataset, or the
// meshes the file's GAN generator produced in this session.
enum class SampleSplit { Bundled, Train, Test, Generated };
struct SampleRef {
  SampleSplit split = SampleSplit::Bundled;
  size_t index = 0;
  bool operator==(const SampleRef& other) const { return split == other.split && index == other.index; }
  bool operator!=(const SampleRef& other) const { return !(*this == other); }
};
const char* splitName(SampleSplit split);
// "test:12", "train:3", "bundled:0" (also accepted: "sample:0"), "generated:0"; throws std::runtime_error
// otherwise.
SampleRef parseSampleRef(const std::string& text);
std::string formatSampleRef(const SampleRef& sample);

class SampleLibrary {
 public:
  SampleLibrary(const LoadedModel& loaded, LatentEditor& latent) : loaded_(loaded), latent_(latent) {}

  // A dataset of the model's topology (same vertex count and faces); throws and keeps the current one. A
  // selection in the previous dataset's splits is dropped.
  void adoptDataset(Dataset dataset, const std::string& name);
  void closeDataset();
  bool hasDataset() const { return dataset_.has_value(); }
  const Dataset* dataset() const { return dataset_ ? &*dataset_ : nullptr; }
  const std::string& datasetName() const { return datasetName_; }

  // Adds a mesh the GAN generator drew to the Generated split. Beyond a limit the oldest goes, which moves
  // every index of the split: then it returns true (and a selection in the split is dropped).
  bool addGenerated(const std::vector<float>& positions, const std::string& label);
  void clearGenerated() { generated_ = MeshSet{}; }

  size_t count(SampleSplit split) const;
  std::string label(const SampleRef& sample) const;
  // The attributes of a sample as "name=value" pairs (empty when none are recorded).
  std::vector<std::pair<std::string, float>> attributes(const SampleRef& sample) const;
  const float* positions(const SampleRef& sample) const;  // throws for an unknown sample
  std::vector<float> code(const SampleRef& sample);       // the network's code

  // Shows the sample's ground truth and reconstructions and loads its code into the sliders (undoable).
  void select(const SampleRef& sample);
  void clearSelection();
  // New weights of the same model: the selection is encoded again (its code into the sliders, with no undo
  // step), or dropped when its split no longer has it.
  void encodeSelectionAgain();
  const std::optional<SampleRef>& selected() const { return selected_; }
  // The selection's network and PCA reconstructions (PCA: empty without a PCA baseline) and its code, which
  // the sliders hold until they are edited.
  const std::vector<float>& selectedNetwork() const { return selectedNetwork_; }
  const std::vector<float>& selectedPca() const { return selectedPca_; }
  const std::vector<float>& selectedCode() const { return selectedCode_; }
  // Grows with every change of the selection, so that the views know when to look again.
  uint64_t selectionVersion() const { return selectionVersion_; }

  // The split the Dataset section lists.
  SampleSplit shownSplit() const { return shownSplit_; }
  void showSplit(SampleSplit split) { shownSplit_ = split; }

  // The Dataset section: open a dataset (asks for the dialog through browse), the splits, the list, and
  // for the selection its attributes and the buttons that hand it to the interpolation and the analogy.
  void buildUI(ItemLocator& items, LatentOperations& operations, std::optional<BrowsePurpose>& browse,
               std::string& error);

 private:
  const MeshSet* meshSet(SampleSplit split) const;
  void loadSelection(const SampleRef& sample, const std::vector<float>& code);

  const LoadedModel& loaded_;
  LatentEditor& latent_;
  std::optional<Dataset> dataset_;
  std::string datasetName_;
  MeshSet generated_;
  std::optional<SampleRef> selected_;
  std::vector<float> selectedNetwork_, selectedPca_, selectedCode_;
  uint64_t selectionVersion_ = 0;
  SampleSplit shownSplit_ = SampleSplit::Bundled;
};

}  // namespace n3dmm
