#include "mrvs/io/json.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::io {

Json Json::Numbers(const std::vector<double>& v) {
  Json a = Array();
  for (double x : v) a.Push(x);
  return a;
}

Json Json::Object() {
  Json j;
  j.type_ = Type::kObject;
  return j;
}

Json Json::Array() {
  Json j;
  j.type_ = Type::kArray;
  return j;
}

Json& Json::Set(const std::string& key, Json value) {
  MRVS_CHECK(type_ == Type::kObject, "Json::Set on a non-object");
  for (auto& kv : object_)
    if (kv.first == key) {
      kv.second = std::move(value);
      return *this;
    }
  object_.emplace_back(key, std::move(value));
  return *this;
}

Json& Json::Push(Json value) {
  MRVS_CHECK(type_ == Type::kArray, "Json::Push on a non-array");
  array_.push_back(std::move(value));
  return *this;
}

bool Json::Has(const std::string& key) const {
  if (type_ != Type::kObject) return false;
  for (const auto& kv : object_)
    if (kv.first == key) return true;
  return false;
}

const Json& Json::operator[](const std::string& key) const {
  if (type_ != Type::kObject) throw RunError("JSON: not an object (looking for '" + key + "')");
  for (const auto& kv : object_)
    if (kv.first == key) return kv.second;
  throw RunError("JSON: no key '" + key + "'");
}

const Json& Json::operator[](size_t i) const {
  if (type_ != Type::kArray || i >= array_.size()) throw RunError("JSON: index out of range");
  return array_[i];
}

size_t Json::size() const {
  if (type_ == Type::kArray) return array_.size();
  if (type_ == Type::kObject) return object_.size();
  return 0;
}

double Json::AsNumber() const {
  if (type_ == Type::kNull) return std::nan("");  // non-finite numbers are written as null
  if (type_ != Type::kNumber) throw RunError("JSON: not a number");
  return number_;
}

bool Json::AsBool() const {
  if (type_ != Type::kBool) throw RunError("JSON: not a boolean");
  return bool_;
}

const std::string& Json::AsString() const {
  if (type_ != Type::kString) throw RunError("JSON: not a string");
  return string_;
}

namespace {

void EscapeTo(const std::string& s, std::string* out) {
  *out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        *out += "\\\"";
        break;
      case '\\':
        *out += "\\\\";
        break;
      case '\n':
        *out += "\\n";
        break;
      case '\t':
        *out += "\\t";
        break;
      case '\r':
        *out += "\\r";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          *out += buf;
        } else {
          *out += static_cast<char>(c);
        }
    }
  }
  *out += '"';
}

}  // namespace

void Json::DumpTo(std::string* out, int indent, int depth) const {
  const bool pretty = indent >= 0;
  auto newline = [&](int d) {
    if (!pretty) return;
    *out += '\n';
    out->append(static_cast<size_t>(indent * d), ' ');
  };
  switch (type_) {
    case Type::kNull:
      *out += "null";
      break;
    case Type::kBool:
      *out += bool_ ? "true" : "false";
      break;
    case Type::kNumber:
      *out += std::isfinite(number_) ? FormatDouble(number_) : "null";
      break;
    case Type::kString:
      EscapeTo(string_, out);
      break;
    case Type::kArray: {
      // Arrays of numbers stay on one line: matrices read as rows.
      bool flat = true;
      for (const auto& e : array_) flat &= (e.type_ == Type::kNumber || e.type_ == Type::kNull);
      *out += '[';
      for (size_t i = 0; i < array_.size(); ++i) {
        if (i) *out += flat || !pretty ? ", " : ",";
        if (!flat) newline(depth + 1);
        array_[i].DumpTo(out, indent, depth + 1);
      }
      if (!flat && !array_.empty()) newline(depth);
      *out += ']';
      break;
    }
    case Type::kObject: {
      *out += '{';
      for (size_t i = 0; i < object_.size(); ++i) {
        if (i) *out += ',';
        newline(depth + 1);
        EscapeTo(object_[i].first, out);
        *out += pretty ? ": " : ":";
        object_[i].second.DumpTo(out, indent, depth + 1);
      }
      if (!object_.empty()) newline(depth);
      *out += '}';
      break;
    }
  }
}

