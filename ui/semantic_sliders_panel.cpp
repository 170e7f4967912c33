// Attributes section: the semantic sliders that move the code along fitted attribute directions.
#include <imgui.h>

#include <algorithm>

#include "ui/item_locator.h"
#include "ui/semantic_sliders.h"

namespace n3dmm {

void SemanticSliders::buildUI(ItemLocator& items) {
  if (directions_.empty()) {
    ImGui::TextWrapped(
        "No attribute directions: the model file has none and no dataset with recorded attributes is open. "
        "Open the training dataset (Dataset section) to fit them.");
    return;
  }
  ImGui::Checkbox("show weakly determined directions", &showWeak_);
  for (size_t i = 0; i < directions_.size(); ++i) {
    const SemanticDirection& direction = directions_[i];
    if (!showWeak_ && direction.r2 < 0.2f) continue;
    const float span = std::max(1e-3f, direction.high - direction.low);
    float shown = value(i);
    ImGui::PushID(static_cast<int>(i));
    ImGui::SetNextItemWidth(-150);
    if (ImGui::SliderFloat(direction.name.c_str(), &shown, direction.low - kAttributeSliderMargin * span,
                           direction.high + kAttributeSliderMargin * span, "%.2f")) {
      setValue(i, shown);
    }
    items.note("semantic/" + direction.name);
    if (ImGui::IsItemDeactivatedAfterEdit()) latent_.commitEdit();
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("training range %.2f .. %.2f, mean %.2f; fit R^2 %.2f", direction.low, direction.high,
                        direction.mean, direction.r2);
    }
    ImGui::PopID();
  }
}

}  // namespace n3dmm
