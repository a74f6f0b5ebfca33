#include "mrvs/common/yaml_reader.h"

#include <cmath>
#include <sstream>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs {

namespace {

std::string Join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

const char* TypeName(double*) { return "a number"; }
const char* TypeName(int*) { return "an integer"; }
const char* TypeName(bool*) { return "true or false"; }
const char* TypeName(std::string*) { return "a string"; }
const char* TypeName(std::vector<double>*) { return "a list of numbers"; }
const char* TypeName(std::vector<int>*) { return "a list of integers"; }
const char* TypeName(std::array<double, 2>*) { return "a list of 2 numbers"; }

bool ParseDouble(const YAML::Node& n, double* out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s.empty()) return false;
  try {
    size_t pos = 0;
    double v = std::stod(s, &pos);
    if (pos != s.size() || !std::isfinite(v)) return false;
    *out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool ParseInt(const YAML::Node& n, int* out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  try {
    size_t pos = 0;
    long v = std::stol(s, &pos, 10);
    if (pos != s.size() || v < -2147483647L || v > 2147483647L) return false;
    *out = static_cast<int>(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool Convert(const YAML::Node& n, double* out) { return ParseDouble(n, out); }
bool Convert(const YAML::Node& n, int* out) { return ParseInt(n, out); }
bool Convert(const YAML::Node& n, bool* out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s == "true") { *out = true; return true; }
  if (s == "false") { *out = false; return true; }
  return false;
}
bool Convert(const YAML::Node& n, std::string* out) {
  if (!n.IsScalar()) return false;
  *out = n.Scalar();
  return true;
}
template <class T>
bool ConvertList(const YAML::Node& n, std::vector<T>* out) {
  if (!n.IsSequence()) return false;
  std::vector<T> v;
  for (const auto& e : n) {
    T x{};
    if (!Convert(e, &x)) return false;
    v.push_back(x);
  }
  *out = std::move(v);
  return true;
}
bool Convert(const YAML::Node& n, std::vector<double>* out) { return ConvertList(n, out); }
bool Convert(const YAML::Node& n, std::vector<int>* out) { return ConvertList(n, out); }
bool Convert(const YAML::Node& n, std::array<double, 2>* out) {
  std::vector<double> v;
  if (!ConvertList(n, &v) || v.size() != 2) return false;
  (*out)[0] = v[0];
  (*out)[1] = v[1];
  return true;
}

}  // namespace

std::string NodeText(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}

std::string YamlSource::Text(const std::string& path) const {
  auto it = texts_.find(path);
  return it == texts_.end() ? "?" : it->second;
}

void YamlSource::Fail(const std::string& path, const std::string& rule) const {
  throw UserError(file_ + ": " + path + " = " + Text(path) + " " + rule);
}

void YamlSource::FailPlain(const std::string& message) const { throw UserError(file_ + ": " + message); }

YAML::Node LoadYamlString(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw UserError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                    ": YAML syntax error: " + e.msg);
  }
}

YAML::Node LoadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw UserError(path + ": cannot open the scenario file");
  } catch (const YAML::ParserException& e) {
    throw UserError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                    ": YAML syntax error: " + e.msg);
  }
}

void ApplyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UserError("--set " + assignment + ": expected key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw UserError("--set " + assignment + ": empty key in '" + path + "'");
    keys.push_back(k);
  }
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw UserError("--set " + assignment + ": YAML syntax error in the value: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  // yaml-cpp nodes are handles: walk down by reassigning a handle, creating maps on the way.
  YAML::Node cur = root;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    if (!cur.IsMap()) throw UserError("--set " + assignment + ": '" + keys[i - 1] + "' is not a section");
    YAML::Node next = cur[keys[i]];
    if (!next.IsDefined() || next.IsNull()) {
      cur[keys[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[keys[i]];
    }
    if (!next.IsMap()) throw UserError("--set " + assignment + ": '" + keys[i] + "' is not a section");
    cur.reset(next);
  }
  if (!cur.IsMap()) throw UserError("--set " + assignment + ": the parent of '" + keys.back() + "' is not a section");
  cur[keys.back()] = value;
}

YamlMap::YamlMap(const YAML::Node& node, YamlSource* source, std::string path)
    : node_(node), source_(source), path_(std::move(path)) {
  if (node_.IsDefined() && !node_.IsNull()) {
    if (!node_.IsMap()) {
      source_->FailPlain((path_.empty() ? std::string("the scenario") : path_) + " must be a map of keys, not " +
                         NodeText(node_));
    }
    for (const auto& kv : node_) entries_.emplace_back(kv.first.as<std::string>(), kv.second);
  }
}

const YAML::Node* YamlMap::Find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.first == key) return &e.second;
  return nullptr;
}

