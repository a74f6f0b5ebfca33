#include "mrvs/common/yaml_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string_view>

#include <fmt/core.h>
#include <yaml-cpp/depthguard.h>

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
  if (s == "true") {
    *out = true;
    return true;
  }
  if (s == "false") {
    *out = false;
    return true;
  }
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

// Appends the flow text of `node` to *out, whole pieces only, while it stays within kFlowTextChars
// characters; false once cut. The cut keeps messages short and bounds the work on nested aliases,
// which are walked as often as they are referenced.
constexpr size_t kFlowTextChars = 60;

bool AppendText(const std::string& text, std::string* out) {
  if (out->size() + text.size() > kFlowTextChars) return false;
  *out += text;
  return true;
}

bool AppendFlow(const YAML::Node& node, std::string* out) {
  if (!node.IsDefined() || node.IsNull()) return AppendText("null", out);
  if (node.IsScalar()) return AppendText(node.Scalar().empty() ? "''" : node.Scalar(), out);
  const bool map = node.IsMap();
  if (!AppendText(map ? "{" : "[", out)) return false;
  bool first = true;
  for (const auto& e : node) {
    if (!first && !AppendText(", ", out)) return false;
    first = false;
    if (map) {
      if (!AppendFlow(e.first, out) || !AppendText(": ", out) || !AppendFlow(e.second, out)) return false;
    } else if (!AppendFlow(e, out)) {
      return false;
    }
  }
  return AppendText(map ? "}" : "]", out);
}

std::string MarkText(const YAML::Mark& mark) { return fmt::format("{}:{}", mark.line + 1, mark.column + 1); }

// The first key of a tree that is not a scalar or repeats a key of its map; `what` names it by its
// key path below `path`.
struct KeyProblem {
  YAML::Mark mark;   // the offending key
  YAML::Mark first;  // a repeated key: its first occurrence (null mark otherwise)
  std::string what;
};

class KeyChecker {
 public:
  std::optional<KeyProblem> Check(const YAML::Node& node, const std::string& path) {
    if (!node.IsMap() && !node.IsSequence()) return std::nullopt;
    // An alias is the anchored node itself: walk each node once, or nested aliases would multiply the work.
    std::vector<YAML::Node>& same_place = seen_[{node.Mark().line, node.Mark().column}];
    for (const YAML::Node& n : same_place)
      if (n.is(node)) return std::nullopt;
    same_place.push_back(node);
    if (node.IsSequence()) {
      size_t i = 0;
      for (const auto& element : node)
        if (auto p = Check(element, fmt::format("{}[{}]", path, i++))) return p;
      return std::nullopt;
    }
    std::map<std::string, YAML::Mark> keys;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        return KeyProblem{kv.first.Mark(), YAML::Mark::null_mark(),
                          fmt::format("key {} {} must be a scalar", ShortText(NodeText(kv.first)),
                                      path.empty() ? "at the top level" : fmt::format("in {}", path))};
      const std::string key_path = Join(path, kv.first.Scalar());
      const auto [it, inserted] = keys.emplace(kv.first.Scalar(), kv.first.Mark());
      if (!inserted)
        return KeyProblem{kv.first.Mark(), it->second, fmt::format("duplicate key {}", ShortText(key_path))};
      if (auto p = Check(kv.second, key_path)) return p;
    }
    return std::nullopt;
  }

 private:
  std::map<std::pair<int, int>, std::vector<YAML::Node>> seen_;
};

// "file: <reason>" for a path that is not a regular file.
void CheckRegularFile(const std::string& path, const struct stat& st) {
  if (S_ISREG(st.st_mode)) return;
  const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : "not a plain file";
  throw UserError(fmt::format("{}: the scenario file must be a regular file, not {}", path, kind));
}

[[noreturn]] void FailTooLarge(const std::string& path, const std::string& size) {
  throw UserError(fmt::format("{}: the scenario file has {} bytes, more than the limit of {} bytes (1 MiB)", path, size,
                              kMaxYamlFileBytes));
}

// Closes a file descriptor on every way out.
struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

