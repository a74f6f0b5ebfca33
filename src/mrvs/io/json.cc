#include "mrvs/io/json.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

namespace mrvs::io {

std::string DumpJson(const Json& json, int indent) {
  return json.dump(indent, ' ', /*ensure_ascii=*/false, Json::error_handler_t::replace);
}

void WriteJson(const std::string& path, const Json& json) { WriteFileAtomic(path, DumpJson(json, 2) + "\n"); }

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
  const std::string tmp = fmt::format("{}.tmp.{}.{}", path, ::getpid(), counter++);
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

std::string JsonErrorText(const Json::exception& e) {
  const std::string what = e.what();  // "[json.exception.type_error.302] type must be string, but is number"
  const size_t end = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

namespace {

// Refuses text nested deeper than kMaxJsonDepth before it is parsed: the parsed tree's copies and
// destruction recurse once per level, and no document of the project comes near the limit.
void CheckDepth(const std::string& text) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw RunError(fmt::format("JSON nested deeper than {} levels at offset {}", kMaxJsonDepth, i));
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

Json ParseJson(const std::string& text) {
  CheckDepth(text);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte counts the characters read, the offending one included: its offset is one less.
    const size_t offset = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    const size_t line =
        1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
    const size_t newline = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
    const size_t column = newline == std::string::npos ? offset + 1 : offset - newline;
    // "parse error at line 1, column 7: syntax error while parsing value - unexpected '}'; expected ..."
    std::string what = JsonErrorText(e);
    const size_t colon = what.find(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw RunError(fmt::format("JSON parse error at offset {} (line {}, column {}): {}", offset, line, column, what));
  } catch (const Json::exception& e) {  // a number out of range
    throw RunError("JSON parse error: " + JsonErrorText(e));
  }
}

Json ReadJson(const std::string& path, long long max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunError("cannot read " + path + ": " + std::strerror(errno));
  // At most max_bytes + 1 bytes: the file's size on disk may say less than it holds (a file that grows).
  std::string text;
  char buffer[1 << 16];
  while (in && static_cast<long long>(text.size()) <= max_bytes) {
    in.read(buffer, sizeof buffer);
    text.append(buffer, static_cast<size_t>(in.gcount()));
  }
  if (static_cast<long long>(text.size()) > max_bytes)
    throw RunError(fmt::format("{}: more than {} bytes, the limit of this document", path, max_bytes));
  try {
    return ParseJson(text);
  } catch (const RunError& e) {
    throw RunError(path + ": " + e.what());
  }
}

}  // namespace mrvs::io