bool YamlMap::Has(const std::string& key) const { return Find(key) != nullptr; }

std::string YamlMap::PathOf(const std::string& key) const { return Join(path_, key); }

template <class T>
bool YamlMap::Read(const std::string& key, T* out, bool required) {
  read_.insert(key);
  const YAML::Node* n = Find(key);
  const std::string path = PathOf(key);
  if (!n || n->IsNull()) {
    if (required) source_->FailPlain(path + " is required (missing)");
    return false;
  }
  source_->Record(path, NodeText(*n));
  if (!Convert(*n, out)) source_->Fail(path, std::string("must be ") + TypeName(out));
  return true;
}

YamlMap YamlMap::Section(const std::string& key, bool required) {
  read_.insert(key);
  const YAML::Node* n = Find(key);
  if (!n || n->IsNull()) {
    if (required) source_->FailPlain(PathOf(key) + " is required (missing section)");
    return YamlMap(YAML::Node(), source_, PathOf(key));
  }
  source_->Record(PathOf(key), NodeText(*n));
  if (!n->IsMap()) source_->Fail(PathOf(key), "must be a map of keys");
  return YamlMap(*n, source_, PathOf(key));
}

std::vector<YamlMap> YamlMap::SectionList(const std::string& key, bool required) {
  read_.insert(key);
  const YAML::Node* n = Find(key);
  std::vector<YamlMap> out;
  if (!n || n->IsNull()) {
    if (required) source_->FailPlain(PathOf(key) + " is required (missing)");
    return out;
  }
  source_->Record(PathOf(key), NodeText(*n));
  if (!n->IsSequence()) source_->Fail(PathOf(key), "must be a list of maps");
  for (size_t i = 0; i < n->size(); ++i) {
    const std::string p = PathOf(key) + "[" + std::to_string(i) + "]";
    const YAML::Node e = (*n)[i];
    if (!e.IsMap()) {
      source_->Record(p, NodeText(e));
      source_->Fail(p, "must be a map of keys");
    }
    out.emplace_back(e, source_, p);
  }
  return out;
}

void YamlMap::Finish() const {
  for (const auto& e : entries_) {
    if (read_.count(e.first) || e.second.IsNull()) continue;  // null: not given (`--set key=~` removes a key)
    std::string known;
    for (const auto& k : read_) known += (known.empty() ? "" : ", ") + k;
    source_->FailPlain(PathOf(e.first) + " is not a known key" + (known.empty() ? "" : " (known: " + known + ")"));
  }
}

void YamlMap::Fail(const std::string& key, const std::string& rule) const { source_->Fail(PathOf(key), rule); }

void YamlMap::CheckPositive(const std::string& key, double value) const {
  if (!(value > 0)) Fail(key, "must be positive");
}

void YamlMap::CheckNonNegative(const std::string& key, double value) const {
  if (!(value >= 0)) Fail(key, "must be non-negative");
}

void YamlMap::CheckRange(const std::string& key, double value, double lo, double hi) const {
  if (!(value >= lo && value <= hi)) Fail(key, "must lie in [" + FormatDouble(lo) + ", " + FormatDouble(hi) + "]");
}

}  // namespace mrvs

namespace mrvs {
// The inline Required/Optional wrappers in the header call these.
template bool YamlMap::Read(const std::string&, double*, bool);
template bool YamlMap::Read(const std::string&, int*, bool);
template bool YamlMap::Read(const std::string&, bool*, bool);
template bool YamlMap::Read(const std::string&, std::string*, bool);
template bool YamlMap::Read(const std::string&, std::vector<double>*, bool);
template bool YamlMap::Read(const std::string&, std::vector<int>*, bool);
template bool YamlMap::Read(const std::string&, std::array<double, 2>*, bool);
}  // namespace mrvs
