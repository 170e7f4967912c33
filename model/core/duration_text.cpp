#include "model/core/duration_text.h"

#include <cmath>
#include <cstdio>

namespace n3dmm {

std::string durationText(double seconds) {
  if (!(seconds > 0) || !std::isfinite(seconds)) return "-";
  const long long total = std::llround(seconds);
  char text[48];
  if (total >= 3600) {
    std::snprintf(text, sizeof text, "%lldh%02lldm", total / 3600, (total / 60) % 60);
  } else {
    std::snprintf(text, sizeof text, "%lldm%02llds", total / 60, total % 60);
  }
  return text;
}

}  // namespace n3dmm
