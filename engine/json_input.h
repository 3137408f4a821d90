#pragma once
// What the engine's JSON readers (sketch files, design files, glTF) share: a nesting limit
// checked before the parser runs (nlohmann's parser recurses, so a file of a million '[' would
// otherwise exhaust the stack), nlohmann's messages without their tags, and the checks of a
// value's type and fields that name what was found. Internal to the engine: it needs
// nlohmann/json, which the engine links privately.
#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace gs::json_input {

using Json = nlohmann::json;

// Throws InputError "<source>: JSON nests arrays and objects deeper than <maxDepth> levels (at
// byte B)"; brackets inside strings do not count.
void checkNesting(std::string_view text, int maxDepth, const std::string& source);

// Text for a one-line message: trailing white space dropped, line breaks become "; ".
std::string oneLine(std::string text);

// nlohmann's message without its "[json.exception.parse_error.101] " tag, on one line (line
// breaks become "; ").
std::string errorText(const Json::exception& error);

// Checks the size and the nesting, then parses; InputError "<source>: N bytes; the limit is M"
// or "<source>: not valid JSON: <parser message>".
Json parse(const std::string& text, const std::string& source, size_t maxBytes, int maxDepth);

// A number as messages show it: "nan", "inf", "-inf" or up to 9 significant digits.
std::string showNumber(double v);

// "a number", "an array", "an object", ... for messages.
std::string typeOf(const Json& value);

// Throws InputError "<where>unknown field "x" (expected a, b, c)" for a field not in `allowed`.
void checkFields(const Json& object, std::initializer_list<const char*> allowed,
                 const std::string& where);

// The field, or InputError "<where>missing field "name"".
const Json& requireField(const Json& object, const char* name, const std::string& where);

// A JSON number, or InputError "<where> is null, expected a number (JSON has no nan or
// infinity)" / "<where> is a string, expected a number".
double readNumber(const Json& value, const std::string& where);

} // namespace gs::json_input
