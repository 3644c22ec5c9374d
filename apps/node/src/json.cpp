#include "json.hpp"

#include <cstdlib>

namespace mapfix::node {

const Json* Json::find(const std::string& key) const {
  if (type != Type::kObject) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &it->second;
}

namespace {
class Parser {
 public:
  explicit Parser(const std::string& s) : s_(s) {}
  bool document(Json* out, std::string* error) {
    const bool ok = value(out, 0) && (skip(), i_ == s_.size());
    if (!ok) *error = "line " + std::to_string(line()) + ": " + (what_.empty() ? "trailing characters" : what_);
    return ok;
  }

 private:
  int line() const {
    int l = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) l += s_[k] == '\n';
    return l;
  }
  bool fail(const char* what) {
    what_ = what;
    return false;
  }
  void skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool literal(const char* word) {
    std::size_t k = 0;
    while (word[k] && i_ + k < s_.size() && s_[i_ + k] == word[k]) ++k;
    if (word[k]) return false;
    i_ += k;
    return true;
  }
  bool value(Json* v, int depth) {
    if (depth > 32) return fail("nesting too deep");
    skip();
    if (i_ >= s_.size()) return fail("unexpected end");
    const char c = s_[i_];
    if (c == '{') return object(v, depth);
    if (c == '[') return array(v, depth);
    if (c == '"') return v->type = Json::Type::kString, text(&v->string);
    if (literal("true")) return v->type = Json::Type::kBool, v->boolean = true, true;
    if (literal("false")) return v->type = Json::Type::kBool, v->boolean = false, true;
    if (literal("null")) return v->type = Json::Type::kNull, true;
    return numberValue(v);
  }
  bool numberValue(Json* v) {
    const char* begin = s_.c_str() + i_;
    char* end = nullptr;
    v->number = std::strtod(begin, &end);
    if (end == begin) return fail("expected a value");
    i_ += std::size_t(end - begin);
    v->type = Json::Type::kNumber;
    return true;
  }
  bool text(std::string* out) {
    ++i_;  // opening quote
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\' && i_ < s_.size()) {
        const char e = s_[i_++];
        c = e == 'n' ? '\n' : e == 't' ? '\t' : e;
        if (e == 'u') {
          i_ += 4;
          c = '?';
        }
      }
      out->push_back(c);
    }
    if (i_ >= s_.size()) return fail("unterminated string");
    ++i_;
    return true;
  }
  bool array(Json* v, int depth) {
    v->type = Json::Type::kArray;
    ++i_;
    skip();
    if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
    for (;;) {
      v->array.emplace_back();
      if (!value(&v->array.back(), depth + 1)) return false;
      skip();
      if (i_ < s_.size() && s_[i_] == ',') { ++i_; continue; }
      if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
      return fail("expected ',' or ']'");
    }
  }
  bool object(Json* v, int depth) {
    v->type = Json::Type::kObject;
    ++i_;
    skip();
    if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
    for (;;) {
      skip();
      std::string key;
      if (i_ >= s_.size() || s_[i_] != '"' || !text(&key)) return fail("expected a key string");
      skip();
      if (i_ >= s_.size() || s_[i_] != ':') return fail("expected ':'");
      ++i_;
      if (!value(&v->object[key], depth + 1)) return false;
      skip();
      if (i_ < s_.size() && s_[i_] == ',') { ++i_; continue; }
      if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
      return fail("expected ',' or '}'");
    }
  }
  const std::string& s_;
  std::size_t i_ = 0;
  std::string what_;
};
}  // namespace

bool parseJson(const std::string& text, Json* out, std::string* error) {
  *out = Json();
  return Parser(text).document(out, error);
}

}  // namespace mapfix::node