// The text of a scenario file: stat first (a directory, FIFO or device is refused without opening
// it), then a non-blocking open and fstat (the path may have changed in between), then at most
// kMaxYamlFileBytes + 1 bytes (a file can grow, and some report no size).
std::string ReadYamlFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw UserError(fmt::format("{}: cannot open the scenario file: {}", path, std::strerror(errno)));
  CheckRegularFile(path, st);
  if (st.st_size > kMaxYamlFileBytes) FailTooLarge(path, fmt::format("{}", st.st_size));
  const FileDescriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (file.fd < 0 || ::fstat(file.fd, &st) != 0)
    throw UserError(fmt::format("{}: cannot open the scenario file: {}", path, std::strerror(errno)));
  CheckRegularFile(path, st);
  std::string text;
  char buf[65536];
  while (static_cast<long long>(text.size()) <= kMaxYamlFileBytes) {
    const ssize_t n = ::read(file.fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw UserError(fmt::format("{}: cannot read the scenario file: {}", path, std::strerror(errno)));
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  if (static_cast<long long>(text.size()) > kMaxYamlFileBytes)
    FailTooLarge(path, fmt::format("more than {}", kMaxYamlFileBytes));
  return text;
}

}  // namespace

std::string ShortText(const std::string& text) {
  if (text.size() <= 80) return text;
  return fmt::format("{}... ({} characters)", std::string_view(text).substr(0, 60), text.size());
}

std::string NodeText(const YAML::Node& node) {
  if (node.IsDefined() && node.IsScalar()) return node.Scalar();
  std::string text;
  if (AppendFlow(node, &text)) return text;
  // Cut: "[0, 1, 2, ..." whether the cut came before an entry or before its separator.
  if (text.size() >= 2 && text.compare(text.size() - 2, 2, ", ") == 0) text.resize(text.size() - 2);
  return text + (text.back() == '[' || text.back() == '{' ? "..." : ", ...");
}

ResolvedNode ResolvedNode::List(std::vector<ResolvedNode> items) {
  ResolvedNode n(Kind::kList, "");
  for (auto& i : items) n.items_.push_back(std::make_unique<ResolvedNode>(std::move(i)));
  return n;
}

ResolvedNode ResolvedNode::Clone() const {
  ResolvedNode n(kind_, text_);
  for (const auto& [key, value] : entries_)
    n.entries_.emplace_back(key, std::make_unique<ResolvedNode>(value->Clone()));
  for (const auto& i : items_) n.items_.push_back(std::make_unique<ResolvedNode>(i->Clone()));
  return n;
}

ResolvedNode& ResolvedNode::Child(const std::string& key) {
  if (kind_ != Kind::kMap) *this = ResolvedNode();
  for (auto& e : entries_)
    if (e.first == key) return *e.second;
  entries_.emplace_back(key, std::make_unique<ResolvedNode>());
  return *entries_.back().second;
}

ResolvedNode& ResolvedNode::Append() {
  if (kind_ != Kind::kList) *this = List({});
  items_.push_back(std::make_unique<ResolvedNode>());
  return *items_.back();
}

ResolvedNode* ResolvedNode::Find(const std::string& path) {
  ResolvedNode* n = this;
  for (size_t begin = 0; n && begin <= path.size();) {
    const size_t dot = std::min(path.find('.', begin), path.size());
    const std::string key = path.substr(begin, dot - begin);
    ResolvedNode* next = nullptr;
    if (n->kind_ == Kind::kMap)
      for (auto& e : n->entries_)
        if (e.first == key) next = e.second.get();
    n = next;
    begin = dot + 1;
  }
  return n;
}

void ResolvedNode::Erase(const std::string& path) {
  const size_t dot = path.rfind('.');
  ResolvedNode* parent = dot == std::string::npos ? this : Find(path.substr(0, dot));
  if (!parent || parent->kind_ != Kind::kMap) return;
  const std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
  auto& es = parent->entries_;
  es.erase(std::remove_if(es.begin(), es.end(), [&](const auto& e) { return e.first == key; }), es.end());
}

void ResolvedNode::Emit(void* emitter) const {
  auto& e = *static_cast<YAML::Emitter*>(emitter);
  switch (kind_) {
    case Kind::kScalar:
      e << text_;
      break;
    case Kind::kText:
      e << YAML::DoubleQuoted << text_;
      break;
    case Kind::kList: {
      const bool flow = std::all_of(items_.begin(), items_.end(),
                                    [](const auto& i) { return i->kind_ == Kind::kScalar || i->kind_ == Kind::kText; });
      if (flow) e << YAML::Flow;
      e << YAML::BeginSeq;
      for (const auto& i : items_) i->Emit(&e);
      e << YAML::EndSeq;
      break;
    }
    case Kind::kMap:
      if (entries_.empty()) e << YAML::Flow;
      e << YAML::BeginMap;
      for (const auto& [key, value] : entries_) {
        e << YAML::Key << key << YAML::Value;
        value->Emit(&e);
      }
      e << YAML::EndMap;
      break;
  }
}

