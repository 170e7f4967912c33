#pragma once
// Colour maps for per-vertex scalar fields (reconstruction-error heatmaps): the perceptually uniform
// matplotlib maps, Google's Turbo and Moreland's diverging cool-warm, shared by the renderer, the explorer
// and the exporters so that a saved file shows the same colours as the screen.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace n3dmm {

enum class ColourMap { Viridis, Turbo, Magma, Inferno, Coolwarm };

// Every map, in declaration order (for menus and for iterating in tests).
const std::vector<ColourMap>& allColourMaps();

// The lower-case name used on the command line and in files: "viridis", "turbo", "magma", "inferno",
// "coolwarm".
const char* colourMapName(ColourMap map);

// The map called name (as colourMapName gives it); throws std::runtime_error listing the valid names.
ColourMap parseColourMap(const std::string& name);

// sRGB colour in [0,1] of the map at t (clamped to [0,1]; NaN gives the map's low end).
std::array<float, 3> colourAt(ColourMap map, float t);

// Maps values linearly from [low, high] to [0, 1] (values outside are clamped; low == high gives 0) and
// writes count RGB triples (sRGB, [0,1]) to rgb.
void colourise(const float* values, size_t count, float low, float high, ColourMap map, float* rgb);

// The exact sRGB transfer function (IEC 61966-2-1) from an encoded component in [0,1] to linear light,
// for glTF COLOR_0, which is linear.
float srgbToLinear(float c);

}  // namespace n3dmm