std::string Json::Dump(int indent) const {
  std::string s;
  DumpTo(&s, indent, 0);
  return s;
}

void WriteJson(const std::string& path, const Json& json) { WriteFileAtomic(path, json.Dump() + "\n"); }

void WriteFileAtomic(const std::string& path, const std::string& text) {
  // The rename would put a regular file in place of whatever `path` is (a folder fails, a device such as
  // /dev/full would be replaced).
  struct stat target;
  if (::stat(path.c_str(), &target) == 0 && !S_ISREG(target.st_mode))
    throw RunError("cannot write " + path + ": not a regular file");
  // A temporary file beside the target, renamed over it once complete and on disk: a reader (or a crash)
  // sees the old file or the new one, never a part. The process id and a counter keep two writers of the
  // same path (processes or threads) apart.
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw RunError("cannot create " + path + ": " + std::strerror(errno));
  auto fail = [&](const std::string& reason) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw RunError("cannot write " + path + ": " + reason);
  };
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      fail(n < 0 ? std::strerror(errno) : "short write");
    }
  }
  if (::fsync(fd) != 0) fail(std::strerror(errno));
  if (::close(fd) != 0 && errno != EINTR) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw RunError("cannot write " + path + ": " + std::strerror(e));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw RunError("cannot write " + path + ": " + std::strerror(e));
  }
}

namespace {

class Parser {
 public:
  explicit Parser(const std::string& s) : s_(s) {}
  Json Parse() {
    Json v = Value();
    Ws();
    if (i_ != s_.size()) Fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) {
    throw RunError("JSON parse error at offset " + std::to_string(i_) + ": " + what);
  }
  void Ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool Eat(char c) {
    Ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!Eat(c)) Fail(std::string("expected '") + c + "'");
  }
  std::string String() {
    Expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) Fail("bad escape");
        char e = s_[i_++];
        switch (e) {
          case 'n':
            out += '\n';
            break;
          case 't':
            out += '\t';
            break;
          case 'r':
            out += '\r';
            break;
          case 'b':
            out += '\b';
            break;
          case 'f':
            out += '\f';
            break;
          case 'u': {
            if (i_ + 4 > s_.size()) Fail("bad \\u escape");
            const int code = std::stoi(s_.substr(i_, 4), nullptr, 16);
            i_ += 4;
            if (code < 0x80) {
              out += static_cast<char>(code);
            } else if (code < 0x800) {
              out += static_cast<char>(0xC0 | (code >> 6));
              out += static_cast<char>(0x80 | (code & 0x3F));
            } else {
              out += static_cast<char>(0xE0 | (code >> 12));
              out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
              out += static_cast<char>(0x80 | (code & 0x3F));
            }
            break;
          }
          default:
            out += e;
        }
      } else {
        out += c;
      }
    }
    if (i_ >= s_.size()) Fail("unterminated string");
    ++i_;
    return out;
  }
  Json Value() {
    Ws();
    if (i_ >= s_.size()) Fail("unexpected end");
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      Json o = Json::Object();
      if (Eat('}')) return o;
      do {
        Ws();
        std::string k = String();
        Expect(':');
        o.Set(k, Value());
      } while (Eat(','));
      Expect('}');
      return o;
    }
    if (c == '[') {
      ++i_;
      Json a = Json::Array();
      if (Eat(']')) return a;
      do a.Push(Value());
      while (Eat(','));
      Expect(']');
      return a;
    }
    if (c == '"') return Json(String());
    if (s_.compare(i_, 4, "true") == 0) {
      i_ += 4;
      return Json(true);
    }
    if (s_.compare(i_, 5, "false") == 0) {
      i_ += 5;
      return Json(false);
    }
    if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
      return Json();
    }
    char* end = nullptr;
    const double v = std::strtod(s_.c_str() + i_, &end);
    if (end == s_.c_str() + i_) Fail("unexpected character");
    i_ = static_cast<size_t>(end - s_.c_str());
    return Json(v);
  }
  const std::string& s_;
  size_t i_ = 0;
};

}  // namespace

Json ParseJson(const std::string& text) { return Parser(text).Parse(); }

Json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RunError("cannot read " + path + ": " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return ParseJson(ss.str());
  } catch (const RunError& e) {
    throw RunError(path + ": " + e.what());
  }
}

}  // namespace mrvs::io
