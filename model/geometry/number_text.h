#pragma once
// Numbers written into mesh files as text: the shortest digits that read back to the same value.
#include <charconv>
#include <cstdint>
#include <string>

namespace n3dmm::number_text {

// Shortest digits that read back to the identical float (at most 9 significant digits, like %.9g).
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

}  // namespace n3dmm::number_text
