#pragma once
// Attribute sliders: directions in the latent space along which one recorded attribute (jaw opening, nose
// bridge, ...) changes, from the model file or fitted on an opened dataset's training codes. They read the
// current code and move it through the latent editor. Their panel is the Attributes section
// (semantic_sliders_panel.cpp).
#include <cstddef>
#include <vector>

#include "model/data/dataset.h"
#include "model/inference/morphable_model.h"
#include "model/latent/semantic_directions.h"
#include "ui/latent_editor.h"

namespace n3dmm {

class ItemLocator;

class SemanticSliders {
 public:
  explicit SemanticSliders(LatentEditor& latent) : latent_(latent) {}

  // The model file's directions; without them, ones fitted on the dataset's training codes when it records
  // attributes; else none. No model: none.
  void refit(MorphableModel* model, const Dataset* dataset);
  const std::vector<SemanticDirection>& directions() const { return directions_; }
  float value(size_t index) const;  // the attribute the current code shows, natural units
  void setValue(size_t index, float value);  // moves the code until it reads value (an edit: commit to undo)

  // The Attributes section: one slider per well-determined direction (all of them on request).
  void buildUI(ItemLocator& items);

 private:
  LatentEditor& latent_;
  std::vector<SemanticDirection> directions_;
  bool showWeak_ = false;  // the panel lists the weakly determined directions too
};

}  // namespace n3dmm
