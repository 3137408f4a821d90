#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace gs::cli {

Args::Args(const CommandSpec& spec, const std::vector<std::string>& argv) : spec_(spec) {
  for (size_t i = 0; i < argv.size(); ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      continue;
    }
    std::string inlineValue;
    bool hasInline = false;
    if (size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      inlineValue = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      hasInline = true;
    }
    const OptionSpec* option = nullptr;
    for (const OptionSpec& o : spec.options)
      if (o.name == arg)
        option = &o;
    if (!option)
      throw UsageError(spec.name + ": unknown " +
                       std::string(arg.rfind("-", 0) == 0 ? "option " : "argument ") + "'" + arg +
                       "' (see garmentsketch " + spec.name + " --help)");
    if (values_.count(arg))
      throw UsageError(spec.name + ": " + arg + " is given twice");
    if (option->valueName.empty()) {
      if (hasInline)
        throw UsageError(spec.name + ": " + arg + " takes no value");
      values_[arg] = "";
    } else if (hasInline) {
      values_[arg] = inlineValue;
    } else {
      if (i + 1 >= argv.size())
        throw UsageError(spec.name + ": " + arg + " needs a value " + option->valueName);
      values_[arg] = argv[++i];
    }
  }
}

bool Args::flag(const std::string& name) const {
  return values_.count(name) != 0;
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end())
    return std::nullopt;
  return it->second;
}

std::string Args::valueOr(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

std::optional<int> Args::intValue(const std::string& name, int lo, int hi) const {
  auto text = value(name);
  if (!text)
    return std::nullopt;
  errno = 0;
  char* end = nullptr;
  long v = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || errno == ERANGE)
    throw UsageError(spec_.name + ": " + name + ": '" + *text + "' is not an integer");
  if (v < lo || v > hi)
    throw UsageError(spec_.name + ": " + name + ": " + *text + " is outside [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return int(v);
}

std::optional<float> Args::floatValue(const std::string& name, float lo, float hi) const {
  auto text = value(name);
  if (!text)
    return std::nullopt;
  errno = 0;
  char* end = nullptr;
  float v = std::strtof(text->c_str(), &end);
  if (text->empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw UsageError(spec_.name + ": " + name + ": '" + *text + "' is not a number");
  if (v < lo || v > hi) {
    std::ostringstream s;
    s << spec_.name << ": " << name << ": " << *text << " is outside [" << lo << ", " << hi << "]";
    throw UsageError(s.str());
  }
  return v;
}

std::string helpText(const CommandSpec& spec) {
  std::ostringstream s;
  s << "usage: garmentsketch " << spec.name;
  for (const OptionSpec& o : spec.options)
    s << " [" << o.name << (o.valueName.empty() ? "" : " " + o.valueName) << "]";
  s << "\n\n" << spec.summary << "\n\noptions:\n";
  for (const OptionSpec& o : spec.options) {
    std::string left = "  " + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
    s << left << std::string(left.size() < 24 ? 24 - left.size() : 1, ' ') << o.help << '\n';
  }
  s << "  --help                print this help\n";
  return s.str();
}

} // namespace gs::cli
