// Model section: what is loaded, and the ways to load another (file browser, recent files; drag and drop
// arrives through the app).
#include <imgui.h>

#include "ui/panels.h"

namespace n3dmm {

bool openModelFrom(PanelContext& context, const std::filesystem::path& path) {
  try {
    context.explorer.openModel(path);
  } catch (const std::exception& error) {
    context.error = "Could not open " + path.string() + ":\n" + error.what();
    return false;
  }
  context.settings.addRecentModel(path);
  context.settings.lastDirectory = path.parent_path().string();
  context.requests.frameCamera = true;
  return true;
}

void drawModelPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  if (ImGui::Button("Open model...")) {
    openFileBrowser(context, BrowsePurpose::OpenModel);
  }
  context.items.note("model/open");
  ImGui::SameLine();
  if (ImGui::BeginCombo("##recent", "Recent", ImGuiComboFlags_NoPreview)) {
    if (context.settings.recentModels.empty()) ImGui::TextDisabled("no recent files");
    for (size_t i = 0; i < context.settings.recentModels.size(); ++i) {
      const std::string path = context.settings.recentModels[i];
      if (ImGui::Selectable(path.c_str())) openModelFrom(context, path);
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::TextDisabled("(or drop a file on the window)");
  if (!explorer.hasModel()) {
    ImGui::TextWrapped("No model loaded.");
    return;
  }
  // A fixed label column: stretched columns would resize as wrapped values settle, frame after frame.
  if (ImGui::BeginTable("summary", 2, ImGuiTableFlags_RowBg)) {
    ImGui::TableSetupColumn("label", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("test error").x);
    ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
    for (const auto& [label, value] : explorer.modelSummary()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextDisabled("%s", label.c_str());
      ImGui::TableNextColumn();
      ImGui::TextWrapped("%s", value.c_str());
      if (ImGui::IsItemHovered() && value.size() > 40) ImGui::SetTooltip("%s", value.c_str());
    }
    ImGui::EndTable();
  }
}

}  // namespace n3dmm
