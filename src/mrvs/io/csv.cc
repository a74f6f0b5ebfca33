#include "mrvs/io/csv.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::io {

namespace {

// Rows wait here until a flush; a full buffer is written out between rows, never inside one.
constexpr size_t kBufferBytes = 64 * 1024;

}  // namespace

std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns)
    : path_(path), columns_(columns.size()) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw RunError("cannot create " + path + ": " + std::strerror(errno));
  try {
    TextRow(columns);
    rows_ = 0;
    Flush();  // a file that exists names its columns, whatever happens later
  } catch (const RunError&) {
    ::close(fd_);
    throw;
  }
}

CsvWriter::~CsvWriter() {
  try {
    Close();
  } catch (const RunError& e) {
    // std::fprintf: fmt::print throws when stderr cannot be written, and a destructor must not throw.
    std::fprintf(stderr, "%s\n", e.what());  // rows were lost: say so even without a Close() call
  }
}

void CsvWriter::Row(const std::vector<double>& values) {
  MRVS_CHECK(values.size() == columns_, "CSV row size differs from the header of " + path_);
  std::string line;
  line.reserve(values.size() * 12);
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += FormatDouble(values[i]);
  }
  line += '\n';
  Append(line);
  ++rows_;
}

void CsvWriter::TextRow(const std::vector<std::string>& cells) {
  MRVS_CHECK(cells.size() == columns_, "CSV row size differs from the header of " + path_);
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) line += ',';
    line += CsvCell(cells[i]);
  }
  line += '\n';
  Append(line);
  ++rows_;
}

void CsvWriter::Append(const std::string& line) {
  if (!error_.empty()) throw RunError(error_);
  MRVS_CHECK(fd_ >= 0, "CSV row after Close() of " + path_);
  if (!buffer_.empty() && buffer_.size() + line.size() > kBufferBytes) Flush();
  buffer_ += line;
}

void CsvWriter::Flush() {
  if (!error_.empty()) throw RunError(error_);
  if (fd_ < 0) return;
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const std::string reason = n < 0 ? std::strerror(errno) : "short write";
    // A write that stopped part-way (the disk filled up) is cut back to its last whole row, so the file
    // still ends with a complete line. Where the file cannot be cut (a device), nothing more can be done.
    const size_t last_newline = done ? buffer_.rfind('\n', done - 1) : std::string::npos;
    const size_t keep = last_newline == std::string::npos ? 0 : last_newline + 1;
    if (keep < done && ::ftruncate(fd_, static_cast<off_t>(file_bytes_ + keep)) != 0) {
      // Not a regular file: the reason above is what matters.
    }
    Fail(reason);
  }
  file_bytes_ += buffer_.size();
  buffer_.clear();
}

void CsvWriter::Close() {
  if (fd_ < 0) return;
  const bool reported = !error_.empty();
  if (!reported) {
    try {
      Flush();
    } catch (const RunError&) {
      ::close(fd_);
      fd_ = -1;
      throw;
    }
  }
  const int rc = ::close(fd_);
  const int close_errno = errno;
  fd_ = -1;
  // Linux releases the descriptor even when close() reports EINTR; the data went through write(2).
  if (rc != 0 && close_errno != EINTR && !reported) Fail(std::strerror(close_errno));
}

void CsvWriter::Fail(const std::string& reason) {
  error_ = "cannot write " + path_ + ": " + reason;
  buffer_.clear();
  throw RunError(error_);
}

size_t CsvTable::Index(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw RunError("CSV has no column '" + name + "'");
}

std::vector<double> CsvTable::Column(const std::string& name) const {
  const size_t i = Index(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[i]);
  return v;
}

namespace {

// Reads CSV records one at a time (RFC 4180: a quoted cell may hold commas, doubled quotes and line
// breaks). Lines may end in LF or CRLF.
class CsvReader {
 public:
  explicit CsvReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw RunError("cannot read " + path + ": " + std::strerror(errno));
  }

