#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace gs::cli {

namespace {

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> items;
  size_t begin = 0;
  for (;;) {
    size_t comma = text.find(',', begin);
    items.push_back(
        text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos)
      return items;
    begin = comma + 1;
  }
}

} // namespace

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
                       "' (see " + spec.program + " " + spec.name + " --help)");
    if (values_.count(arg) && !option->repeatable)
      throw UsageError(spec.name + ": " + arg + " is given twice");
    std::vector<std::string>& given = values_[arg];
    if (option->valueName.empty()) {
      if (hasInline)
        throw UsageError(spec.name + ": " + arg + " takes no value");
      given.push_back("");
    } else if (hasInline) {
      given.push_back(inlineValue);
    } else {
      if (i + 1 >= argv.size())
        throw UsageError(spec.name + ": " + arg + " needs a value " + option->valueName);
      given.push_back(argv[++i]);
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
  return it->second.back();
}

std::vector<std::string> Args::values(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>() : it->second;
}

std::string Args::valueOr(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

int Args::parseInt(const std::string& name, const std::string& text, int lo, int hi) const {
  errno = 0;
  char* end = nullptr;
  long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    throw UsageError(spec_.name + ": " + name + ": '" + text + "' is not an integer");
  if (v < lo || v > hi)
    throw UsageError(spec_.name + ": " + name + ": " + text + " is outside [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
  return int(v);
}

float Args::parseFloat(const std::string& name, const std::string& text, float lo, float hi) const {
  errno = 0;
  char* end = nullptr;
  float v = std::strtof(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw UsageError(spec_.name + ": " + name + ": '" + text + "' is not a number");
  if (v < lo || v > hi) {
    std::ostringstream s;
    s << spec_.name << ": " << name << ": " << text << " is outside [" << lo << ", " << hi << "]";
    throw UsageError(s.str());
  }
  return v;
}

std::optional<int> Args::intValue(const std::string& name, int lo, int hi) const {
  auto text = value(name);
  if (!text)
    return std::nullopt;
  return parseInt(name, *text, lo, hi);
}

std::optional<float> Args::floatValue(const std::string& name, float lo, float hi) const {
  auto text = value(name);
  if (!text)
    return std::nullopt;
  return parseFloat(name, *text, lo, hi);
}

namespace {

// A comma-separated value's items, each parsed by `parse`; nullopt when the option is absent.
template <class T, class Parse>
std::optional<std::vector<T>> parsedList(const std::optional<std::string>& text, Parse parse) {
  if (!text)
    return std::nullopt;
  std::vector<T> list;
  for (const std::string& item : splitCommas(*text))
    list.push_back(parse(item));
  return list;
}

} // namespace

std::optional<std::vector<int>> Args::intList(const std::string& name, int lo, int hi) const {
  return parsedList<int>(value(name),
                         [&](const std::string& item) { return parseInt(name, item, lo, hi); });
}

std::optional<std::vector<float>> Args::floatList(const std::string& name, float lo,
                                                  float hi) const {
  return parsedList<float>(value(name),
                           [&](const std::string& item) { return parseFloat(name, item, lo, hi); });
}

std::optional<std::vector<std::string>> Args::nameList(const std::string& name) const {
  auto text = value(name);
  if (!text)
    return std::nullopt;
  std::vector<std::string> list = splitCommas(*text);
  for (const std::string& item : list)
    if (item.empty())
      throw UsageError(spec_.name + ": " + name + ": '" + *text + "' has an empty item");
  return list;
}

std::string helpText(const CommandSpec& spec) {
  std::ostringstream s;
  s << "usage: " << spec.program << " " << spec.name;
  for (const OptionSpec& o : spec.options)
    s << " [" << o.name << (o.valueName.empty() ? "" : " " + o.valueName) << "]"
      << (o.repeatable ? "..." : "");
  s << "\n\n" << spec.summary << "\n\noptions:\n";
  for (const OptionSpec& o : spec.options) {
    std::string left = "  " + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
    s << left << std::string(left.size() < 24 ? 24 - left.size() : 1, ' ') << o.help << '\n';
  }
  s << "  --help                print this help\n";
  return s.str();
}

} // namespace gs::cli
