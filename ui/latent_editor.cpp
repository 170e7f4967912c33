#include "ui/latent_editor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace n3dmm {

void LatentEditor::reset(LatentGaussian gaussian) {
  gaussian_ = std::move(gaussian);
  code_ = gaussian_.mean;
  locked_.assign(code_.size(), 0);
  history_.reset(code_);
  codeChanged();
}

void LatentEditor::keepSlidersUnder(LatentGaussian gaussian) {
  const std::vector<float> sliders = slidersFromCode(code_);
  gaussian_ = std::move(gaussian);
  code_ = codeFromSliders(sliders);
  codeChanged();
}

void LatentEditor::setCode(const std::vector<float>& code, bool recordUndo) {
  if (static_cast<int>(code.size()) != size()) {
    throw std::runtime_error("latent code: expected " + std::to_string(size()) + " values, found " +
                             std::to_string(code.size()));
  }
  for (float value : code) {
    if (!std::isfinite(value)) throw std::runtime_error("latent code: values must be finite");
  }
  code_ = code;
  if (recordUndo) history_.record(code_);
  codeChanged();
}

void LatentEditor::editCode(std::vector<float> code) {
  code_ = std::move(code);
  codeChanged();
}

void LatentEditor::setSliderRange(float sigmas) {
  sliderRange_ = std::clamp(sigmas, 0.5f, 10.0f);
}

std::vector<float> LatentEditor::slidersFromCode(const std::vector<float>& code) const {
  return basis_ == SliderBasis::Axes ? gaussian_.axisSigmasFromCode(code) : gaussian_.principalSigmasFromCode(code);
}

std::vector<float> LatentEditor::codeFromSliders(const std::vector<float>& sliders) const {
  return basis_ == SliderBasis::Axes ? gaussian_.codeFromAxisSigmas(sliders)
                                     : gaussian_.codeFromPrincipalSigmas(sliders);
}

float LatentEditor::sliderValue(int index) const {
  if (index < 0 || index >= size()) return 0.0f;
  return slidersFromCode(code_)[static_cast<size_t>(index)];
}

LatentEditor::CodeDistance LatentEditor::codeDistance() const {
  CodeDistance distance;
  if (code_.empty()) return distance;
  const std::vector<float> principal = gaussian_.principalSigmasFromCode(code_);
  double squares = 0;
  for (size_t k = 0; k < principal.size(); ++k) {
    squares += static_cast<double>(principal[k]) * principal[k];
    if (std::fabs(principal[k]) > std::fabs(distance.furthestSigma)) {
      distance.furthestPrincipal = static_cast<int>(k);
      distance.furthestSigma = principal[k];
    }
  }
  distance.mahalanobis = static_cast<float>(std::sqrt(squares));
  return distance;
}

void LatentEditor::setSliderValue(int index, float sigmas) {
  if (index < 0 || index >= size() || !std::isfinite(sigmas)) return;
  std::vector<float> sliders = slidersFromCode(code_);
  sliders[static_cast<size_t>(index)] = sigmas;
  code_ = codeFromSliders(sliders);
  codeChanged();
}

bool LatentEditor::isLocked(int index) const {
  return index >= 0 && index < size() && locked_[static_cast<size_t>(index)] != 0;
}

void LatentEditor::setLocked(int index, bool locked) {
  if (index >= 0 && index < size()) locked_[static_cast<size_t>(index)] = locked ? 1 : 0;
}

void LatentEditor::resetToMean() {
  if (code_.empty()) return;
  std::vector<float> sliders = slidersFromCode(code_);
  for (size_t i = 0; i < sliders.size(); ++i) {
    if (!locked_[i]) sliders[i] = 0.0f;
  }
  setCode(codeFromSliders(sliders));
}

void LatentEditor::randomiseSliders() {
  if (code_.empty()) return;
  std::vector<float> sliders = slidersFromCode(code_);
  for (size_t i = 0; i < sliders.size(); ++i) {
    if (!locked_[i]) sliders[i] = std::clamp(static_cast<float>(random_.normal()), -sliderRange_, sliderRange_);
  }
  setCode(codeFromSliders(sliders));
}

void LatentEditor::undo() {
  if (!history_.canUndo()) return;
  code_ = history_.undo();
  codeChanged();
}

void LatentEditor::redo() {
  if (!history_.canRedo()) return;
  code_ = history_.redo();
  codeChanged();
}

void LatentEditor::setCodeText(const std::string& text) {
  setCode(parseCode(text, size()));
}

}  // namespace n3dmm
