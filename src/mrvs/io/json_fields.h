#pragma once
// Documents as typed fields, each key named once. A struct's `Visit(archive, value)` names its fields in
// the document's order, `a("key", value.field)`, and the same Visit writes the document (FieldWriter) and
// reads it back (FieldReader), as Drake's Serialize names each field once with its value. Visit is found by
// argument-dependent lookup: declare it in the namespace of the struct, as a template over the archive.
//
// What a field may be: bool, an integer, double (non-finite written as null, null read as NaN), a
// std::string, a Json kept as it is, a struct with a Visit, an enum E written as its name (declare
// `const std::vector<std::pair<const char*, E>>& FieldNames(E)` beside it), and std::vector /
// std::optional / std::map<std::string, T> / std::vector<std::pair<std::string, T>> (an object whose keys
// keep their order) of those. An absent optional writes no key. Reading, a missing key leaves the field as
// it was (`a(key, field)`, `a.Optional(key, field)`) or is an error (`a.Required(key, field)`). A value of
// the wrong kind is a RunError "DOCUMENT: PATH: REASON", PATH the dotted key ("errors.steady_rms_m",
// "runs[1].label").
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/io/json.h"

namespace mrvs::io {

/// Writes each visited field into a JSON object.
class FieldWriter {
 public:
  static constexpr bool kReading = false;
  explicit FieldWriter(Json* j) : j_(j) {}

  template <class T>
  void operator()(const char* k, const T& v) {
    if constexpr (IsOptional<T>::value) {
      if (v) (*j_)[k] = Value(*v);
    } else {
      (*j_)[k] = Value(v);
    }
  }
  template <class T>
  void Required(const char* k, const T& v) {
    (*this)(k, v);
  }
  template <class T>
  void Optional(const char* k, const T& v) {
    (*this)(k, v);
  }
  /// A part whose fields `visit(archive, value)` names (for a type without a Visit of its own).
  template <class T, class F>
  void operator()(const char* k, const T& v, F visit) {
    Json sub = Json::object();
    FieldWriter w(&sub);
    visit(w, const_cast<T&>(v));
    (*j_)[k] = std::move(sub);
  }
  /// A figure computed from the fields: written, not read back.
  void Derived(const char* k, double v) { (*j_)[k] = v; }
  /// A part whose fields stand at this level of the document (present when it has a value; reading, when
  /// the key `marker`, one of its fields, is there).
  template <class T>
  void Inline(const char* /*marker*/, const std::optional<T>& v) {
    if (v) Visit(*this, const_cast<T&>(*v));
  }

  /// The document of `v`.
  template <class T>
  static Json Document(const T& v) {
    Json j = Json::object();
    FieldWriter w(&j);
    Visit(w, const_cast<T&>(v));
    return j;
  }

 private:
  template <class T>
  struct IsOptional : std::false_type {};
  template <class T>
  struct IsOptional<std::optional<T>> : std::true_type {};

  template <class T>
  static Json Value(const T& v) {
    if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string> || std::is_same_v<T, Json>) {
      return Json(v);
    } else if constexpr (std::is_enum_v<T>) {
      for (const auto& [name, e] : FieldNames(v))
        if (e == v) return Json(name);
      MRVS_CHECK(false, "FieldNames: a value without a name");
      return Json();
    } else {
      return Document(v);
    }
  }
  template <class T>
  static Json Value(const std::vector<std::pair<std::string, T>>& v) {
    Json o = Json::object();
    for (const auto& [name, x] : v) o[name] = Value(x);
    return o;
  }
  template <class T>
  static Json Value(const std::vector<T>& v) {
    Json a = Json::array();
    for (const T& x : v) a.push_back(Value(x));
    return a;
  }
  template <class T>
  static Json Value(const std::map<std::string, T>& v) {
    Json o = Json::object();
    for (const auto& [name, x] : v) o[name] = Value(x);
    return o;
  }

  Json* j_;
};

/// Reads each visited field from a JSON object (see the top of this file).
class FieldReader {
 public:
  static constexpr bool kReading = true;
  /// `document` names the file in errors ("summary.json"); `path` is where `j` stands in it ("" the top).
  FieldReader(const Json& j, std::string document, std::string path)
      : j_(j), document_(std::move(document)), path_(std::move(path)) {
    if (!j_.is_object()) Fail(path_.empty() ? "the document" : path_, "not an object");
  }