std::string ResolvedNode::Yaml() const {
  YAML::Emitter e;
  Emit(&e);
  return std::string(e.c_str()) + "\n";
}

ResolvedNode ToResolved(double v) { return ResolvedNode::Scalar(FormatDouble(v)); }
ResolvedNode ToResolved(int v) { return ResolvedNode::Scalar(std::to_string(v)); }
ResolvedNode ToResolved(uint64_t v) { return ResolvedNode::Scalar(std::to_string(v)); }
ResolvedNode ToResolved(bool v) { return ResolvedNode::Scalar(v ? "true" : "false"); }
ResolvedNode ToResolved(const std::string& v) { return ResolvedNode::Text(v); }
namespace {
template <class Range>
ResolvedNode ToResolvedList(const Range& values) {
  std::vector<ResolvedNode> items;
  for (const auto& x : values) items.push_back(ToResolved(x));
  return ResolvedNode::List(std::move(items));
}
}  // namespace
ResolvedNode ToResolved(const std::vector<double>& v) { return ToResolvedList(v); }
ResolvedNode ToResolved(const std::vector<int>& v) { return ToResolvedList(v); }
ResolvedNode ToResolved(const std::array<double, 2>& v) { return ToResolvedList(v); }

std::string ResolvedNode::FlowText() const {
  if (kind_ != Kind::kList) return text_;
  // As NodeText: whole items while the text stays within kFlowTextChars, then ", ...".
  std::string out = "[";
  for (size_t i = 0; i < items_.size(); ++i) {
    const std::string item = (i ? ", " : "") + items_[i]->FlowText();
    if (out.size() + item.size() > kFlowTextChars) return out + (i ? ", ..." : "...");
    out += item;
  }
  return out.size() + 1 > kFlowTextChars ? out + ", ..." : out + "]";
}

std::vector<std::pair<std::string, std::string>> ResolvedNode::Leaves() const {
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<std::pair<std::string, const ResolvedNode*>> todo;  // in order: a stack, last first
  const auto push = [&](const std::string& path, const ResolvedNode& n) { todo.emplace_back(path, &n); };
  push("", *this);
  while (!todo.empty()) {
    const std::string path = todo.back().first;
    const ResolvedNode* n = todo.back().second;
    todo.pop_back();
    const auto join = [&path](const std::string& key) { return path.empty() ? key : path + "." + key; };
    if (n->kind_ == Kind::kMap) {
      for (auto it = n->entries_.rbegin(); it != n->entries_.rend(); ++it) push(join(it->first), *it->second);
    } else if (n->kind_ == Kind::kList && std::any_of(n->items_.begin(), n->items_.end(), [](const auto& i) {
                 return i->kind_ == Kind::kMap || i->kind_ == Kind::kList;
               })) {
      for (size_t i = n->items_.size(); i-- > 0;) push(path + "[" + std::to_string(i) + "]", *n->items_[i]);
    } else if (n->kind_ == Kind::kList) {
      std::string text = "[";
      for (size_t i = 0; i < n->items_.size(); ++i) text += (i ? ", " : "") + n->items_[i]->text_;
      out.emplace_back(path, text + "]");
    } else {
      out.emplace_back(path, n->text_);
    }
  }
  return out;
}

std::string YamlSource::Text(const std::string& path) const {
  auto it = texts_.find(path);
  return it == texts_.end() ? "?" : ShortText(it->second);
}

void YamlSource::Fail(const std::string& path, const std::string& rule) const {
  throw UserError(fmt::format("{}: {} = {} {}", file_, path, Text(path), rule));
}

void YamlSource::FailPlain(const std::string& message) const { throw UserError(fmt::format("{}: {}", file_, message)); }

YAML::Node LoadYamlString(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw UserError(fmt::format("{}:{}: YAML syntax error: nested too deeply", file, MarkText(e.mark)));
  } catch (const YAML::ParserException& e) {
    throw UserError(fmt::format("{}:{}: YAML syntax error: {}", file, MarkText(e.mark), e.msg));
  }
  if (auto p = KeyChecker().Check(root, "")) {
    throw UserError(fmt::format("{}:{}: {}{}", file, MarkText(p->mark), p->what,
                                p->first.is_null() ? ""
                                                   : fmt::format(" (first given at line {}, column {})",
                                                                 p->first.line + 1, p->first.column + 1)));
  }
  return root;
}

YAML::Node LoadYamlFile(const std::string& path) { return LoadYamlString(ReadYamlFile(path), path); }

