#include "mrvs/summary/sweep_folder.h"

#include <array>

#include "mrvs/common/error.h"
#include "mrvs/io/json.h"

namespace mrvs::summary {

// The text of scripts/plot/run_folder.json (generated at configure time, run_folder_table.cc.in).
extern const char* const kRunFolderTable;

namespace {

// The table's key of each SweepFile and PointFile, in the order of the enums.
constexpr std::array<const char*, 14> kSweepKeys = {
    "plan",         "table",        "page",           "metric_figure",    "fig10_table",
    "fig10_figure", "points",       "camera_workers", "worker_log",       "later_worker_log",
    "slurm",        "slurm_script", "slurm_job",      "slurm_task_output"};
constexpr std::array<const char*, 3> kPointKeys = {"scenario", "status", "log"};
constexpr std::array<const char*, 5> kCompareKeys = {"page", "table", "summary", "errors_figure", "steady_figure"};

struct Table {
  std::vector<SweepFileSpec> folder, point, compare;
  std::vector<std::string> earlier, earlier_compare;
  std::array<std::string, kSweepKeys.size()> folder_names;     // by SweepFile
  std::array<std::string, kPointKeys.size()> point_names;      // by PointFile
  std::array<std::string, kCompareKeys.size()> compare_names;  // by CompareFile
};

// One list of the section: every key of `keys` exactly once (an invariant of the build, as in run_folder.cc).
template <size_t K>
std::vector<SweepFileSpec> ReadList(const io::Json& list, const std::array<const char*, K>& keys,
                                    std::array<std::string, K>* names, const std::string& section) {
  std::vector<SweepFileSpec> out;
  std::array<bool, K> seen{};
  for (const io::Json& f : list) {
    const std::string key = f.at("key").get<std::string>();
    size_t i = 0;
    while (i < K && key != keys[i]) ++i;
    MRVS_CHECK(i < K, "run_folder.json: " + section + ": unknown key " + key);
    MRVS_CHECK(!seen[i], "run_folder.json: " + section + ": key " + key + " twice");
    seen[i] = true;
    out.push_back({key, f.at("name").get<std::string>(), f.at("what").get<std::string>(), f.value("folder", false)});
    (*names)[i] = out.back().name;
  }
  for (size_t i = 0; i < K; ++i)
    MRVS_CHECK(seen[i], "run_folder.json: " + section + ": no entry for " + std::string(keys[i]));
  return out;
}

const Table& TheTable() {
  static const Table table = [] {
    Table t;
    const io::Json all = io::ParseJson(kRunFolderTable);
    const io::Json& j = all.at("sweep");
    t.folder = ReadList(j.at("folder"), kSweepKeys, &t.folder_names, "sweep.folder");
    t.point = ReadList(j.at("point"), kPointKeys, &t.point_names, "sweep.point");
    for (const io::Json& f : j.at("earlier")) t.earlier.push_back(f.at("name").get<std::string>());
    const io::Json& c = all.at("compare");
    t.compare = ReadList(c.at("folder"), kCompareKeys, &t.compare_names, "compare.folder");
    for (const io::Json& f : c.at("earlier")) t.earlier_compare.push_back(f.at("name").get<std::string>());
    return t;
  }();
  return table;
}

// Whether name[n..] is pattern[p..], each "{part}" of the pattern standing for any text.
bool MatchesFrom(const std::string& pattern, size_t p, const std::string& name, size_t n) {
  while (p < pattern.size()) {
    if (pattern[p] == '{') {
      const size_t close = pattern.find('}', p);
      MRVS_CHECK(close != std::string::npos, "sweep file name " + pattern + ": a '{' without its '}'");
      for (size_t k = n; k <= name.size(); ++k)
        if (MatchesFrom(pattern, close + 1, name, k)) return true;
      return false;
    }
    if (n >= name.size() || name[n] != pattern[p]) return false;
    ++p;
    ++n;
  }
  return n == name.size();
}

}  // namespace

const std::vector<SweepFileSpec>& SweepFiles() { return TheTable().folder; }

const std::vector<SweepFileSpec>& PointFiles() { return TheTable().point; }

const std::vector<std::string>& EarlierSweepFiles() { return TheTable().earlier; }

const std::string& FileName(SweepFile f) { return TheTable().folder_names[static_cast<size_t>(f)]; }

const std::string& FileName(PointFile f) { return TheTable().point_names[static_cast<size_t>(f)]; }

std::string InSweep(const std::string& dir, SweepFile f, const NameParts& parts) {
  const std::string& pattern = FileName(f);
  std::string name;
  for (size_t p = 0; p < pattern.size();) {
    if (pattern[p] != '{') {
      name += pattern[p++];
      continue;
    }
    const size_t close = pattern.find('}', p);
    MRVS_CHECK(close != std::string::npos, "sweep file name " + pattern + ": a '{' without its '}'");
    const std::string part = pattern.substr(p + 1, close - p - 1);
    size_t i = 0;
    while (i < parts.size() && parts[i].first != part) ++i;
    MRVS_CHECK(i < parts.size(), "sweep file name " + pattern + ": no text for {" + part + "}");
    name += parts[i].second;
    p = close + 1;
  }
  return dir + "/" + name;
}

std::string PointDir(const std::string& dir, const std::string& point) {
  return InSweep(dir, SweepFile::kPoints) + "/" + point;
}

std::string InPoint(const std::string& point_dir, PointFile f) { return point_dir + "/" + FileName(f); }

const std::vector<SweepFileSpec>& CompareFiles() { return TheTable().compare; }

const std::vector<std::string>& EarlierCompareFiles() { return TheTable().earlier_compare; }

const std::string& FileName(CompareFile f) { return TheTable().compare_names[static_cast<size_t>(f)]; }

std::string InCompare(const std::string& dir, CompareFile f) { return dir + "/" + FileName(f); }

bool Matches(const std::string& pattern, const std::string& name) { return MatchesFrom(pattern, 0, name, 0); }

}  // namespace mrvs::summary
