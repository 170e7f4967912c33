#pragma once
// Where the last frame drew the widgets that matter (sliders, buttons, list entries), by a stable key such
// as "latent/slider/3". Tests and scripted runs aim injected mouse events at them; the panels note each
// item right after drawing it.
#include <map>
#include <optional>
#include <string>

#include <imgui.h>

namespace n3dmm {

struct ItemRect {
  ImVec2 min, max;
  ImVec2 centre() const { return {0.5f * (min.x + max.x), 0.5f * (min.y + max.y)}; }
};

class ItemLocator {
 public:
  void beginFrame() { items_.clear(); }
  // Records ImGui's last item (the widget just drawn) under key.
  void note(const std::string& key);
  // Records something drawn outside ImGui's widgets (an overlay's text) under key.
  void noteRect(const std::string& key, const ItemRect& rect) { items_[key] = rect; }
  std::optional<ItemRect> find(const std::string& key) const;
  const std::map<std::string, ItemRect>& items() const { return items_; }

 private:
  std::map<std::string, ItemRect> items_;
};

}  // namespace n3dmm