void ApplyOverride(YAML::Node& root, const std::string& assignment, const std::string& file) {
  const std::string where = fmt::format("--set {}: ", ShortText(assignment));
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw UserError(fmt::format("{}expected key.path=value", where));
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (path.front() == '.')
    throw UserError(fmt::format("{}the key path '{}' starts with a dot", where, ShortText(path)));
  if (path.back() == '.') throw UserError(fmt::format("{}the key path '{}' ends with a dot", where, ShortText(path)));
  std::vector<std::string> keys;
  for (size_t begin = 0;;) {
    const size_t dot = path.find('.', begin);
    keys.push_back(path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (keys.back().empty()) throw UserError(fmt::format("{}empty key in '{}'", where, ShortText(path)));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  // YAML reads an empty value as null, which removes the key: an unset shell variable ("key=$X") would
  // leave the default in place without a word. Removing is written out.
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw UserError(fmt::format("{}no value after '=' (to remove the key, write {}=~)", where, ShortText(path)));
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw UserError(fmt::format("{}YAML syntax error in the value: {}", where, e.msg));
  }
  if (auto p = KeyChecker().Check(value, path)) throw UserError(fmt::format("{}{} in the value", where, p->what));
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw UserError(
        fmt::format("{}: {}the scenario must be a map of keys, not {}", file, where, ShortText(NodeText(root))));
  // yaml-cpp nodes are handles: walk down by reassigning a handle, creating maps on the way. Every
  // node reached is a map: the root is, and each step checks the next one.
  YAML::Node cur = root;
  std::string walked;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    walked = Join(walked, keys[i]);
    YAML::Node next = cur[keys[i]];
    if (!next.IsDefined() || next.IsNull()) {
      cur[keys[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[keys[i]];
    }
    if (!next.IsMap())
      throw UserError(fmt::format("{}: {}{} = {} must be a map of keys to set {}", file, where, ShortText(walked),
                                  ShortText(NodeText(next)), ShortText(path)));
    cur.reset(next);
  }
  cur[keys.back()] = value;
}

YamlMap::YamlMap(const YAML::Node& node, YamlSource* source, std::string path)
    : node_(node), source_(source), path_(std::move(path)) {
  if (node_.IsDefined() && !node_.IsNull()) {
    if (!node_.IsMap()) {
      source_->FailPlain(
          fmt::format("{} must be a map of keys, not {}", path_.empty() ? "the scenario" : path_, NodeText(node_)));
    }
    // LoadYamlString refuses these with their line and column; a tree built another way gets them here.
    std::set<std::string> keys;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())
        source_->FailPlain(fmt::format("key {} {} must be a scalar", ShortText(NodeText(kv.first)),
                                       path_.empty() ? "at the top level" : fmt::format("in {}", path_)));
      if (!keys.insert(kv.first.Scalar()).second)
        source_->FailPlain(fmt::format("duplicate key {}", ShortText(PathOf(kv.first.Scalar()))));
      entries_.emplace_back(kv.first.Scalar(), kv.second);
    }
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
    if (required) source_->FailPlain(fmt::format("{} is required (missing)", path));
    return false;
  }
  source_->Record(path, NodeText(*n));
  if (!Convert(*n, out)) source_->Fail(path, fmt::format("must be {}", TypeName(out)));
  return true;
}

YamlMap YamlMap::Section(const std::string& key, bool required) {
  read_.insert(key);
  const YAML::Node* n = Find(key);
  if (!n || n->IsNull()) {
    if (required) source_->FailPlain(fmt::format("{} is required (missing section)", PathOf(key)));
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
    if (required) source_->FailPlain(fmt::format("{} is required (missing)", PathOf(key)));
    return out;
  }
  source_->Record(PathOf(key), NodeText(*n));
  if (!n->IsSequence()) source_->Fail(PathOf(key), "must be a list of maps");
  for (size_t i = 0; i < n->size(); ++i) {
    const std::string p = fmt::format("{}[{}]", PathOf(key), i);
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
    source_->FailPlain(fmt::format("{} is not a known key{}", ShortText(PathOf(e.first)),
                                   known.empty() ? "" : fmt::format(" (known: {})", known)));
  }
}

void YamlMap::Fail(const std::string& key, const std::string& rule) const { source_->Fail(PathOf(key), rule); }

void YamlMap::Fail(const ParamError& error) const {
  const std::string path = PathOf(error.field);
  source_->RecordDefault(path, error.value);
  source_->Fail(path, error.rule);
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
