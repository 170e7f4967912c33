#include "app/cli/arguments.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace n3dmm::cli {

Arguments::Arguments(std::string command, const std::vector<OptionSpec>& specs, const std::vector<std::string>& words)
    : command_(std::move(command)), specs_(specs) {
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    if (word.rfind("--", 0) != 0) {
      throw UsageError("n3dmm " + command_ + ": unexpected argument '" + word + "' (see n3dmm " + command_ + " --help)");
    }
    std::string name = word.substr(2);
    std::string value;
    bool inlineValue = false;
    if (auto equals = name.find('='); equals != std::string::npos) {
      value = name.substr(equals + 1);
      name = name.substr(0, equals);
      inlineValue = true;
    }
    const OptionSpec* found = nullptr;
    for (const OptionSpec& s : specs_) {
      if (s.name == name) found = &s;
    }
    if (!found) {
      throw UsageError("n3dmm " + command_ + ": unknown option --" + name + " (see n3dmm " + command_ + " --help)");
    }
    if (found->valueName.empty()) {
      if (inlineValue) throw UsageError("n3dmm " + command_ + ": --" + name + " takes no value");
      value = "1";
    } else if (!inlineValue) {
      if (i + 1 >= words.size()) {
        throw UsageError("n3dmm " + command_ + ": --" + name + " needs a value (" + found->valueName + ")");
      }
      value = words[++i];
    }
    values_[name] = value;
  }
}

const OptionSpec& Arguments::spec(const std::string& name) const {
  for (const OptionSpec& s : specs_) {
    if (s.name == name) return s;
  }
  throw std::logic_error("Arguments::spec: option --" + name + " was not declared for " + command_);
}

bool Arguments::has(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

std::string Arguments::text(const std::string& name) const {
  auto found = values_.find(name);
  return found != values_.end() ? found->second : spec(name).defaultValue;
}

std::string Arguments::requiredText(const std::string& name) const {
  std::string value = text(name);
  if (value.empty()) {
    throw UsageError("n3dmm " + command_ + ": --" + name + " " + spec(name).valueName + " is required");
  }
  return value;
}

long long Arguments::integer(const std::string& name, long long minimum, long long maximum) const {
  const std::string value = text(name);
  errno = 0;
  char* end = nullptr;
  const long long parsed = std::strtoll(value.c_str(), &end, 10);
  if (value.empty() || *end != '\0' || errno == ERANGE || parsed < minimum || parsed > maximum) {
    throw UsageError("n3dmm " + command_ + ": --" + name + ": expected an integer in [" + std::to_string(minimum) +
                     ", " + std::to_string(maximum) + "], got '" + value + "'");
  }
  return parsed;
}

double Arguments::number(const std::string& name, double minimum, double maximum) const {
  const std::string value = text(name);
  char* end = nullptr;
  const double parsed = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(parsed) || parsed < minimum || parsed > maximum) {
    std::ostringstream message;
    message << "n3dmm " << command_ << ": --" << name << ": expected a number in [" << minimum << ", " << maximum
            << "], got '" << value << "'";
    throw UsageError(message.str());
  }
  return parsed;
}

std::vector<int> Arguments::integerList(const std::string& name, int minimum, int maximum) const {
  const std::string value = text(name);
  std::vector<int> list;
  std::stringstream stream(value);
  std::string item;
  while (std::getline(stream, item, ',')) {
    char* end = nullptr;
    errno = 0;
    const long parsed = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || errno == ERANGE || parsed < minimum || parsed > maximum) {
      throw UsageError("n3dmm " + command_ + ": --" + name + ": expected comma-separated integers in [" +
                       std::to_string(minimum) + ", " + std::to_string(maximum) + "], got '" + value + "'");
    }
    list.push_back(static_cast<int>(parsed));
  }
  if (list.empty() && !value.empty()) {
    throw UsageError("n3dmm " + command_ + ": --" + name + ": expected comma-separated integers, got '" + value + "'");
  }
  return list;
}

std::string usageText(const std::string& command, const std::string& summary, const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  out << "Usage: n3dmm " << command << " [options]\n" << summary << "\n\nOptions:\n";
  for (const OptionSpec& s : specs) {
    std::string left = "  --" + s.name + (s.valueName.empty() ? "" : " " + s.valueName);
    out << left;
    out << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ') << s.help;
    if (!s.defaultValue.empty()) out << " (default " << s.defaultValue << ")";
    out << "\n";
  }
  out << "  --help                      show this help\n";
  return out.str();
}

std::vector<OptionSpec> joinedOptions(std::vector<OptionSpec> first, const std::vector<OptionSpec>& middle,
                                      const std::vector<OptionSpec>& last) {
  first.insert(first.end(), middle.begin(), middle.end());
  first.insert(first.end(), last.begin(), last.end());
  return first;
}

void requireOutputFile(const std::filesystem::path& out) {
  const std::filesystem::path folder = out.parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder)) {
    throw std::runtime_error("--out: '" + out.string() + "': the folder '" + folder.string() + "' does not exist");
  }
  if (std::filesystem::is_directory(out)) {
    throw std::runtime_error("--out: '" + out.string() + "' is a folder, expected a model file path");
  }
}

bool printHelpIfAsked(const std::vector<std::string>& words, const std::string& command, const std::string& summary,
                      const std::vector<OptionSpec>& specs) {
  for (const std::string& word : words) {
    if (word == "--help" || word == "-h") {
      std::cout << usageText(command, summary, specs);
      return true;
    }
  }
  return false;
}

}  // namespace n3dmm::cli
