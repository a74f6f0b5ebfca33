#pragma once
// The loader's message for a scenario with overrides (tests that link mrvs::scenario).
#include <string>
#include <vector>

#include "mrvs/scenario/loader.h"
#include "mrvs/test/test_util.h"

namespace mrvs::test {

/// The UserError of loading `file` with the `--set` overrides, "" when it loads.
inline std::string ScenarioError(const std::vector<std::string>& sets,
                                 const std::string& file = "config/default.yaml") {
  return ErrorOf([&] { scenario::LoadScenario(file, sets); });
}

}  // namespace mrvs::test
