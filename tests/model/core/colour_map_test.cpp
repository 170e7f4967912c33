#include "model/core/colour_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

// Entries of the full published 256-entry tables (matplotlib's _cm_listed.py for viridis, magma and
// inferno; Google's Turbo lookup table). Index 64 and the pair 127/128 are not among the samples the
// implementation stores, so they test its interpolation too.
struct Reference {
  ColourMap map;
  std::array<float, 3> first, at64, at127, at128, last;
};
const Reference kReferences[] = {
    {ColourMap::Viridis, {0.267004f, 0.004874f, 0.329415f}, {0.229739f, 0.322361f, 0.545706f},
     {0.128729f, 0.563265f, 0.551229f}, {0.127568f, 0.566949f, 0.550556f}, {0.993248f, 0.906157f, 0.143936f}},
    {ColourMap::Magma, {0.001462f, 0.000466f, 0.013866f}, {0.316654f, 0.071690f, 0.485380f},
     {0.709962f, 0.212797f, 0.477201f}, {0.716387f, 0.214982f, 0.475290f}, {0.987053f, 0.991438f, 0.749504f}},
    {ColourMap::Inferno, {0.001462f, 0.000466f, 0.013866f}, {0.341500f, 0.062325f, 0.429425f},
     {0.729909f, 0.212759f, 0.333861f}, {0.735683f, 0.215906f, 0.330245f}, {0.988362f, 0.998364f, 0.644924f}},
    {ColourMap::Turbo, {0.18995f, 0.07176f, 0.23217f}, {0.15844f, 0.73551f, 0.92305f},
     {0.63323f, 0.99195f, 0.23937f}, {0.64362f, 0.98999f, 0.23356f}, {0.47960f, 0.01583f, 0.01055f}},
};

constexpr float kTolerance = 1.0f / 255.0f;

void expectColour(const std::array<float, 3>& actual, const std::array<float, 3>& expected, float tolerance,
                  const std::string& what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(actual[c], expected[c], tolerance) << what << " channel " << c;
}

std::array<float, 3> average(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}

// CIE L* of an sRGB colour (D65, relative luminance from the linear components).
float lightness(const std::array<float, 3>& rgb) {
  float y = 0.2126f * srgbToLinear(rgb[0]) + 0.7152f * srgbToLinear(rgb[1]) + 0.0722f * srgbToLinear(rgb[2]);
  float delta = 6.0f / 29.0f;
  float f = y > delta * delta * delta ? std::cbrt(y) : y / (3 * delta * delta) + 4.0f / 29.0f;
  return 116.0f * f - 16.0f;
}

TEST(ColourMapTest, MatchesPublishedTablesAtEndpointsAndInBetween) {
  for (const Reference& reference : kReferences) {
    std::string name = colourMapName(reference.map);
    expectColour(colourAt(reference.map, 0.0f), reference.first, 1e-6f, name + " at 0");
    expectColour(colourAt(reference.map, 1.0f), reference.last, 1e-6f, name + " at 1");
    expectColour(colourAt(reference.map, 64.0f / 255.0f), reference.at64, kTolerance, name + " at 64/255");
    expectColour(colourAt(reference.map, 0.5f), average(reference.at127, reference.at128), kTolerance,
                 name + " at 0.5");
  }
}

TEST(ColourMapTest, CoolWarmFollowsMorelandsDivergingMap) {
  // Moreland (2009): blue (59, 76, 192) through light grey (221, 221, 221) to red (180, 4, 38).
  float tolerance = 1.0f / 255.0f;
  expectColour(colourAt(ColourMap::Coolwarm, 0.0f), {59 / 255.0f, 76 / 255.0f, 192 / 255.0f}, tolerance, "0");
  expectColour(colourAt(ColourMap::Coolwarm, 0.5f), {221 / 255.0f, 221 / 255.0f, 221 / 255.0f}, tolerance,
               "0.5");
  expectColour(colourAt(ColourMap::Coolwarm, 1.0f), {180 / 255.0f, 4 / 255.0f, 38 / 255.0f}, tolerance, "1");
  // Diverging: the ends are darker than the middle.
  float middle = lightness(colourAt(ColourMap::Coolwarm, 0.5f));
  EXPECT_LT(lightness(colourAt(ColourMap::Coolwarm, 0.1f)), middle);
  EXPECT_LT(lightness(colourAt(ColourMap::Coolwarm, 0.9f)), middle);
}

