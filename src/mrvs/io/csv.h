#pragma once
// CSV logs: a header line of column names, then one row per record. Numbers are written in the shortest
// text that reads back to the same double, so two identical runs give byte-identical files. Text cells
// that hold a comma, a double quote, CR or LF are quoted as RFC 4180 says; ReadCsv reads them back.
//
// The file never ends inside a row: rows are buffered here, whole, and reach the file only as whole
// lines (one write(2) of complete rows at Flush() or when the buffer is full; no stdio buffer that could
// split a row). A process killed at any moment leaves the header and the rows written by its last
// flushes. A write that fails part-way (a full disk) is cut back to its last complete row before the
// error is thrown. One window stays open, in the kernel: a SIGKILL that arrives while write(2) copies a
// flush into the page cache ends that write(2) at a page boundary of the file, possibly inside a row.
// No append with write(2) can close it; it lasts the microseconds of the copy, once per flush.
#include <string>
#include <vector>

namespace mrvs::io {

class CsvWriter {
 public:
  /// Creates (truncates) `path` and writes the header to the file at once.
  /// RunError "cannot create PATH: REASON" if it cannot be created, "cannot write PATH: REASON" if the
  /// header cannot be written.
  CsvWriter(const std::string& path, std::vector<std::string> columns);
  /// Closes; a failure here is printed on stderr (a destructor does not throw): call Close() to get it.
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// One row; its size must equal the number of columns (a programming error otherwise).
  /// RunError "cannot write PATH: REASON" when a full buffer cannot be written.
  void Row(const std::vector<double>& values);
  /// A row of text cells (for mixed columns such as a reason string), quoted where needed.
  void TextRow(const std::vector<std::string>& cells);
  /// Writes the buffered rows. RunError "cannot write PATH: REASON" on any write error (short write,
  /// ENOSPC, EIO). After a failure the writer stays failed: later rows and flushes throw the same error.
  void Flush();
  /// Flushes and closes. RunError on a new failure; after a failure already thrown it only releases the
  /// file, so that cleanup after an error does not throw again.
  void Close();
  const std::string& path() const { return path_; }
  size_t rows() const { return rows_; }

 private:
  void Append(const std::string& line);
  [[noreturn]] void Fail(const std::string& reason);

  std::string path_;
  size_t columns_ = 0;
  int fd_ = -1;
  std::string buffer_;     // whole rows not yet written
  size_t file_bytes_ = 0;  // bytes in the file, all of them whole rows
  std::string error_;      // the first failure; empty while healthy
  size_t rows_ = 0;
};

/// One cell as CSV text: unchanged, or in double quotes (inner quotes doubled) when it holds a comma,
/// a double quote, CR or LF.
std::string CsvCell(const std::string& text);

/// A CSV file read back (numbers only; a non-numeric cell reads as NaN).
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// Index of a column; RunError if absent.
  size_t Index(const std::string& name) const;
  std::vector<double> Column(const std::string& name) const;
};

/// A CSV file read back as text cells (quoted cells unquoted).
struct CsvText {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

/// RunError if the file cannot be read or a row has the wrong number of cells.
CsvTable ReadCsv(const std::string& path);
/// Only the named columns, in that order, each a vector of its rows' numbers (the same numbers as
/// ReadCsv's; the other cells are not converted). RunError as ReadCsv, and naming a column the header
/// lacks.
std::vector<std::vector<double>> ReadCsvColumns(const std::string& path, const std::vector<std::string>& columns);
/// The same, keeping every cell's text.
CsvText ReadCsvText(const std::string& path);

}  // namespace mrvs::io
