#pragma once
// JSON for design.json, summary.json and the other files the apps write: nlohmann::ordered_json, whose
// objects keep their keys in insertion order (stable files). Doubles print in the shortest form that reads
// back to the same double, integers as integers, non-finite doubles as null (JSON has no NaN). What is here
// is what the files need around it: the atomic write, parse errors as one line naming the file and the byte
// offset, and reading a file with one clear line for a missing key or a value of another type.
#include <string>

#include <nlohmann/json.hpp>

#include "mrvs/common/error.h"

namespace mrvs::io {

using Json = nlohmann::ordered_json;

/// The text of `json`: one line (indent < 0) or indented by `indent` spaces. Invalid UTF-8 in a string (a
/// path or an error message from the system) is written as U+FFFD, not refused.
std::string DumpJson(const Json& json, int indent = -1);
/// Writes `DumpJson(json, 2)` and a newline to `path` atomically: a temporary file in the same folder,
/// written, fsync'ed and renamed over `path`, so that `path` is always the old complete file or the new one.
/// RunError "cannot create PATH: REASON" or "cannot write PATH: REASON" (ENOSPC, EACCES, ...); the
/// temporary file is removed on failure.
void WriteJson(const std::string& path, const Json& json);
/// Writes `text` to `path` the same way (atomically, with the same errors).
void WriteFileAtomic(const std::string& path, const std::string& text);
/// Parses JSON text; RunError "JSON parse error at offset N (line L, column C): WHAT", N the byte offset
/// (from 0) where the parser found the problem.
Json ParseJson(const std::string& text);
/// How deep ParseJson lets a document nest: the project's documents nest a few levels.
inline constexpr int kMaxJsonDepth = 256;
/// How large a file ReadJson reads by default: well above a sweep.json of the largest sweep (10 000
/// points, each with its results), and a bound on the memory that parsing takes, which grows with the text.
inline constexpr long long kMaxJsonFileBytes = 64LL << 20;
/// Reads and parses a file of at most `max_bytes`; RunError "cannot read PATH: REASON", "PATH: more than N
/// bytes, the limit of this document", "PATH: JSON nested deeper than 256 levels at offset N" or "PATH:
/// JSON parse error at offset N ...".
Json ReadJson(const std::string& path, long long max_bytes = kMaxJsonFileBytes);

/// nlohmann's message without its "[json.exception.type_error.302] " prefix.
std::string JsonErrorText(const Json::exception& e);

/// For JSON read from a file, which a person may have edited or another version written: the member `key`
/// of the object `j` as a T (std::string, bool, double, int, std::vector<std::string>, ...). RunError
/// "WHERE: no key 'KEY'" when `j` is not an object or lacks it, "WHERE: 'KEY': type must be string, but is
/// number" when the value is of another type; WHERE names the file (and the part of it).
template <class T>
T Get(const Json& j, const std::string& key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw RunError(where + ": no key '" + key + "'");
  try {
    return it->template get<T>();
  } catch (const Json::exception& e) {
    throw RunError(where + ": '" + key + "': " + JsonErrorText(e));
  }
}

}  // namespace mrvs::io