  // The next record's cells; false at the end of the file. `first_line` is its line number (1-based).
  bool Next(std::vector<std::string>* cells, size_t* first_line) {
    std::string line;
    if (!std::getline(in_, line)) {
      if (in_.bad()) throw RunError("cannot read " + path_ + ": " + std::strerror(errno));
      return false;
    }
    *first_line = ++line_;
    // The cells' strings are reused from record to record (a number's 17 digits do not fit a short
    // string: a fresh one per cell was an allocation per cell).
    size_t n = 0;
    const auto next_cell = [&]() -> std::string& {
      if (n == cells->size()) cells->emplace_back();
      std::string& c = (*cells)[n];
      c.clear();
      return c;
    };
    std::string* cell = &next_cell();
    bool quoted = false, cell_start = true;
    size_t i = 0;
    while (true) {
      if (i == line.size()) {
        if (!quoted) break;
        // A line break inside quotes belongs to the cell.
        if (!std::getline(in_, line))
          throw RunError(fmt::format("{}:{}: unterminated quoted cell", path_, *first_line));
        ++line_;
        *cell += '\n';
        i = 0;
        continue;
      }
      const char c = line[i++];
      if (quoted) {
        if (c != '"') {
          *cell += c;
        } else if (i < line.size() && line[i] == '"') {
          *cell += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else if (c == '"' && cell_start) {
        quoted = true;
        cell_start = false;
      } else if (c == ',') {
        ++n;
        cell = &next_cell();
        cell_start = true;
      } else if (c == '\r' && i == line.size()) {
        // CRLF line end
      } else {
        // The rest of an unquoted cell, up to the next comma or line end, in one append.
        size_t stop = line.find_first_of(",\r", i);
        if (stop == std::string::npos) stop = line.size();
        cell->append(line, i - 1, stop - (i - 1));
        i = stop;
        cell_start = false;
      }
    }
    cells->resize(n + 1);
    return true;
  }

 private:
  std::string path_;
  std::ifstream in_;
  size_t line_ = 0;
};

// Reads the header into `columns` and calls `row` with each record's cells (checked against the header).
template <typename RowFn>
void ReadRecords(const std::string& path, std::vector<std::string>* columns, RowFn row) {
  CsvReader reader(path);
  size_t line = 0;
  if (!reader.Next(columns, &line)) throw RunError(path + ": empty CSV file");
  std::vector<std::string> cells;
  while (reader.Next(&cells, &line)) {
    if (cells.size() != columns->size())
      throw RunError(fmt::format("{}:{}: {} cells, header has {}", path, line, cells.size(), columns->size()));
    row(cells);
  }
}

// A cell's number; NaN for a cell that is not one.
double CellNumber(const std::string& c) {
  // from_chars for the usual cell (several times faster); strtod for what only it reads (a leading '+' or
  // blank, hexadecimal), so that every cell reads as before.
  double v = 0.0;
  const auto [at, ec] = std::from_chars(c.data(), c.data() + c.size(), v);
  if (ec == std::errc() && at == c.data() + c.size() && !c.empty()) return v;
  char* end = nullptr;
  v = std::strtod(c.c_str(), &end);
  return (end && *end == '\0' && !c.empty()) ? v : std::nan("");
}

}  // namespace

CsvTable ReadCsv(const std::string& path) {
  CsvTable t;
  ReadRecords(path, &t.columns, [&](const std::vector<std::string>& cells) {
    std::vector<double> row;
    row.reserve(cells.size());
    for (const auto& c : cells) row.push_back(CellNumber(c));
    t.rows.push_back(std::move(row));
  });
  return t;
}

namespace {

// The lines of a file, as getline gives them (no line after a final line break), read through one
// buffer that is reused: reading a whole file into fresh memory costs a page fault per 4 KiB, which on
// some virtual machines is most of the time of a read.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    if (fd_ < 0) throw RunError("cannot read " + path + ": " + std::strerror(errno));
  }
  ~LineReader() { ::close(fd_); }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // The next line [*b, *e) without its line break; valid until the next call. False at the end.
  bool Next(const char** b, const char** e) {
    while (true) {
      const char* nl = static_cast<const char*>(std::memchr(buf_.data() + start_, '\n', end_ - start_));
      if (nl != nullptr || (eof_ && start_ < end_)) {
        *b = buf_.data() + start_;
        *e = nl != nullptr ? nl : buf_.data() + end_;
        start_ = nl != nullptr ? static_cast<size_t>(nl - buf_.data()) + 1 : end_;
        return true;
      }
      if (eof_) return false;
      // Keep the partial line, at the front; a line longer than the buffer doubles it.
      std::memmove(buf_.data(), buf_.data() + start_, end_ - start_);
      end_ -= start_;
      start_ = 0;
      if (end_ == buf_.size()) buf_.resize(2 * buf_.size());
      ssize_t n;
      do {
        n = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
      } while (n < 0 && errno == EINTR);
      if (n < 0) throw RunError("cannot read " + path_ + ": " + std::strerror(errno));
      if (n == 0) eof_ = true;
      end_ += static_cast<size_t>(n);
    }
  }