TEST(ColourMapTest, SequentialMapsGrowStrictlyLighter) {
  for (ColourMap map : {ColourMap::Viridis, ColourMap::Magma, ColourMap::Inferno}) {
    float previous = lightness(colourAt(map, 0.0f));
    for (int i = 1; i <= 512; ++i) {
      float current = lightness(colourAt(map, static_cast<float>(i) / 512.0f));
      ASSERT_GT(current, previous) << colourMapName(map) << " at " << i << "/512";
      previous = current;
    }
  }
}

TEST(ColourMapTest, ClampsOutOfRangeAndMapsNaNToTheLowEnd) {
  float nan = std::numeric_limits<float>::quiet_NaN();
  float inf = std::numeric_limits<float>::infinity();
  for (ColourMap map : allColourMaps()) {
    std::string name = colourMapName(map);
    expectColour(colourAt(map, -3.0f), colourAt(map, 0.0f), 0.0f, name + " below");
    expectColour(colourAt(map, -inf), colourAt(map, 0.0f), 0.0f, name + " -inf");
    expectColour(colourAt(map, 7.0f), colourAt(map, 1.0f), 0.0f, name + " above");
    expectColour(colourAt(map, inf), colourAt(map, 1.0f), 0.0f, name + " +inf");
    expectColour(colourAt(map, nan), colourAt(map, 0.0f), 0.0f, name + " NaN");
    for (int i = 0; i <= 100; ++i) {
      std::array<float, 3> c = colourAt(map, static_cast<float>(i) / 100.0f);
      for (float component : c) {
        EXPECT_GE(component, 0.0f) << name;
        EXPECT_LE(component, 1.0f) << name;
      }
    }
  }
}

TEST(ColourMapTest, ColouriseMapsTheRangeLinearly) {
  const float values[] = {2.0f, 4.0f, 6.0f, 1.0f, 9.0f, std::numeric_limits<float>::quiet_NaN()};
  float rgb[18];
  colourise(values, 6, 2.0f, 6.0f, ColourMap::Turbo, rgb);
  const float expectedT[] = {0.0f, 0.5f, 1.0f, 0.0f, 1.0f, 0.0f};
  for (int i = 0; i < 6; ++i) {
    std::array<float, 3> expected = colourAt(ColourMap::Turbo, expectedT[i]);
    expectColour({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]}, expected, 1e-6f, "value " + std::to_string(i));
  }
  // An empty range (every vertex has the same error) gives the low end instead of dividing by zero.
  colourise(values, 3, 5.0f, 5.0f, ColourMap::Viridis, rgb);
  for (int i = 0; i < 3; ++i) {
    expectColour({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]}, colourAt(ColourMap::Viridis, 0.0f), 0.0f,
                 "flat range " + std::to_string(i));
  }
}

TEST(ColourMapTest, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  ASSERT_EQ(allColourMaps().size(), 5u);
  const char* expected[] = {"viridis", "turbo", "magma", "inferno", "coolwarm"};
  for (size_t i = 0; i < allColourMaps().size(); ++i) {
    EXPECT_STREQ(colourMapName(allColourMaps()[i]), expected[i]);
    EXPECT_EQ(parseColourMap(expected[i]), allColourMaps()[i]);
  }
  try {
    parseColourMap("jet");
    FAIL() << "parseColourMap accepted \"jet\"";
  } catch (const std::runtime_error& error) {
    std::string message = error.what();
    EXPECT_NE(message.find("\"jet\""), std::string::npos) << message;
    for (const char* name : expected) EXPECT_NE(message.find(name), std::string::npos) << message;
  }
  EXPECT_THROW(parseColourMap("Viridis"), std::runtime_error);
  EXPECT_THROW(parseColourMap(""), std::runtime_error);
}

TEST(ColourMapTest, SrgbToLinearIsTheStandardTransferFunction) {
  EXPECT_FLOAT_EQ(srgbToLinear(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(0.04f), 0.04f / 12.92f);  // linear toe
  EXPECT_NEAR(srgbToLinear(0.5f), 0.21404114f, 1e-6f);  // ((0.555/1.055)^2.4)
  EXPECT_NEAR(srgbToLinear(188.0f / 255.0f), 0.50288646f, 1e-6f);  // sRGB 188 ~ 50% light
  // Continuous where the two pieces meet.
  EXPECT_NEAR(srgbToLinear(0.04045f), srgbToLinear(0.0404501f), 1e-6f);
}

}  // namespace
}  // namespace n3dmm
