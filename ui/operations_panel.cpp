// Operations section: interpolation and extrapolation between two meshes (with playback), the analogy
// A:B::C:D, and sampling from the training codes' Gaussian or the file's GAN generator. Every result becomes the current code, so the
// sliders show it and undo takes it back.
#include <imgui.h>

#include <string>

#include "ui/panels.h"

namespace n3dmm {
namespace {

std::string slotText(const Explorer& explorer, const std::optional<SampleRef>& sample) {
  return sample ? explorer.sampleLabel(*sample) : std::string("(pick a mesh in the Dataset section)");
}

}  // namespace

void drawOperationsPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  if (!explorer.hasModel()) return;
  InterpolationState& interpolation = explorer.interpolation();
  ImGui::TextUnformatted("Interpolation");
  ImGui::Text("from: %s", slotText(explorer, interpolation.from).c_str());
  ImGui::Text("to:   %s", slotText(explorer, interpolation.to).c_str());
  const std::string missing = explorer.interpolationMissing();
  ImGui::BeginDisabled(!missing.empty());
  ImGui::Checkbox("extrapolate", &interpolation.extrapolate);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80);
  ImGui::DragFloat("limit", &interpolation.extrapolationLimit, 0.05f, 1.0f, 10.0f, "+-%.1f");
  float alpha = interpolation.alpha;
  const float low = interpolation.extrapolate ? -interpolation.extrapolationLimit : 0.0f;
  const float high = interpolation.extrapolate ? interpolation.extrapolationLimit : 1.0f;
  ImGui::SetNextItemWidth(-60);
  if (ImGui::SliderFloat("alpha", &alpha, low, high, "%.3f")) explorer.setInterpolationAlpha(alpha, false);
  context.items.note("operations/alpha");
  if (ImGui::IsItemDeactivatedAfterEdit()) explorer.commitEdit();
  if (ImGui::Button(interpolation.playing ? "Pause" : "Play")) {
    interpolation.playing = !interpolation.playing;
    if (!interpolation.playing) explorer.commitEdit();
  }
  context.items.note("operations/play");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  ImGui::DragFloat("seconds per sweep", &interpolation.secondsPerCycle, 0.05f, 0.5f, 60.0f, "%.1f");
  ImGui::EndDisabled();
  if (!missing.empty()) ImGui::TextDisabled("%s", missing.c_str());

  ImGui::Separator();
  AnalogyState& analogy = explorer.analogy();
  ImGui::TextUnformatted("Analogy A : B :: C : D   (D = C + B - A)");
  ImGui::Text("A: %s", slotText(explorer, analogy.a).c_str());
  ImGui::Text("B: %s", slotText(explorer, analogy.b).c_str());
  ImGui::Text("C: %s", slotText(explorer, analogy.c).c_str());
  const std::string analogyMissing = explorer.analogyMissing();
  ImGui::BeginDisabled(!analogyMissing.empty());
  if (ImGui::Button("Show D")) explorer.applyAnalogy();
  context.items.note("operations/analogy");
  ImGui::EndDisabled();
  if (!analogyMissing.empty()) {
    ImGui::SameLine();
    ImGui::TextDisabled("%s", analogyMissing.c_str());
  }

  ImGui::Separator();
  float& truncation = context.state.samplingTruncation;
  ImGui::TextUnformatted("Sampling");
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("truncation", &truncation, 0.1f, 2.0f, "%.2f");
  if (ImGui::Button("Sample the latent Gaussian")) explorer.sampleFromPrior(truncation);
  context.items.note("operations/sample");
  if (const int64_t components = explorer.mixtureComponents(); components > 0) {
    ImGui::SameLine();
    const std::string label = "Sample the mixture (" + std::to_string(components) + ")";
    if (ImGui::Button(label.c_str())) explorer.sampleFromMixture(truncation);
    context.items.note("operations/sample-mixture");
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("A Gaussian mixture of %lld components fitted to the training codes",
                        static_cast<long long>(components));
    }
  }
  // The generators' buttons on a row of their own: four do not fit the panel's width.
  if (explorer.hasLatentGan()) {
    if (ImGui::Button("Sample the latent GAN")) explorer.sampleFromLatentGan(truncation);
    context.items.note("operations/sample-latent-gan");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("A WGAN-GP generator trained on the training codes");
  }
  if (explorer.hasGenerator()) {
    if (explorer.hasLatentGan()) ImGui::SameLine();
    if (ImGui::Button("Sample the GAN")) {
      try {
        explorer.sampleFromGenerator(truncation);
        context.state.shownSplit = SampleSplit::Generated;
      } catch (const std::exception& error) {
        context.error = std::string("Could not sample the GAN:\n") + error.what();
      }
    }
    context.items.note("operations/sample-gan");
    ImGui::TextDisabled("GAN samples join the Dataset list as \"generated\"");
  }
}

}  // namespace n3dmm
