#include "mrvs/io/csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "mrvs/common/error.h"
#include "mrvs/test/failure_util.h"
#include "mrvs/test/test_util.h"

namespace mrvs::io {
namespace {

using test::FreshDir;
using test::ReadFile;
using test::RunErrorOf;

TEST(Csv, WritesShortestRoundTripNumbersAndReadsThemBack) {
  const std::string path = FreshDir() + "/x.csv";
  {
    CsvWriter w(path, {"t_sec", "e_x"});
    w.Row({0.001, 0.1 + 0.2});
    w.Row({1e-20, -3.0});
    EXPECT_EQ(w.rows(), 2u);
  }
  EXPECT_EQ(ReadFile(path), "t_sec,e_x\n0.001,0.30000000000000004\n1e-20,-3\n");
  const CsvTable t = ReadCsv(path);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.Column("e_x")[0], 0.1 + 0.2);  // bit-exact round trip
  EXPECT_EQ(t.Column("t_sec")[1], 1e-20);
  EXPECT_THROW(t.Column("nope"), RunError);
}

TEST(Csv, BadFilesAreRunErrors) {
  EXPECT_THROW(CsvWriter("/nonexistent/dir/x.csv", {"a"}), RunError);
  EXPECT_THROW(ReadCsv("/nonexistent/x.csv"), RunError);
  const std::string path = FreshDir() + "/bad.csv";
  std::ofstream(path) << "a,b\n1,2\n3\n";
  EXPECT_THROW(ReadCsv(path), RunError);
}

TEST(Csv, HeaderIsInTheFileAsSoonAsItIsOpen) {
  const std::string path = FreshDir() + "/x.csv";
  CsvWriter w(path, {"t_sec", "e_x"});
  EXPECT_EQ(ReadFile(path), "t_sec,e_x\n");
  w.Row({1, 2});
  EXPECT_EQ(ReadFile(path), "t_sec,e_x\n");  // rows wait for Flush(), whole
  w.Flush();
  EXPECT_EQ(ReadFile(path), "t_sec,e_x\n1,2\n");
}

TEST(Csv, TextCellsAreQuotedAsRfc4180SaysAndReadBack) {
  const std::string path = FreshDir() + "/x.csv";
  const std::vector<std::string> cells = {"plain", "a,b", "say \"hi\"", "two\nlines", "cr\r", "", "\"", "3.5"};
  {
    CsvWriter w(path, {"c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8"});
    w.TextRow(cells);
    w.Row({1, 2, 3, 4, 5, 6, 7, 8});
    w.Close();
  }
  EXPECT_EQ(ReadFile(path),
            "c1,c2,c3,c4,c5,c6,c7,c8\n"
            "plain,\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\",\"cr\r\",,\"\"\"\",3.5\n"
            "1,2,3,4,5,6,7,8\n");
  const CsvText text = ReadCsvText(path);
  ASSERT_EQ(text.rows.size(), 2u);
  EXPECT_EQ(text.rows[0], cells);
  const CsvTable t = ReadCsv(path);  // the line break inside quotes does not start a row
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_TRUE(std::isnan(t.rows[0][1]));
  EXPECT_EQ(t.rows[0][7], 3.5);
  EXPECT_EQ(t.rows[1][7], 8.0);
  EXPECT_EQ(CsvCell("no quotes needed"), "no quotes needed");
}

TEST(Csv, ReadsCrLfLinesAndRejectsAnOpenQuote) {
  const std::string path = FreshDir() + "/x.csv";
  std::ofstream(path) << "a,b\r\n1,\"x\r\ny\"\r\n";
  const CsvText t = ReadCsvText(path);
  EXPECT_EQ(t.columns, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][1], "x\r\ny");
  std::ofstream(path) << "a,b\n1,\"open\n";
  EXPECT_EQ(RunErrorOf([&] { ReadCsv(path); }), path + ":2: unterminated quoted cell");
}

