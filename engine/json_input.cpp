#include "json_input.h"

#include <cmath>
#include <cstdio>

#include "error.h"

namespace gs::json_input {

void checkNesting(std::string_view text, int maxDepth, const std::string& source) {
  int depth = 0;
  bool inString = false;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (inString) {
      if (c == '\\')
        ++i; // the escaped character cannot end the string
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > maxDepth)
        throw InputError(source + ": JSON nests arrays and objects deeper than " +
                         std::to_string(maxDepth) + " levels (at byte " + std::to_string(i) + ")");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

std::string oneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.pop_back();
  std::string line;
  for (char c : text) {
    if (c == '\n')
      line += "; ";
    else if (c != '\r')
      line += c;
  }
  return line;
}

std::string errorText(const Json::exception& error) {
  std::string message = error.what();
  size_t bracket = message.find("] ");
  if (message.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
    message = message.substr(bracket + 2);
  return oneLine(message);
}

Json parse(const std::string& text, const std::string& source, size_t maxBytes, int maxDepth) {
  if (text.size() > maxBytes)
    throw InputError(source + ": " + std::to_string(text.size()) + " bytes; the limit is " +
                     std::to_string(maxBytes));
  checkNesting(text, maxDepth, source);
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    throw InputError(source + ": not valid JSON: " + errorText(e));
  }
}

std::string showNumber(double v) {
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

std::string typeOf(const Json& value) {
  std::string name = value.type_name();
  return (name == "array" || name == "object" ? "an " : "a ") + name;
}

void checkFields(const Json& object, std::initializer_list<const char*> allowed,
                 const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    std::string list;
    for (const char* name : allowed) {
      known = known || it.key() == name;
      list += list.empty() ? name : std::string(", ") + name;
    }
    if (!known)
      throw InputError(where + "unknown field \"" + it.key() + "\" (expected " + list + ")");
  }
}

const Json& requireField(const Json& object, const char* name, const std::string& where) {
  auto it = object.find(name);
  if (it == object.end())
    throw InputError(where + "missing field \"" + name + "\"");
  return *it;
}

double readNumber(const Json& value, const std::string& where) {
  if (value.is_null())
    throw InputError(where + " is null, expected a number (JSON has no nan or infinity)");
  if (!value.is_number())
    throw InputError(where + " is " + typeOf(value) + ", expected a number");
  return value.get<double>();
}

} // namespace gs::json_input
