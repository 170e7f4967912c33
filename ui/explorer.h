#pragma once
// The explorer: the model it shows, and the parts that own the rest of its state and draw their own panel
// sections. Explorer replaces the model and the dataset and tells each part what follows from that; the
// parts reach one another explicitly (the operations write codes through the latent editor, the views read
// the sample library). Nothing here includes GL or ImGui: the app turns viewSet().views() into GPU meshes,
// and tests drive every part directly.
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "model/inference/morphable_model.h"
#include "ui/latent_editor.h"
#include "ui/latent_operations.h"
#include "ui/loaded_model.h"
#include "ui/mesh_exporter.h"
#include "ui/sample_library.h"
#include "ui/semantic_sliders.h"
#include "ui/view_set.h"

namespace n3dmm {

class Explorer {
 public:
  Explorer() = default;
  // The parts hold references to one another and to the model.
  Explorer(const Explorer&) = delete;
  Explorer& operator=(const Explorer&) = delete;

  // Loads a model file. On any error throws std::runtime_error and keeps the current model and state.
  void openModel(const std::filesystem::path& path);
  // Takes a model built elsewhere (the trainer's snapshot); keeps the dataset when the topology matches.
  void setModel(std::shared_ptr<MorphableModel> model, const std::string& displayName);
  // A newer version of the shown model (the next snapshot of a training run): when the latent size and
  // topology match, the user's place stays (slider positions in sigma units, locks, the selected mesh,
  // which is encoded again, interpolation and analogy choices) and everything derived from the weights is
  // recomputed; otherwise the same as setModel.
  void updateModel(std::shared_ptr<MorphableModel> model, const std::string& displayName);
  bool hasModel() const { return loaded_.model != nullptr; }
  MorphableModel& model() { return *loaded_.model; }
  const std::string& modelName() const { return loaded_.name; }
  const std::filesystem::path& modelPath() const { return loaded_.path; }
  std::vector<std::pair<std::string, std::string>> modelSummary() const { return loaded_.summary(); }
  std::string units() const { return loaded_.units(); }

  // Opens a dataset of the model's topology (same vertex count and faces); throws and keeps the current one.
  void openDataset(const DatasetSource& source);
  // The same for a dataset read elsewhere (DatasetLoader's thread); name is what the Dataset section shows.
  void adoptDataset(Dataset dataset, const std::string& name);

  LatentEditor& latent() { return latent_; }
  const LatentEditor& latent() const { return latent_; }
  SemanticSliders& semantic() { return semantic_; }
  SampleLibrary& samples() { return samples_; }
  const SampleLibrary& samples() const { return samples_; }
  LatentOperations& operations() { return operations_; }
  const LatentOperations& operations() const { return operations_; }
  ViewSet& viewSet() { return viewSet_; }
  const ViewSet& viewSet() const { return viewSet_; }
  MeshExporter& exporter() { return exporter_; }

 private:
  LoadedModel loaded_;
  LatentEditor latent_;
  SemanticSliders semantic_{latent_};
  SampleLibrary samples_{loaded_, latent_};
  LatentOperations operations_{loaded_, latent_, samples_};
  ViewSet viewSet_{loaded_, latent_, samples_};
  MeshExporter exporter_{loaded_, latent_, samples_, operations_, viewSet_};
};

}  // namespace n3dmm
