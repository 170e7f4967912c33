// Latent section: one slider per dimension in sigma units of the training codes (per axis, or along the
// principal directions), locks, reset, randomise, undo/redo, copy/paste of the code; and the semantic
// sliders that move the code along fitted attribute directions.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ui/panels.h"

namespace n3dmm {

namespace {

// Beyond this many sigma on a principal direction the code lies outside nearly every training code.
constexpr float kOutsideTrainingSigmas = 3.0f;

void drawCodeDistance(PanelContext& context) {
  const Explorer::CodeDistance distance = context.explorer.codeDistance();
  ImGui::TextWrapped("%.2f sigma from the training mean (Mahalanobis; about %.1f is typical)", distance.mahalanobis,
                     std::sqrt(static_cast<float>(context.explorer.latentSize())));
  context.items.note("latent/distance");
  if (std::fabs(distance.furthestSigma) > kOutsideTrainingSigmas) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.85f, 0.45f, 0.0f, 1.0f));
    ImGui::TextWrapped("Outside the training codes: principal direction pc %d is at %+.1f sigma",
                       distance.furthestPrincipal, distance.furthestSigma);
    ImGui::PopStyleColor();
    context.items.note("latent/outside-training");
  }
}

}  // namespace

void drawLatentPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  if (!explorer.hasModel()) return;
  int basis = explorer.sliderBasis() == SliderBasis::Axes ? 0 : 1;
  if (ImGui::RadioButton("latent axes", &basis, 0)) explorer.setSliderBasis(SliderBasis::Axes);
  context.items.note("latent/basis/axes");
  ImGui::SameLine();
  if (ImGui::RadioButton("principal directions", &basis, 1)) explorer.setSliderBasis(SliderBasis::Principal);
  context.items.note("latent/basis/principal");
  float range = explorer.sliderRange();
  ImGui::SetNextItemWidth(120);
  if (ImGui::DragFloat("range (sigma)", &range, 0.05f, 0.5f, 10.0f, "+-%.1f")) explorer.setSliderRange(range);

  if (ImGui::Button("Reset to mean")) explorer.resetToMean();
  context.items.note("latent/reset");
  ImGui::SameLine();
  if (ImGui::Button("Randomise")) explorer.randomiseSliders();
  context.items.note("latent/randomise");
  ImGui::SameLine();
  ImGui::BeginDisabled(!explorer.canUndo());
  if (ImGui::Button("Undo")) explorer.undo();
  ImGui::EndDisabled();
  context.items.note("latent/undo");
  ImGui::SameLine();
  ImGui::BeginDisabled(!explorer.canRedo());
  if (ImGui::Button("Redo")) explorer.redo();
  ImGui::EndDisabled();
  context.items.note("latent/redo");
  ImGui::SameLine();
  if (ImGui::Button("Copy z")) ImGui::SetClipboardText(explorer.codeText().c_str());
  context.items.note("latent/copy");
  ImGui::SameLine();
  if (ImGui::Button("Paste z")) {
    const char* text = ImGui::GetClipboardText();
    try {
      explorer.setCodeText(text ? text : "");
    } catch (const std::exception& error) {
      context.error = std::string("Could not paste the latent code:\n") + error.what();
    }
  }
  context.items.note("latent/paste");

  const bool principal = explorer.sliderBasis() == SliderBasis::Principal;
  const float limit = explorer.sliderRange();
  for (int i = 0; i < explorer.latentSize(); ++i) {
    ImGui::PushID(i);
    bool locked = explorer.isLocked(i);
    if (ImGui::Checkbox("##lock", &locked)) explorer.setLocked(i, locked);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("lock: reset and randomise leave this slider alone");
    context.items.note("latent/lock/" + std::to_string(i));
    ImGui::SameLine();
    float value = explorer.sliderValue(i);
    char label[32];
    std::snprintf(label, sizeof label, principal ? "pc %d" : "z %d", i);
    ImGui::SetNextItemWidth(-60);
    if (ImGui::SliderFloat(label, &value, -limit, limit, "%+.2f sigma")) explorer.setSliderValue(i, value);
    context.items.note("latent/slider/" + std::to_string(i));
    if (ImGui::IsItemDeactivatedAfterEdit()) explorer.commitEdit();
    ImGui::PopID();
  }
  drawCodeDistance(context);
}

void drawSemanticPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  if (!explorer.hasModel()) return;
  const auto& directions = explorer.semanticDirections();
  if (directions.empty()) {
    ImGui::TextWrapped(
        "No attribute directions: the model file has none and no dataset with recorded attributes is open. "
        "Open the training dataset (Dataset section) to fit them.");
    return;
  }
  static bool showWeak = false;
  ImGui::Checkbox("show weakly determined directions", &showWeak);
  for (size_t i = 0; i < directions.size(); ++i) {
    const SemanticDirection& direction = directions[i];
    if (!showWeak && direction.r2 < 0.2f) continue;
    const float span = std::max(1e-3f, direction.high - direction.low);
    float value = explorer.semanticValue(i);
    ImGui::PushID(static_cast<int>(i));
    ImGui::SetNextItemWidth(-150);
    if (ImGui::SliderFloat(direction.name.c_str(), &value, direction.low - kAttributeSliderMargin * span,
                           direction.high + kAttributeSliderMargin * span, "%.2f")) {
      explorer.setSemanticValue(i, value);
    }
    context.items.note("semantic/" + direction.name);
    if (ImGui::IsItemDeactivatedAfterEdit()) explorer.commitEdit();
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("training range %.2f .. %.2f, mean %.2f; fit R^2 %.2f", direction.low, direction.high,
                        direction.mean, direction.r2);
    }
    ImGui::PopID();
  }
}

}  // namespace n3dmm