// ReadCsvColumns reads what ReadCsv reads, column by column: every case of the general reader, the quoted
// files (which it hands to the general reader) included, and lines that cross its 64 KiB buffer.
TEST(Csv, ColumnsAreReadCsvsColumns) {
  const std::string dir = FreshDir();
  std::string long_cell(70000, '7');  // a line longer than the reader's buffer
  std::string many;                   // lines crossing the buffer's end at every offset
  for (int i = 0; i < 5000; ++i)
    many += std::to_string(i * 0.001) + "," + std::to_string(-i) + ",x" + std::to_string(i) + "\n";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"plain", "t_sec,e_x,e_y\n0,1.5,-2\n0.001,1e-20,3\n"},
      {"no_final_newline", "t_sec,e_x,e_y\n0,1,2\n1,2,3"},
      {"crlf", "t_sec,e_x,e_y\r\n0,1,2\r\n1,2,3\r\n"},
      {"odd_cells", "t_sec,e_x,e_y\n+1, 2,0x10\nnan,inf,abc\n,,\n"},
      {"quoted", "t_sec,e_x,e_y\n1,\"2\",3\n4,\"a,b\",6\n"},
      {"quoted_late", "t_sec,e_x,e_y\n1,2,3\n4,5,\"6\"\n"},
      {"other_order", "e_y,junk,t_sec,e_x\n1,z,2,3\n4,w,5,6\n"},
      {"long_line", "t_sec,e_x,e_y\n1," + long_cell + ",3\n4,5,6\n"},
      {"many", "t_sec,e_x,e_y\n" + many},
      {"header_only", "t_sec,e_x,e_y\n"},
  };
  for (const auto& [name, text] : files) {
    const std::string path = dir + "/" + name + ".csv";
    std::ofstream(path, std::ios::binary) << text;
    const CsvTable t = ReadCsv(path);
    const std::vector<std::vector<double>> c = ReadCsvColumns(path, {"t_sec", "e_x", "e_y"});
    ASSERT_EQ(c.size(), 3u) << name;
    for (size_t k = 0; k < 3; ++k) {
      const std::vector<double> want = t.Column(k == 0 ? "t_sec" : k == 1 ? "e_x" : "e_y");
      ASSERT_EQ(c[k].size(), want.size()) << name;
      for (size_t i = 0; i < want.size(); ++i) {
        if (std::isnan(want[i]))
          EXPECT_TRUE(std::isnan(c[k][i])) << name << " row " << i;
        else
          EXPECT_EQ(c[k][i], want[i]) << name << " row " << i;  // bit for bit
      }
    }
  }
  // The same numbers: the odd cells as strtod reads them.
  const auto odd = ReadCsvColumns(dir + "/odd_cells.csv", {"e_y", "t_sec"});
  EXPECT_EQ(odd[0][0], 16.0);
  EXPECT_EQ(odd[1][0], 1.0);
  EXPECT_TRUE(std::isnan(odd[0][1]) && std::isnan(odd[0][2]));
  EXPECT_EQ(ReadCsvColumns(dir + "/long_line.csv", {"e_x"})[0][1], 5.0);
  // The errors: the same as ReadCsv's, with the line of a row of the wrong size.
  std::ofstream(dir + "/short_row.csv") << "a,b\n1,2\n3\n";
  EXPECT_EQ(RunErrorOf([&] { ReadCsvColumns(dir + "/short_row.csv", {"a"}); }),
            RunErrorOf([&] { ReadCsv(dir + "/short_row.csv"); }));
  EXPECT_EQ(RunErrorOf([&] { ReadCsvColumns(dir + "/short_row.csv", {"a"}); }),
            dir + "/short_row.csv:3: 1 cells, header has 2");
  EXPECT_EQ(RunErrorOf([&] { ReadCsvColumns(dir + "/plain.csv", {"t_sec", "nope"}); }), "CSV has no column 'nope'");
  EXPECT_EQ(RunErrorOf([&] { ReadCsvColumns(dir + "/header_only.csv", {"nope"}); }), "CSV has no column 'nope'");
  std::ofstream(dir + "/empty.csv") << "";
  EXPECT_EQ(RunErrorOf([&] { ReadCsvColumns(dir + "/empty.csv", {"a"}); }), dir + "/empty.csv: empty CSV file");
  EXPECT_EQ(RunErrorOf([&] { ReadCsvColumns(dir + "/none.csv", {"a"}); }),
            "cannot read " + dir + "/none.csv: No such file or directory");
}

// A writer killed at any moment of its own work leaves the header and whole rows only, each with its
// newline and every cell, in order. The child writes rows as fast as it can; it is stopped (SIGSTOP) at
// a different time each round and then killed, so that the kill lands wherever its code was, but not
// inside the kernel's copy of a write(2): the kernel ends a killed process's write(2) at a page boundary
// of the file, which no writer can prevent (see csv.h), and which this test would otherwise hit by chance.
TEST(Csv, RowsStayWholeWhenTheWriterIsKilled) {
  const std::string dir = FreshDir();
  for (int attempt = 0; attempt < 20; ++attempt) {
    const std::string path = dir + "/killed" + std::to_string(attempt) + ".csv";
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        CsvWriter w(path, {"i", "a", "b", "c", "d"});
        for (long i = 0;; ++i) {
          const double x = static_cast<double>(i);
          w.Row({x, 0.1 * x, 1.0 / (x + 1), -x, 1e-9 * x});
          if (i % 97 == 96) w.Flush();  // an odd period: flushes end anywhere in the file's pages
        }
      } catch (...) {
        _exit(1);  // never back into the test's code
      }
    }
    auto size = [&] {
      std::error_code ec;
      const auto bytes = std::filesystem::file_size(path, ec);
      return ec ? 0 : bytes;  // not created yet
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (size() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::microseconds(1000 + 1237 * attempt));
    ::kill(pid, SIGSTOP);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, WUNTRACED), pid);
    ASSERT_TRUE(WIFSTOPPED(status));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));

    const std::string text = ReadFile(path);
    ASSERT_FALSE(text.empty());
    ASSERT_EQ(text.back(), '\n') << "the file ends inside a row (" << text.size() << " bytes)";
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line, "i,a,b,c,d");
    long expected = 0;
    while (std::getline(in, line)) {
      ASSERT_EQ(std::count(line.begin(), line.end(), ','), 4) << "row " << expected << ": " << line;
      ASSERT_EQ(std::stod(line.substr(0, line.find(','))), static_cast<double>(expected)) << "rows are consecutive";
      ++expected;
    }
    EXPECT_EQ(expected % 97, 0) << "a flush reaches the file whole";
  }
}

