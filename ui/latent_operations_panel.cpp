// Operations section: interpolation and extrapolation between two meshes (with playback), the analogy
// A:B::C:D, and sampling from the training codes' Gaussian or the file's GAN generator. Every result
// becomes the current code, so the sliders show it and undo takes it back.
#include <imgui.h>

#include <string>

#include "ui/item_locator.h"
#include "ui/latent_operations.h"

namespace n3dmm {

std::string LatentOperations::slotText(const std::optional<SampleRef>& sample) const {
  return sample ? samples_.label(*sample) : std::string("(pick a mesh in the Dataset section)");
}

void LatentOperations::drawInterpolation(ItemLocator& items) {
  InterpolationState& interpolation = interpolation_;
  ImGui::TextUnformatted("Interpolation");
  ImGui::Text("from: %s", slotText(interpolation.from).c_str());
  ImGui::Text("to:   %s", slotText(interpolation.to).c_str());
  const std::string missing = interpolationMissing();
  ImGui::BeginDisabled(!missing.empty());
  ImGui::Checkbox("extrapolate", &interpolation.extrapolate);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80);
  ImGui::DragFloat("limit", &interpolation.extrapolationLimit, 0.05f, 1.0f, 10.0f, "+-%.1f");
  float alpha = interpolation.alpha;
  const float low = interpolation.extrapolate ? -interpolation.extrapolationLimit : 0.0f;
  const float high = interpolation.extrapolate ? interpolation.extrapolationLimit : 1.0f;
  ImGui::SetNextItemWidth(-60);
  if (ImGui::SliderFloat("alpha", &alpha, low, high, "%.3f")) setInterpolationAlpha(alpha, false);
  items.note("operations/alpha");
  if (ImGui::IsItemDeactivatedAfterEdit()) latent_.commitEdit();
  if (ImGui::Button(interpolation.playing ? "Pause" : "Play")) {
    interpolation.playing = !interpolation.playing;
    if (!interpolation.playing) latent_.commitEdit();
  }
  items.note("operations/play");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  ImGui::DragFloat("seconds per sweep", &interpolation.secondsPerCycle, 0.05f, 0.5f, 60.0f, "%.1f");
  ImGui::EndDisabled();
  if (!missing.empty()) ImGui::TextDisabled("%s", missing.c_str());
}

void LatentOperations::drawAnalogy(ItemLocator& items) {
  ImGui::TextUnformatted("Analogy A : B :: C : D   (D = C + B - A)");
  ImGui::Text("A: %s", slotText(analogy_.a).c_str());
  ImGui::Text("B: %s", slotText(analogy_.b).c_str());
  ImGui::Text("C: %s", slotText(analogy_.c).c_str());
  const std::string missing = analogyMissing();
  ImGui::BeginDisabled(!missing.empty());
  if (ImGui::Button("Show D")) applyAnalogy();
  items.note("operations/analogy");
  ImGui::EndDisabled();
  if (!missing.empty()) {
    ImGui::SameLine();
    ImGui::TextDisabled("%s", missing.c_str());
  }
}

void LatentOperations::drawSampling(ItemLocator& items, std::string& error) {
  ImGui::TextUnformatted("Sampling");
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("truncation", &samplingTruncation_, 0.1f, 2.0f, "%.2f");
  if (ImGui::Button("Sample the latent Gaussian")) sampleFromPrior(samplingTruncation_);
  items.note("operations/sample");
  if (const int64_t components = mixtureComponents(); components > 0) {
    ImGui::SameLine();
    const std::string label = "Sample the mixture (" + std::to_string(components) + ")";
    if (ImGui::Button(label.c_str())) sampleFromMixture(samplingTruncation_);
    items.note("operations/sample-mixture");
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("A Gaussian mixture of %lld components fitted to the training codes",
                        static_cast<long long>(components));
    }
  }
  // The generators' buttons on a row of their own: four do not fit the panel's width.
  if (hasLatentGan()) {
    if (ImGui::Button("Sample the latent GAN")) sampleFromLatentGan(samplingTruncation_);
    items.note("operations/sample-latent-gan");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("A WGAN-GP generator trained on the training codes");
  }
  if (hasGenerator()) {
    if (hasLatentGan()) ImGui::SameLine();
    if (ImGui::Button("Sample the GAN")) {
      try {
        sampleFromGenerator(samplingTruncation_);
        samples_.showSplit(SampleSplit::Generated);
      } catch (const std::exception& failure) {
        error = std::string("Could not sample the GAN:\n") + failure.what();
      }
    }
    items.note("operations/sample-gan");
    ImGui::TextDisabled("GAN samples join the Dataset list as \"generated\"");
  }
}

void LatentOperations::buildUI(ItemLocator& items, std::string& error) {
  drawInterpolation(items);
  ImGui::Separator();
  drawAnalogy(items);
  ImGui::Separator();
  drawSampling(items, error);
}

}  // namespace n3dmm
