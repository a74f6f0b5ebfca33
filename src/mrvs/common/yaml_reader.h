#pragma once
// Strict YAML reading for parameter structs: one reader per map, every key read through it;
// unknown keys, missing required keys and wrong types are UserErrors whose one-line message names the
// file, the key path, the value as written and the rule broken, e.g.
//   config/x.yaml: timing.input_period_sec = 0.015 must divide output_period_sec = 0.04
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mrvs/common/param_error.h"

namespace mrvs {

/// A tree of values to write as YAML: maps keep their keys in the order they were added. The scenario
/// loader writes the resolved scenario with it (every key with the value a run used, scenario.yaml), text
/// that the loader reads back to the same values.
class ResolvedNode {
 public:
  enum class Kind { kMap, kList, kScalar, kText };  // kScalar: number or bool (plain); kText: a string (quoted)

  ResolvedNode() = default;
  static ResolvedNode Scalar(std::string text) { return ResolvedNode(Kind::kScalar, std::move(text)); }
  static ResolvedNode Text(std::string text) { return ResolvedNode(Kind::kText, std::move(text)); }
  static ResolvedNode List(std::vector<ResolvedNode> items);

  Kind kind() const { return kind_; }
  ResolvedNode Clone() const;
  /// The entry of a map, added at the end when new (a node that was something else becomes a map).
  ResolvedNode& Child(const std::string& key);
  /// Appends an element to a list (a node that was something else becomes a list).
  ResolvedNode& Append();
  /// The node at a dotted path of map keys ("output.dir"); nullptr when absent.
  ResolvedNode* Find(const std::string& path);
  /// Removes the entry at a dotted path, if present.
  void Erase(const std::string& path);
  /// Block-style YAML: maps one key per line, lists of scalars in flow style, strings double-quoted.
  std::string Yaml() const;
  /// A scalar's or text's own text; a list of them in flow style, "[0.4, 0.3]" (for messages).
  std::string FlowText() const;
  /// Every value of the tree as (dotted path, text), in the tree's order: a map's entries "a.b", the
  /// elements of a list of maps "a[0].b", a list of scalars whole in flow style ("[0.4, 0.3]", never
  /// shortened).
  std::vector<std::pair<std::string, std::string>> Leaves() const;

 private:
  ResolvedNode(Kind kind, std::string text) : kind_(kind), text_(std::move(text)) {}
  void Emit(void* emitter) const;

  Kind kind_ = Kind::kMap;
  std::string text_;
  std::vector<std::pair<std::string, std::unique_ptr<ResolvedNode>>> entries_;
  std::vector<std::unique_ptr<ResolvedNode>> items_;
};

// The node of a value: numbers as the shortest text that reads back to the same double (FormatDouble).
ResolvedNode ToResolved(double v);
ResolvedNode ToResolved(int v);
ResolvedNode ToResolved(uint64_t v);
ResolvedNode ToResolved(bool v);
ResolvedNode ToResolved(const std::string& v);
ResolvedNode ToResolved(const std::vector<double>& v);
ResolvedNode ToResolved(const std::vector<int>& v);
ResolvedNode ToResolved(const std::array<double, 2>& v);

/// Where values came from, and the text of every scalar read so far (for messages across sections).
class YamlSource {
 public:
  explicit YamlSource(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }
  /// Remembers the value of a key path as written (scalars) or in flow style (lists).
  void Record(const std::string& path, std::string text) { texts_[path] = std::move(text); }
  /// Records the text of a default value (a key left out), unless the path was read.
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

  /// A rule broken by a key that has been read: throws "<file>: <path> = <value> <rule>".
  [[noreturn]] void Fail(const std::string& key, const std::string& rule) const;
  /// The first rule that a struct read from this map breaks (its IsValid), at the field's key: the value as
  /// written, or the struct's text of it when the key was left out (a default that another value breaks).
  [[noreturn]] void Fail(const ParamError& error) const;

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
