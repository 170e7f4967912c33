#pragma once
// Text helpers shared by the exporters (internal to model/io).
#include <charconv>
#include <cstdint>
#include <string>

namespace n3dmm::export_text {

// Shortest digits that read back to the identical float (at most 9 significant digits).
inline void appendFloat(std::string& out, float value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

inline void appendInteger(std::string& out, int64_t value) {
  char buffer[24];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

// Text that fits on one comment line: line breaks and other control characters become spaces.
inline std::string oneLine(const std::string& text) {
  std::string line = text;
  for (char& c : line) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  }
  return line;
}

}  // namespace n3dmm::export_text
