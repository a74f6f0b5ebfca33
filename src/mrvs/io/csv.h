#pragma once
// CSV logs: a header line of column names, then one row per record. Numbers are written in the shortest
// text that reads back to the same double, so two identical runs give byte-identical files.
#include <cstdio>
#include <string>
#include <vector>

namespace mrvs::io {

class CsvWriter {
 public:
  /// Creates (truncates) `path` and writes the header. RunError if it cannot be opened.
  CsvWriter(const std::string& path, std::vector<std::string> columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// One row; its size must equal the number of columns (a programming error otherwise).
  void Row(const std::vector<double>& values);
  /// A row whose cells are already text (for mixed columns such as a reason string).
  void TextRow(const std::vector<std::string>& cells);
  void Flush();
  void Close();
  const std::string& path() const { return path_; }
  size_t rows() const { return rows_; }

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  size_t rows_ = 0;
};

/// A CSV file read back (numbers only; a non-numeric cell reads as NaN).
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// Index of a column; RunError if absent.
  size_t Index(const std::string& name) const;
  std::vector<double> Column(const std::string& name) const;
};

/// RunError if the file cannot be read or a row has the wrong number of cells.
CsvTable ReadCsv(const std::string& path);

}  // namespace mrvs::io
