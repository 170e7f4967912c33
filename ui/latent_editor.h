#pragma once
// The latent editor: the current code, which every other part reads and writes through it (sliders,
// attribute sliders, interpolation, analogy, sampling), the sliders over it in sigma units of the training
// codes' Gaussian, their locks, undo and redo, and the code as text. Its panel is the Latent section
// (latent_editor_panel.cpp); the rest has no ImGui, so tests drive it directly.
#include <cstdint>
#include <string>
#include <vector>

#include "model/core/random.h"
#include "model/inference/latent_space.h"
#include "ui/latent_history.h"

namespace n3dmm {

class ItemLocator;

enum class SliderBasis { Axes, Principal };

class LatentEditor {
 public:
  // A new model's training codes: the code goes to their mean; locks and undo start again.
  void reset(LatentGaussian gaussian);
  // A newer version of the same model (a training snapshot): each slider keeps its place in sigma units.
  void keepSlidersUnder(LatentGaussian gaussian);
  // Undo starts again from the current code (earlier codes belong to earlier weights).
  void restartHistory() { history_.reset(code_); }

  const LatentGaussian& gaussian() const { return gaussian_; }
  int size() const { return static_cast<int>(code_.size()); }  // the latent size; 0 without a model
  const std::vector<float>& code() const { return code_; }
  // Grows with every change of the code, so that the parts showing it know when to look again.
  uint64_t codeVersion() const { return codeVersion_; }
  void setCode(const std::vector<float>& code, bool recordUndo = true);  // throws for a wrong size
  // The code during another part's edit (an attribute slider's drag); commitEdit() records the finished edit.
  void editCode(std::vector<float> code);
  // One random stream for the sliders and every sampler, so that a session's draws follow from one seed.
  Random& random() { return random_; }

  SliderBasis sliderBasis() const { return basis_; }
  void setSliderBasis(SliderBasis basis) { basis_ = basis; }
  float sliderRange() const { return sliderRange_; }
  void setSliderRange(float sigmas);  // clamped to [0.5, 10]
  float sliderValue(int index) const;  // sigma units, in the current basis
  // Moves one slider during a drag; commitEdit() records the finished edit for undo.
  void setSliderValue(int index, float sigmas);
  void commitEdit() { history_.record(code_); }
  bool isLocked(int index) const;
  void setLocked(int index, bool locked);
  void resetToMean();       // unlocked sliders to 0
  void randomiseSliders();  // unlocked sliders drawn from N(0, 1), clamped to the range
  void undo();
  void redo();
  bool canUndo() const { return history_.canUndo(); }
  bool canRedo() const { return history_.canRedo(); }

  // Where the code sits in the training codes' Gaussian: its Mahalanobis distance from the mean and the
  // principal coordinate furthest out (sigma units, signed). Sliders along the axes can combine into a code
  // far outside the training distribution that no single slider shows.
  struct CodeDistance {
    float mahalanobis = 0;
    int furthestPrincipal = 0;
    float furthestSigma = 0;
  };
  CodeDistance codeDistance() const;
  // The code as text, and back (throws std::runtime_error naming the problem; the code stays).
  std::string codeText() const { return formatCode(code_); }
  void setCodeText(const std::string& text);

  // The Latent section: basis, range, reset, randomise, undo, copy and paste, one slider and lock per
  // dimension, and the code's distance from the training codes. A paste that fails sets error.
  void buildUI(ItemLocator& items, std::string& error);

 private:
  std::vector<float> slidersFromCode(const std::vector<float>& code) const;
  std::vector<float> codeFromSliders(const std::vector<float>& sliders) const;
  void codeChanged() { ++codeVersion_; }

  LatentGaussian gaussian_;
  std::vector<float> code_;
  uint64_t codeVersion_ = 0;
  std::vector<char> locked_;
  SliderBasis basis_ = SliderBasis::Axes;
  float sliderRange_ = 3.0f;
  LatentHistory history_;
  Random random_{0x5eed};
};

}  // namespace n3dmm
