#pragma once
// Command-line options for the n3dmm subcommands: declared once, parsed strictly, documented by --help.
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace n3dmm::cli {

struct OptionSpec {
  std::string name;         // without the leading dashes
  std::string valueName;    // empty for a flag without value
  std::string help;
  std::string defaultValue; // shown in --help; empty when none
};

// Thrown for bad command lines; main prints the message and exits with status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Arguments {
 public:
  // Parses "--name value", "--name=value" and "--flag". Throws UsageError for unknown options, missing
  // values and stray positional words.
  Arguments(std::string command, const std::vector<OptionSpec>& specs, const std::vector<std::string>& words);

  bool has(const std::string& name) const;
  std::string text(const std::string& name) const;  // the value, or the spec's default
  std::string requiredText(const std::string& name) const;
  long long integer(const std::string& name, long long minimum, long long maximum) const;
  double number(const std::string& name, double minimum, double maximum) const;
  std::vector<int> integerList(const std::string& name, int minimum, int maximum) const;
  // A refusal of a combination of options, worded like the parser's own: "n3dmm train: MESSAGE".
  UsageError refusal(const std::string& message) const { return UsageError("n3dmm " + command_ + ": " + message); }

 private:
  const OptionSpec& spec(const std::string& name) const;
  std::string command_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string> values_;
};

// first, then middle, then last: option lists assembled from shared parts.
std::vector<OptionSpec> joinedOptions(std::vector<OptionSpec> first, const std::vector<OptionSpec>& middle,
                                      const std::vector<OptionSpec>& last);

// True (after printing the usage) when the words ask for --help.
bool printHelpIfAsked(const std::vector<std::string>& words, const std::string& command, const std::string& summary,
                      const std::vector<OptionSpec>& specs);

// "Usage: n3dmm <command> ..." followed by one line per option.
// Refuses an output file whose folder does not exist, or that is a folder, before a command does any work
// (a training run would otherwise fail only at its first save). Throws std::runtime_error naming --out.
void requireOutputFile(const std::filesystem::path& out);

std::string usageText(const std::string& command, const std::string& summary, const std::vector<OptionSpec>& specs);

}  // namespace n3dmm::cli
