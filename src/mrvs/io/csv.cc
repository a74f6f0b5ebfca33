#include "mrvs/io/csv.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::io {

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw RunError("cannot write " + path + ": " + std::strerror(errno));
  TextRow(columns_);
  rows_ = 0;
}

CsvWriter::~CsvWriter() { Close(); }

void CsvWriter::Row(const std::vector<double>& values) {
  MRVS_CHECK(values.size() == columns_.size(), "CSV row size differs from the header of " + path_);
  std::string line;
  line.reserve(values.size() * 12);
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += FormatDouble(values[i]);
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), file_);
  ++rows_;
}

void CsvWriter::TextRow(const std::vector<std::string>& cells) {
  MRVS_CHECK(cells.size() == columns_.size(), "CSV row size differs from the header of " + path_);
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) line += ',';
    line += cells[i];
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), file_);
  ++rows_;
}

void CsvWriter::Flush() {
  if (file_) std::fflush(file_);
}

void CsvWriter::Close() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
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

CsvTable ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RunError("cannot read " + path);
  CsvTable t;
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream ss(s);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!s.empty() && s.back() == ',') cells.push_back("");
    return cells;
  };
  if (!std::getline(in, line)) throw RunError(path + ": empty CSV file");
  t.columns = split(line);
  size_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    auto cells = split(line);
    if (cells.size() != t.columns.size())
      throw RunError(path + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) + " cells, header has " +
                     std::to_string(t.columns.size()));
    std::vector<double> row;
    row.reserve(cells.size());
    for (const auto& c : cells) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      row.push_back((end && *end == '\0' && !c.empty()) ? v : std::nan(""));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace mrvs::io
