#include "ui/item_locator.h"

namespace n3dmm {

void ItemLocator::note(const std::string& key) {
  // Items clipped away by scrolling have no visible rectangle to aim at.
  if (!ImGui::IsItemVisible()) return;
  items_[key] = ItemRect{ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
}

std::optional<ItemRect> ItemLocator::find(const std::string& key) const {
  const auto found = items_.find(key);
  if (found == items_.end()) return std::nullopt;
  return found->second;
}

}  // namespace n3dmm
