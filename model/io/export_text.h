#pragma once
// Text helpers shared by the exporters (internal to model/io).
#include <string>

#include "model/geometry/number_text.h"

namespace n3dmm::export_text {

using number_text::appendFloat;
using number_text::appendInteger;

// Text that fits on one comment line: line breaks and other control characters become spaces.
inline std::string oneLine(const std::string& text) {
  std::string line = text;
  for (char& c : line) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  }
  return line;
}

}  // namespace n3dmm::export_text
