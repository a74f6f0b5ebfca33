#pragma once
// A small JSON value for design.json and summary.json: null, bool, number, string, array, object
// (keys kept in insertion order so files are stable). Numbers print in shortest round-trip form;
// non-finite numbers print as null (JSON has no NaN).
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mrvs::io {

class Json {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool b) : type_(Type::kBool), bool_(b) {}
  Json(double x) : type_(Type::kNumber), number_(x) {}
  Json(int x) : type_(Type::kNumber), number_(x) {}
  Json(long x) : type_(Type::kNumber), number_(static_cast<double>(x)) {}
  Json(long long x) : type_(Type::kNumber), number_(static_cast<double>(x)) {}
  Json(unsigned long x) : type_(Type::kNumber), number_(static_cast<double>(x)) {}
  Json(unsigned long long x) : type_(Type::kNumber), number_(static_cast<double>(x)) {}
  Json(const char* s) : type_(Type::kString), string_(s) {}
  Json(std::string s) : type_(Type::kString), string_(std::move(s)) {}
  /// An array of numbers.
  static Json Numbers(const std::vector<double>& v);
  static Json Object();
  static Json Array();

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }

  /// Object: sets (or replaces) a key; returns *this for chaining.
  Json& Set(const std::string& key, Json value);
  /// Array: appends.
  Json& Push(Json value);

  // Reading (RunError on a type mismatch or a missing key).
  bool Has(const std::string& key) const;
  const Json& operator[](const std::string& key) const;
  const Json& operator[](size_t i) const;
  size_t size() const;
  double AsNumber() const;
  bool AsBool() const;
  const std::string& AsString() const;
  const std::vector<std::pair<std::string, Json>>& items() const { return object_; }

  /// Text; indent < 0 gives one line.
  std::string Dump(int indent = 2) const;

 private:
  void DumpTo(std::string* out, int indent, int depth) const;

  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> array_;
  std::vector<std::pair<std::string, Json>> object_;
};

/// Writes `json.Dump()` and a newline to `path` atomically: a temporary file in the same folder, written,
/// fsync'ed and renamed over `path`, so that `path` is always the old complete file or the new one.
/// RunError "cannot create PATH: REASON" or "cannot write PATH: REASON" (ENOSPC, EACCES, ...); the
/// temporary file is removed on failure.
void WriteJson(const std::string& path, const Json& json);
/// Writes `text` to `path` the same way (atomically, with the same errors).
void WriteFileAtomic(const std::string& path, const std::string& text);
/// Parses JSON text; RunError with the offset of the first problem.
Json ParseJson(const std::string& text);
/// Reads and parses a file.
Json ReadJson(const std::string& path);

}  // namespace mrvs::io