  template <class T>
  void operator()(const char* k, T& v) const {
    const auto it = j_.find(k);
    if (it != j_.end()) Get(*it, Path(k), v);
  }
  template <class T>
  void Optional(const char* k, T& v) const {
    (*this)(k, v);
  }
  template <class T>
  void Required(const char* k, T& v) const {
    const auto it = j_.find(k);
    if (it == j_.end()) Fail(Path(k), "missing");
    Get(*it, Path(k), v);
  }
  /// The keys of this object, in order (for a part whose keys are data: `a.Keys()` then `a(key, value)`).
  std::vector<std::string> Keys() const {
    std::vector<std::string> keys;
    for (const auto& item : j_.items()) keys.push_back(item.key());
    return keys;
  }
  template <class T, class F>
  void operator()(const char* k, T& v, F visit) const {
    const auto it = j_.find(k);
    if (it == j_.end()) return;
    const FieldReader r(*it, document_, Path(k));
    visit(r, v);
  }
  void Derived(const char* /*k*/, double /*v*/) const {}
  template <class T>
  void Inline(const char* marker, std::optional<T>& v) const {
    if (j_.contains(marker)) Visit(*this, v.emplace());
  }

  /// The struct `document` holds (RunError as above; "DOCUMENT: the document: not an object").
  template <class T>
  static T Document(const Json& j, const std::string& document) {
    T v;
    const FieldReader r(j, document, "");
    Visit(r, v);
    return v;
  }

 private:
  [[noreturn]] void Fail(const std::string& path, const std::string& why) const {
    throw RunError(document_ + ": " + path + ": " + why);
  }
  std::string Path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  void Get(const Json& x, const std::string& path, double& v) const {
    if (x.is_null())
      v = std::nan("");
    else if (x.is_number())
      v = x.get<double>();
    else
      Fail(path, "not a number");
  }
  template <class Int, std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>, int> = 0>
  void Get(const Json& x, const std::string& path, Int& v) const {
    // Whole numbers within the field's type only: 1e30 is no count.
    const auto fits = [](double d) {
      return d == std::floor(d) && d >= static_cast<double>(std::numeric_limits<Int>::min()) &&
             d <= static_cast<double>(std::numeric_limits<Int>::max());
    };
    if (x.is_number_unsigned() && x.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<Int>::max()))
      v = static_cast<Int>(x.get<uint64_t>());
    else if (x.is_number_integer() && !x.is_number_unsigned() && fits(static_cast<double>(x.get<int64_t>())))
      v = static_cast<Int>(x.get<int64_t>());
    else if (x.is_number_float() && fits(x.get<double>()))
      v = static_cast<Int>(x.get<double>());
    else
      Fail(path, "not a whole number");
  }
  void Get(const Json& x, const std::string& path, bool& v) const {
    if (!x.is_boolean()) Fail(path, "not true or false");
    v = x.get<bool>();
  }
  void Get(const Json& x, const std::string& path, std::string& v) const {
    if (!x.is_string()) Fail(path, "not a string");
    v = x.get<std::string>();
  }
  void Get(const Json& x, const std::string& /*path*/, Json& v) const { v = x; }
  template <class T>
  void Get(const Json& x, const std::string& path, std::vector<T>& v) const {
    if (!x.is_array()) Fail(path, "not a list");
    v.assign(x.size(), T{});
    for (size_t i = 0; i < x.size(); ++i) Get(x[i], path + "[" + std::to_string(i) + "]", v[i]);
  }
  template <class T>
  void Get(const Json& x, const std::string& path, std::map<std::string, T>& v) const {
    if (!x.is_object()) Fail(path, "not an object");
    v.clear();
    for (const auto& [name, value] : x.items()) Get(value, path + "." + name, v[name]);
  }
  template <class T>
  void Get(const Json& x, const std::string& path, std::vector<std::pair<std::string, T>>& v) const {
    if (!x.is_object()) Fail(path, "not an object");
    v.clear();
    for (const auto& [name, value] : x.items()) {
      v.emplace_back(name, T{});
      Get(value, path + "." + name, v.back().second);
    }
  }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void Get(const Json& x, const std::string& path, E& v) const {
    std::string name, known;
    Get(x, path, name);
    for (const auto& [n, e] : FieldNames(v)) {
      if (name == n) {
        v = e;
        return;
      }
      known += (known.empty() ? "" : ", ") + std::string(n);
    }
    Fail(path, "'" + name + "' is not one of " + known);
  }
  template <class T>
  void Get(const Json& x, const std::string& path, std::optional<T>& v) const {
    Get(x, path, v.emplace());
  }
  template <class T, class = decltype(Visit(std::declval<const FieldReader&>(), std::declval<T&>()))>
  void Get(const Json& x, const std::string& path, T& v) const {
    const FieldReader r(x, document_, path);
    Visit(r, v);
  }

  const Json& j_;
  std::string document_, path_;
};

}  // namespace mrvs::io
