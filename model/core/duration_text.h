#pragma once
// A duration as people read it in a progress line: "1h02m", "3m05s"; "-" while there is none to show.
#include <string>

namespace n3dmm {

// Rounded to the second; hours and minutes from an hour up, else minutes and seconds. Zero, negative and
// non-finite values (an estimate not made yet) give "-".
std::string durationText(double seconds);

}  // namespace n3dmm
