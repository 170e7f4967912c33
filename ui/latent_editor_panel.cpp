// Latent section: one slider per dimension in sigma units of the training codes (per axis, or along the
// principal directions), locks, reset, randomise, undo/redo, copy/paste of the code.
#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "ui/item_locator.h"
#include "ui/latent_editor.h"

namespace n3dmm {
namespace {

// Beyond this many sigma on a principal direction the code lies outside nearly every training code.
constexpr float kOutsideTrainingSigmas = 3.0f;

void drawCodeDistance(const LatentEditor& latent, ItemLocator& items) {
  const LatentEditor::CodeDistance distance = latent.codeDistance();
  ImGui::TextWrapped("%.2f sigma from the training mean (Mahalanobis; about %.1f is typical)", distance.mahalanobis,
                     std::sqrt(static_cast<float>(latent.size())));
  items.note("latent/distance");
  if (std::fabs(distance.furthestSigma) > kOutsideTrainingSigmas) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.85f, 0.45f, 0.0f, 1.0f));
    ImGui::TextWrapped("Outside the training codes: principal direction pc %d is at %+.1f sigma",
                       distance.furthestPrincipal, distance.furthestSigma);
    ImGui::PopStyleColor();
    items.note("latent/outside-training");
  }
}

}  // namespace

void LatentEditor::buildUI(ItemLocator& items, std::string& error) {
  if (code_.empty()) return;
  int basis = basis_ == SliderBasis::Axes ? 0 : 1;
  if (ImGui::RadioButton("latent axes", &basis, 0)) setSliderBasis(SliderBasis::Axes);
  items.note("latent/basis/axes");
  ImGui::SameLine();
  if (ImGui::RadioButton("principal directions", &basis, 1)) setSliderBasis(SliderBasis::Principal);
  items.note("latent/basis/principal");
  float range = sliderRange_;
  ImGui::SetNextItemWidth(120);
  if (ImGui::DragFloat("range (sigma)", &range, 0.05f, 0.5f, 10.0f, "+-%.1f")) setSliderRange(range);

  if (ImGui::Button("Reset to mean")) resetToMean();
  items.note("latent/reset");
  ImGui::SameLine();
  if (ImGui::Button("Randomise")) randomiseSliders();
  items.note("latent/randomise");
  ImGui::SameLine();
  ImGui::BeginDisabled(!canUndo());
  if (ImGui::Button("Undo")) undo();
  ImGui::EndDisabled();
  items.note("latent/undo");
  ImGui::SameLine();
  ImGui::BeginDisabled(!canRedo());
  if (ImGui::Button("Redo")) redo();
  ImGui::EndDisabled();
  items.note("latent/redo");
  ImGui::SameLine();
  if (ImGui::Button("Copy z")) ImGui::SetClipboardText(codeText().c_str());
  items.note("latent/copy");
  ImGui::SameLine();
  if (ImGui::Button("Paste z")) {
    const char* text = ImGui::GetClipboardText();
    try {
      setCodeText(text ? text : "");
    } catch (const std::exception& failure) {
      error = std::string("Could not paste the latent code:\n") + failure.what();
    }
  }
  items.note("latent/paste");

  const bool principal = basis_ == SliderBasis::Principal;
  const float limit = sliderRange_;
  for (int i = 0; i < size(); ++i) {
    ImGui::PushID(i);
    bool locked = isLocked(i);
    if (ImGui::Checkbox("##lock", &locked)) setLocked(i, locked);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("lock: reset and randomise leave this slider alone");
    items.note("latent/lock/" + std::to_string(i));
    ImGui::SameLine();
    float value = sliderValue(i);
    char label[32];
    std::snprintf(label, sizeof label, principal ? "pc %d" : "z %d", i);
    ImGui::SetNextItemWidth(-60);
    if (ImGui::SliderFloat(label, &value, -limit, limit, "%+.2f sigma")) setSliderValue(i, value);
    items.note("latent/slider/" + std::to_string(i));
    if (ImGui::IsItemDeactivatedAfterEdit()) commitEdit();
    ImGui::PopID();
  }
  drawCodeDistance(*this, items);
}

}  // namespace n3dmm