TEST(Csv, FullDeviceIsNamedAtOpen) {
  // /dev/full answers every write with ENOSPC; the header is written at open.
  const std::string error = RunErrorOf([] { CsvWriter w("/dev/full", {"a", "b"}); });
  EXPECT_EQ(error, "cannot write /dev/full: No space left on device");
}

TEST(Csv, UncreatableFileIsNamedWithTheReason) {
  // A folder that is a regular file: refused to root too.
  const std::string file = FreshDir() + "/not_a_folder";
  std::ofstream(file) << "x";
  EXPECT_EQ(RunErrorOf([&] { CsvWriter w(file + "/errors.csv", {"a"}); }),
            "cannot create " + file + "/errors.csv: Not a directory");
  EXPECT_EQ(RunErrorOf([] { CsvWriter w("/nonexistent/dir/x.csv", {"a"}); }),
            "cannot create /nonexistent/dir/x.csv: No such file or directory");
  if (::geteuid() != 0) {  // permissions hold for other users only
    const std::string dir = FreshDir("_ro");
    std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    EXPECT_EQ(RunErrorOf([&] { CsvWriter w(dir + "/errors.csv", {"a"}); }),
              "cannot create " + dir + "/errors.csv: Permission denied");
  }
  const auto ro = test::InOwnMount(test::Mount::kReadOnly, 64, [](const std::string& dir) {
    return RunErrorOf([&] { CsvWriter w(dir + "/errors.csv", {"a"}); }) + "|" + dir;
  });
  if (ro) {
    const std::string dir = ro->substr(ro->find('|') + 1);
    EXPECT_EQ(ro->substr(0, ro->find('|')), "cannot create " + dir + "/errors.csv: Read-only file system");
  }
}

// A write that stops part-way (here: files may not grow past 10 000 bytes, which root cannot escape
// either) is named, and the file is cut back to its last whole row.
TEST(Csv, PartialWriteIsNamedAndCutBackToWholeRows) {
  const std::string path = FreshDir() + "/errors.csv";
  const std::string error = test::WithFileSizeLimit(10'000, [&] {
    CsvWriter w(path, {"i", "x"});
    return RunErrorOf([&] {
      for (long i = 0; i < 100'000; ++i) w.Row({static_cast<double>(i), 0.1 * static_cast<double>(i)});
      w.Close();
    });
  });
  EXPECT_EQ(error, "cannot write " + path + ": File too large");
  const std::string text = ReadFile(path);
  ASSERT_GT(text.size(), 9'900u);  // the rows that fitted are kept
  ASSERT_LE(text.size(), 10'000u);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(ReadCsv(path).rows.size(), static_cast<size_t>(std::count(text.begin(), text.end(), '\n') - 1));
}

// A disk that fills up while rows are written: the error names the file and the reason, the file keeps
// its header and ends with a whole row, and the writer stays failed.
TEST(Csv, FullDiskIsNamedAndLeavesWholeRows) {
  const auto result = test::InOwnMount(test::Mount::kSmall, 256, [](const std::string& dir) {
    const std::string path = dir + "/errors.csv";
    std::string first, again;
    {
      CsvWriter w(path, {"i", "x"});
      first = RunErrorOf([&] {
        for (long i = 0; i < 10'000'000; ++i) w.Row({static_cast<double>(i), 0.1 * static_cast<double>(i)});
      });
      again = RunErrorOf([&] { w.Flush(); });
      w.Close();  // an error already thrown is not thrown again
    }
    const std::string text = ReadFile(path);
    size_t rows = 0, bad = 0;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    for (; std::getline(in, line); ++rows)
      if (std::count(line.begin(), line.end(), ',') != 1) ++bad;
    return first + "\n" + again + "\n" + path + "\n" + (text.back() == '\n' ? "ends whole" : "ends cut") + "\n" +
           std::to_string(rows) + " rows, " + std::to_string(bad) + " bad";
  });
  if (!result) GTEST_SKIP() << "needs a mount namespace (root)";
  std::istringstream in(*result);
  std::string first, again, path, end, rows;
  std::getline(in, first);
  std::getline(in, again);
  std::getline(in, path);
  std::getline(in, end);
  std::getline(in, rows);
  EXPECT_EQ(first, "cannot write " + path + ": No space left on device");
  EXPECT_EQ(again, first);
  EXPECT_EQ(end, "ends whole");
  EXPECT_THAT(rows, ::testing::HasSubstr(" rows, 0 bad"));
  EXPECT_GT(std::stol(rows), 1000) << "the disk held rows before it filled up";
}

}  // namespace
}  // namespace mrvs::io
