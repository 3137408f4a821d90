#pragma once
// Command-line parsing for garmentsketch's subcommands: each declares its options in a table, and
// the parser checks names, values and repeats, so every subcommand reports usage faults the same
// way (exit code 2) and prints the same style of --help.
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
};

struct CommandSpec {
  std::string name;    // "sdf"
  std::string summary; // one line
  std::vector<OptionSpec> options;
};

class Args {
public:
  // Parses argv after the subcommand name. Throws UsageError. `--help` sets helpRequested().
  Args(const CommandSpec& spec, const std::vector<std::string>& argv);

  bool helpRequested() const { return help_; }
  bool flag(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  std::string valueOr(const std::string& name, const std::string& fallback) const;
  // Numeric values; throw UsageError "--res: 'x' is not an integer" or out of [lo, hi].
  std::optional<int> intValue(const std::string& name, int lo, int hi) const;
  std::optional<float> floatValue(const std::string& name, float lo, float hi) const;

private:
  const CommandSpec& spec_;
  std::map<std::string, std::string> values_;
  bool help_ = false;
};

std::string helpText(const CommandSpec& spec);

} // namespace gs::cli
