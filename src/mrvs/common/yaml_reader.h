#pragma once
// Strict YAML reading for parameter structs: one reader per map, every key read through it;
// unknown keys, missing required keys and wrong types are UserErrors whose one-line message names the
// file, the key path, the value as written and the rule broken, e.g.
//   config/x.yaml: timing.input_period_sec = 0.015 must divide timing.output_period_sec = 0.04
#include <array>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace mrvs {

/// Where values came from, and the text of every scalar read so far (for messages across sections).
class YamlSource {
 public:
  explicit YamlSource(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }
  /// Remembers the value of a key path as written (scalars) or in flow style (lists).
  void Record(const std::string& path, std::string text) { texts_[path] = std::move(text); }
  /// Records the text of a default value used by a rule across sections, unless the path was read.
  void RecordDefault(const std::string& path, std::string text) { texts_.emplace(path, std::move(text)); }
  /// The value of an already-read key path as written (shortened by ShortText); "?" when it was never read.
  std::string Text(const std::string& path) const;
  /// Throws UserError "<file>: <path> = <text> <rule>".
  [[noreturn]] void Fail(const std::string& path, const std::string& rule) const;
  /// Throws UserError "<file>: <message>".
  [[noreturn]] void FailPlain(const std::string& message) const;

 private:
  std::string file_;
  std::map<std::string, std::string> texts_;
};

/// The largest YAML file LoadYamlFile reads: 1 MiB. Parsing takes time and memory in proportion to the
/// size (about 1 s and 170 MB for 1 MiB), and no scenario comes near it.
inline constexpr long long kMaxYamlFileBytes = 1LL << 20;

/// Loads a YAML file. The path must name a regular file (checked with stat before it is opened, and
/// opened without blocking, so a directory, FIFO or device is refused at once) of at most
/// kMaxYamlFileBytes; each problem is "<file>: <reason>". A syntax error becomes
/// "<file>:<line>:<column>: YAML syntax error: <what>"; keys are checked as LoadYamlString does.
YAML::Node LoadYamlFile(const std::string& path);
/// Parses YAML text (file is only used in messages). Every map of the tree must have scalar keys, each
/// given once: yaml-cpp keeps both entries of a repeated key and a lookup finds the first, so a repeat
/// would be ignored silently. Errors: "<file>:<line>:<column>: duplicate key a.b (first given at line L,
/// column C)" and "<file>:<line>:<column>: key [x, y] in a must be a scalar".
YAML::Node LoadYamlString(const std::string& text, const std::string& file);

/// Applies "--set a.b.c=value" to a loaded tree: the value is parsed as YAML (so "0.5", "[1, 3]",
/// "true" and "opencv" all work), its keys are checked like the file's, and it is placed at the key
/// path, creating maps as needed. The loader then validates it like any value in the file. A malformed
/// path (empty, an empty segment, a leading or trailing dot), bad syntax, or a path through a value that
/// is not a map is a UserError naming the override (and `file` when the tree is at fault).
void ApplyOverride(YAML::Node& root, const std::string& assignment, const std::string& file);

/// A value as written, for messages: texts longer than 80 characters keep their first 60 and say how
/// long they were ("aaaa... (100000 characters)").
std::string ShortText(const std::string& text);

class YamlMap {
 public:
  /// `node` must be a map (or null, read as empty); `path` is its key path ("" for the root).
  YamlMap(const YAML::Node& node, YamlSource* source, std::string path);

  bool Has(const std::string& key) const;
  /// Full key path of a key in this map ("timing.input_period_sec").
  std::string PathOf(const std::string& key) const;

  // Required keys: missing is an error. Optional keys: left unchanged when absent; return whether present.
  void Required(const std::string& key, double* out) { Read(key, out, true); }
  void Required(const std::string& key, int* out) { Read(key, out, true); }
  void Required(const std::string& key, bool* out) { Read(key, out, true); }
  void Required(const std::string& key, std::string* out) { Read(key, out, true); }
  void Required(const std::string& key, std::vector<double>* out) { Read(key, out, true); }
  void Required(const std::string& key, std::vector<int>* out) { Read(key, out, true); }
  void Required(const std::string& key, std::array<double, 2>* out) { Read(key, out, true); }
  bool Optional(const std::string& key, double* out) { return Read(key, out, false); }
  bool Optional(const std::string& key, int* out) { return Read(key, out, false); }
  bool Optional(const std::string& key, bool* out) { return Read(key, out, false); }
  bool Optional(const std::string& key, std::string* out) { return Read(key, out, false); }
  bool Optional(const std::string& key, std::vector<double>* out) { return Read(key, out, false); }
  bool Optional(const std::string& key, std::vector<int>* out) { return Read(key, out, false); }
  bool Optional(const std::string& key, std::array<double, 2>* out) { return Read(key, out, false); }

  /// A nested map. A missing required section is an error; a missing optional one reads as empty.
  YamlMap Section(const std::string& key, bool required);
  /// A list of maps (e.g. harmonic terms); each element is a YamlMap with path "key[i]".
  std::vector<YamlMap> SectionList(const std::string& key, bool required);

  /// Errors on the first key of this map that was never read (a key set to null counts as absent).
  void Finish() const;

  // Rule checks on a key that has been read: throw "<file>: <path> = <value> <rule>".
  [[noreturn]] void Fail(const std::string& key, const std::string& rule) const;
  void CheckPositive(const std::string& key, double value) const;
  void CheckNonNegative(const std::string& key, double value) const;
  void CheckRange(const std::string& key, double value, double lo, double hi) const;  // lo <= v <= hi
  void CheckAtMost(const std::string& key, double value, double hi) const;               // v <= hi
  /// A list read from `key` holds at most max_entries entries: "must list at most <max> entries (it lists <n>)".
  void CheckLength(const std::string& key, size_t entries, size_t max_entries) const;

  YamlSource* source() const { return source_; }
  const std::string& path() const { return path_; }

 private:
  template <class T>
  bool Read(const std::string& key, T* out, bool required);
  const YAML::Node* Find(const std::string& key) const;

  YAML::Node node_;
  YamlSource* source_;
  std::string path_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
  std::set<std::string> read_;
};

/// Text of a node as written, for messages: a scalar's own text; a list or map in flow style on one
/// line, cut after 60 characters with "..." ("[0, 1, 2, 3, ...").
std::string NodeText(const YAML::Node& node);

}  // namespace mrvs
