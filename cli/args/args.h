#pragma once
// Command-line parsing for garmentsketch's subcommands and garmentsketch-bench's cases: each
// declares its options in a table, and the parser checks names, values and repeats, so every
// command reports usage faults the same way (exit code 2) and prints the same style of --help.
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gs::cli {

// A usage fault: unknown option, missing value, bad number. Exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;      // "--res"
  std::string valueName; // "N"; empty for a flag
  std::string help;
  bool repeatable = false; // may be given several times (values() has them all, in order)
};

struct CommandSpec {
  std::string name;    // "sdf"
  std::string summary; // a paragraph
  std::vector<OptionSpec> options;
  std::string program = "garmentsketch"; // what --help and the messages name
};

class Args {
public:
  // Parses argv after the subcommand name. Throws UsageError. `--help` sets helpRequested().
  Args(const CommandSpec& spec, const std::vector<std::string>& argv);

  bool helpRequested() const { return help_; }
  bool flag(const std::string& name) const;
  // The value given (the last one of a repeatable option).
  std::optional<std::string> value(const std::string& name) const;
  // Every value given, in order (empty when the option is absent).
  std::vector<std::string> values(const std::string& name) const;
  std::string valueOr(const std::string& name, const std::string& fallback) const;
  // Numeric values; throw UsageError "--res: 'x' is not an integer" or out of [lo, hi].
  std::optional<int> intValue(const std::string& name, int lo, int hi) const;
  std::optional<float> floatValue(const std::string& name, float lo, float hi) const;
  // Comma-separated lists of such numbers ("64,128"), each checked the same way; an empty item
  // is not a number.
  std::optional<std::vector<int>> intList(const std::string& name, int lo, int hi) const;
  std::optional<std::vector<float>> floatList(const std::string& name, float lo, float hi) const;
  // Comma-separated names; empty items are refused.
  std::optional<std::vector<std::string>> nameList(const std::string& name) const;

private:
  const CommandSpec& spec_;
  int parseInt(const std::string& name, const std::string& text, int lo, int hi) const;
  float parseFloat(const std::string& name, const std::string& text, float lo, float hi) const;

  std::map<std::string, std::vector<std::string>> values_;
  bool help_ = false;
};

std::string helpText(const CommandSpec& spec);

} // namespace gs::cli