 private:
  std::string path_;
  int fd_;
  std::vector<char> buf_ = std::vector<char>(1 << 16);
  size_t start_ = 0, end_ = 0;
  bool eof_ = false;
};

// ReadCsvColumns for a file without a double quote: the same cells as the general reader's, split in
// place (no string per cell), only the wanted ones converted. False at the first quote (the general reader
// reads the file then).
bool ReadUnquotedColumns(const std::string& path, const std::vector<std::string>& columns,
                         std::vector<std::vector<double>>* out) {
  LineReader in(path);
  const char *b = nullptr, *e = nullptr;
  auto trim_cr = [&] {
    if (e > b && *(e - 1) == '\r') --e;  // CRLF
  };
  if (!in.Next(&b, &e)) throw RunError(path + ": empty CSV file");
  trim_cr();
  if (std::memchr(b, '"', static_cast<size_t>(e - b)) != nullptr) return false;
  CsvTable header;
  for (const char* c = b;;) {
    const char* comma = static_cast<const char*>(std::memchr(c, ',', static_cast<size_t>(e - c)));
    header.columns.emplace_back(c, comma ? comma : e);
    if (!comma) break;
    c = comma + 1;
  }
  std::vector<int> slot(header.columns.size(), -1);  // cell index -> wanted column, or -1
  for (size_t i = 0; i < columns.size(); ++i) slot[header.Index(columns[i])] = static_cast<int>(i);
  out->assign(columns.size(), {});
  // Room for as many rows as lines of the header's length would fill the file (rows are longer than the
  // header in the project's files): the columns grow without copies, each page written once.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && st.st_size > 0)
    for (auto& column : *out) column.reserve(static_cast<size_t>(st.st_size) / static_cast<size_t>(e - b + 1) + 1);
  std::string cell;  // a cell from_chars does not read whole, for CellNumber
  for (size_t line_no = 2; in.Next(&b, &e); ++line_no) {
    trim_cr();
    if (std::memchr(b, '"', static_cast<size_t>(e - b)) != nullptr) return false;
    size_t n = 0;
    for (const char* c = b;; ++n) {
      const char* comma = static_cast<const char*>(std::memchr(c, ',', static_cast<size_t>(e - c)));
      const char* end = comma ? comma : e;
      if (n < slot.size() && slot[n] >= 0) {
        double v = 0.0;
        const auto [at, ec] = std::from_chars(c, end, v);
        if (ec != std::errc() || at != end || c == end) {
          cell.assign(c, end);
          v = CellNumber(cell);
        }
        (*out)[static_cast<size_t>(slot[n])].push_back(v);
      }
      if (!comma) break;
      c = comma + 1;
    }
    if (n + 1 != header.columns.size())
      throw RunError(fmt::format("{}:{}: {} cells, header has {}", path, line_no, n + 1, header.columns.size()));
  }
  return true;
}

}  // namespace

std::vector<std::vector<double>> ReadCsvColumns(const std::string& path, const std::vector<std::string>& columns) {
  std::vector<std::vector<double>> out;
  if (ReadUnquotedColumns(path, columns, &out)) return out;
  const CsvTable t = ReadCsv(path);
  out.clear();
  for (const std::string& c : columns) out.push_back(t.Column(c));
  return out;
}

CsvText ReadCsvText(const std::string& path) {
  CsvText t;
  ReadRecords(path, &t.columns, [&](const std::vector<std::string>& cells) { t.rows.push_back(cells); });
  return t;
}

}  // namespace mrvs::io
