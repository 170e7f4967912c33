#pragma once
// The model file the explorer shows. Every part of the explorer reads it; only Explorer replaces it.
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "model/inference/morphable_model.h"

namespace n3dmm {

struct LoadedModel {
  std::shared_ptr<MorphableModel> model;  // none until a model is opened
  std::string name;                       // what the interface calls it: the file's name, or a snapshot's
  std::filesystem::path path;             // the file it was read from; empty for a model built elsewhere

  // Architecture, sizes, training data and errors, as label/value lines (none without a model).
  std::vector<std::pair<std::string, std::string>> summary() const;
  // The unit of the data's coordinates (the file's "units" metadata, e.g. "mm"), else "units".
  std::string units() const;
};

}  // namespace n3dmm
