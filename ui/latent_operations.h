#pragma once
// Latent operations: interpolation and extrapolation between two meshes (with playback), the analogy
// A:B::C:D, and sampling from the training codes' Gaussian, the file's mixture, its latent GAN or its GAN
// generator. Each result becomes the current code through the latent editor (undoable); the meshes come
// from the sample library. Its panel is the Operations section (latent_operations_panel.cpp).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "model/inference/mesh_generator.h"
#include "ui/latent_editor.h"
#include "ui/loaded_model.h"
#include "ui/sample_library.h"

namespace n3dmm {

class ItemLocator;

struct InterpolationState {
  std::optional<SampleRef> from, to;
  float alpha = 0.5f;
  bool extrapolate = false;         // the alpha slider spans [-limit, limit] instead of [0, 1]
  float extrapolationLimit = 2.0f;
  bool playing = false;
  float secondsPerCycle = 4.0f;
};

struct AnalogyState {
  std::optional<SampleRef> a, b, c;
};

class LatentOperations {
 public:
  LatentOperations(const LoadedModel& loaded, LatentEditor& latent, SampleLibrary& samples)
      : loaded_(loaded), latent_(latent), samples_(samples) {}

  // The model's GAN generator (none when the file has none), built by whoever replaced the model.
  void setGenerator(std::shared_ptr<MeshGenerator> generator) { generator_ = std::move(generator); }
  // The meshes chosen for the interpolation and the analogy, and the interpolation's settings, back to
  // their defaults (a new model's meshes are others).
  void forgetChoices();

  InterpolationState& interpolation() { return interpolation_; }
  const InterpolationState& interpolation() const { return interpolation_; }
  void setInterpolationAlpha(float alpha, bool recordUndo);  // needs both ends chosen
  void advanceInterpolation(double seconds);  // while playing: ping-pong over [0, 1]
  AnalogyState& analogy() { return analogy_; }
  void applyAnalogy();  // needs A, B and C
  // The mesh a pending operation would need but lacks, for the UI (empty when ready).
  std::string interpolationMissing() const;
  std::string analogyMissing() const;

  void sampleFromPrior(float truncation = 1.0f);
  // A code drawn from the file's Gaussian mixture of the training codes (when it has one), into the sliders.
  int64_t mixtureComponents() const;  // 0: the file has no mixture
  void sampleFromMixture(float truncation = 1.0f);
  // A code from the file's latent GAN on the training codes (when it has one), into the sliders.
  bool hasLatentGan() const;
  void sampleFromLatentGan(float truncation = 1.0f);
  // GAN samples: the file's generator draws a mesh from its prior (scaled by truncation); it joins the
  // Generated split and is selected, so its code (the encoder's) goes into the sliders.
  bool hasGenerator() const { return generator_ != nullptr; }
  void sampleFromGenerator(float truncation = 1.0f);

  // The Operations section: the interpolation with playback, the analogy and the samplers. A GAN sample that
  // fails sets error.
  void buildUI(ItemLocator& items, std::string& error);

 private:
  std::string slotText(const std::optional<SampleRef>& sample) const;
  void drawInterpolation(ItemLocator& items);
  void drawAnalogy(ItemLocator& items);
  void drawSampling(ItemLocator& items, std::string& error);

  const LoadedModel& loaded_;
  LatentEditor& latent_;
  SampleLibrary& samples_;
  std::shared_ptr<MeshGenerator> generator_;
  uint64_t generatorSeed_ = 1;
  InterpolationState interpolation_;
  AnalogyState analogy_;
  bool playForward_ = true;
  float samplingTruncation_ = 1.0f;  // the samplers' truncation, as the panel's slider sets it
};

}  // namespace n3dmm
