#include "model/nn/architecture.h"

#include <sstream>
#include <stdexcept>

namespace n3dmm {
namespace {

std::string joined(const std::vector<int>& values) {
  std::string text;
  for (size_t i = 0; i < values.size(); ++i) text += (i ? "," : "") + std::to_string(values[i]);
  return text;
}

std::vector<int> parsedList(const std::string& key, const std::string& text) {
  std::vector<int> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    size_t used = 0;
    int value = 0;
    try {
      value = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw std::runtime_error("architecture: " + key + ": expected comma-separated integers, got '" + text + "'");
    }
    values.push_back(value);
  }
  return values;
}

void checkRange(const char* field, const std::vector<int>& values, int low, int high) {
  for (int v : values) {
    if (v < low || v > high) {
      throw std::invalid_argument(std::string("architecture: ") + field + " values must be in [" +
                                  std::to_string(low) + ", " + std::to_string(high) + "], got " + std::to_string(v));
    }
  }
}

void checkCount(const char* field, const std::vector<int>& values, size_t expected) {
  if (values.size() != expected) {
    throw std::invalid_argument(std::string("architecture: ") + field + " needs " + std::to_string(expected) +
                                " values, got " + std::to_string(values.size()) + " (" + joined(values) + ")");
  }
}

}  // namespace

Architecture Architecture::fromPreset(const std::string& name, int latentSize) {
  Architecture a;
  a.preset = name;
  a.latentSize = latentSize;
  a.factors = {4, 4, 4, 4};
  a.hops = {1, 1, 1, 1, 1};
  a.dilation = {1, 1, 1, 1, 1};
  if (name == "simple") {
    a.encoderFilters = {16, 16, 16, 32};
    a.decoderFilters = {32, 32, 16, 16, 16};
  } else if (name == "large") {
    a.encoderFilters = {64, 64, 64, 128};
    a.decoderFilters = {128, 64, 64, 64, 64};
  } else if (name == "coma") {
    a.encoderFilters = {16, 16, 16, 32};
    a.decoderFilters = {32, 32, 16, 16, 16};
    a.convolution = "cheb";
    a.chebOrder = 6;
  } else if (name == "dilated") {
    a.encoderFilters = {16, 32, 64, 128};
    a.decoderFilters = {128, 64, 32, 32, 16};
    a.hops = {2, 2, 1, 1, 1};
    a.dilation = {2, 2, 1, 1, 1};
  } else {
    throw std::invalid_argument("unknown architecture preset '" + name + "' (expected simple, large, dilated or coma)");
  }
  a.validate();
  return a;
}

void Architecture::validate() const {
  if (factors.empty()) throw std::invalid_argument("architecture: factors needs at least one level");
  const size_t levels = factors.size();
  checkCount("encoder filters", encoderFilters, levels);
  checkCount("decoder filters", decoderFilters, levels + 1);
  checkCount("hops", hops, levels + 1);
  checkCount("dilation", dilation, levels + 1);
  checkRange("factors", factors, 1, 64);
  checkRange("encoder filters", encoderFilters, 1, 4096);
  checkRange("decoder filters", decoderFilters, 1, 4096);
  checkRange("hops", hops, 1, 8);
  checkRange("dilation", dilation, 1, 8);
  checkRange("latent size", {latentSize}, 1, 4096);
  checkRange("Chebyshev order", {chebOrder}, 1, 20);
  if (convolution != "spiral" && convolution != "cheb") {
    throw std::invalid_argument("architecture: convolution must be spiral or cheb, got '" + convolution + "'");
  }
  if (decoderDummyVertex && convolution != "spiral") {
    throw std::invalid_argument("architecture: the decoder's dummy vertex needs spiral convolutions");
  }
}

std::string Architecture::toText() const {
  std::ostringstream out;
  out << "preset = " << preset << "\n"
      << "factors = " << joined(factors) << "\n"
      << "encoder_filters = " << joined(encoderFilters) << "\n"
      << "decoder_filters = " << joined(decoderFilters) << "\n"
      << "hops = " << joined(hops) << "\n"
      << "dilation = " << joined(dilation) << "\n"
      << "latent_size = " << latentSize << "\n"
      << "convolution = " << convolution << "\n"
      << "cheb_order = " << chebOrder << "\n"
      << "decoder_dummy_vertex = " << (decoderDummyVertex ? 1 : 0) << "\n";
  return out.str();
}

Architecture Architecture::fromText(const std::string& text) {
  std::map<std::string, std::string> values;
  std::stringstream stream(text);
  std::string line;
  while (std::getline(stream, line)) {
    if (line.empty()) continue;
    const size_t equals = line.find(" = ");
    if (equals == std::string::npos) throw std::runtime_error("architecture: malformed line '" + line + "'");
    values[line.substr(0, equals)] = line.substr(equals + 3);
  }
  auto field = [&](const std::string& key) {
    auto found = values.find(key);
    if (found == values.end()) throw std::runtime_error("architecture: missing key '" + key + "'");
    return found->second;
  };
  Architecture a;
  a.preset = field("preset");
  a.factors = parsedList("factors", field("factors"));
  a.encoderFilters = parsedList("encoder_filters", field("encoder_filters"));
  a.decoderFilters = parsedList("decoder_filters", field("decoder_filters"));
  a.hops = parsedList("hops", field("hops"));
  a.dilation = parsedList("dilation", field("dilation"));
  const std::vector<int> latent = parsedList("latent_size", field("latent_size"));
  if (latent.size() != 1) throw std::runtime_error("architecture: latent_size must be one integer");
  a.latentSize = latent[0];
  if (values.count("convolution")) a.convolution = values["convolution"];
  if (values.count("cheb_order")) {
    const std::vector<int> order = parsedList("cheb_order", values["cheb_order"]);
    if (order.size() != 1) throw std::runtime_error("architecture: cheb_order must be one integer");
    a.chebOrder = order[0];
  }
  if (values.count("decoder_dummy_vertex")) {
    const std::vector<int> flag = parsedList("decoder_dummy_vertex", values["decoder_dummy_vertex"]);
    if (flag.size() != 1 || (flag[0] != 0 && flag[0] != 1)) {
      throw std::runtime_error("architecture: decoder_dummy_vertex must be 0 or 1");
    }
    a.decoderDummyVertex = flag[0] == 1;
  }
  try {
    a.validate();
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error(error.what());
  }
  return a;
}

}  // namespace n3dmm
