#pragma once
// A small JSON reader for the node's configuration file (no JSON library is packaged for the
// build): objects, arrays, numbers, strings (\" \\ \/ \n \t \uXXXX as '?'), true/false/null.
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mapfix::node {

struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject } type = Type::kNull;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Json> array;
  std::map<std::string, Json> object;

  const Json* find(const std::string& key) const;
  bool isNumber() const { return type == Type::kNumber; }
  bool isString() const { return type == Type::kString; }
  bool isObject() const { return type == Type::kObject; }
  bool isArray() const { return type == Type::kArray; }
};

// Parses `text`; on failure returns false and sets *error to "line L: what".
bool parseJson(const std::string& text, Json* out, std::string* error);

}  // namespace mapfix::node
