#include "mrvs/io/csv.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mrvs/common/error.h"

namespace mrvs::io {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Csv, WritesShortestRoundTripNumbersAndReadsThemBack) {
  const std::string path = (std::filesystem::temp_directory_path() / "mrvs_csv_test.csv").string();
  {
    CsvWriter w(path, {"t_sec", "e_x"});
    w.Row({0.001, 0.1 + 0.2});
    w.Row({1e-20, -3.0});
    EXPECT_EQ(w.rows(), 2u);
  }
  EXPECT_EQ(Slurp(path), "t_sec,e_x\n0.001,0.30000000000000004\n1e-20,-3\n");
  const CsvTable t = ReadCsv(path);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.Column("e_x")[0], 0.1 + 0.2);  // bit-exact round trip
  EXPECT_EQ(t.Column("t_sec")[1], 1e-20);
  EXPECT_THROW(t.Column("nope"), RunError);
}

TEST(Csv, BadFilesAreRunErrors) {
  EXPECT_THROW(CsvWriter("/nonexistent/dir/x.csv", {"a"}), RunError);
  EXPECT_THROW(ReadCsv("/nonexistent/x.csv"), RunError);
  const std::string path = (std::filesystem::temp_directory_path() / "mrvs_csv_bad.csv").string();
  std::ofstream(path) << "a,b\n1,2\n3\n";
  EXPECT_THROW(ReadCsv(path), RunError);
}

}  // namespace
}  // namespace mrvs::io
