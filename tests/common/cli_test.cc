#include "mrvs/common/cli.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"

namespace mrvs::cli {
namespace {

using ::testing::HasSubstr;

AppSpec Spec() {
  AppSpec s;
  s.name = "app";
  s.summary = "test";
  s.flags = {{"lcm-url", "URL", "LCM URL"}, {"realtime", "", "pace"}};
  return s;
}

std::optional<Args> P(const AppSpec& spec, std::vector<const char*> argv) {
  argv.insert(argv.begin(), "app");
  int code = -1;
  return Parse(spec, static_cast<int>(argv.size()), argv.data(), &code);
}

TEST(Cli, ParsesCommonAndAppFlags) {
  auto a = P(Spec(), {"--config", "c.yaml", "--out", "o", "--set", "a.b=1", "--set=c.d=2", "--check",
                      "--lcm-url=udpm://239.1.1.1:7667", "--realtime"});
  ASSERT_TRUE(a);
  EXPECT_EQ(a->config, "c.yaml");
  EXPECT_EQ(*a->out, "o");
  EXPECT_EQ(a->sets, (std::vector<std::string>{"a.b=1", "c.d=2"}));
  EXPECT_TRUE(a->check);
  EXPECT_EQ(a->Value("lcm-url"), "udpm://239.1.1.1:7667");
  EXPECT_TRUE(a->Has("realtime"));
}

TEST(Cli, BadUsageIsAUserError) {
  EXPECT_THROW(P(Spec(), {"--config"}), UserError);
  EXPECT_THROW(P(Spec(), {"--bogus"}), UserError);
  EXPECT_THROW(P(Spec(), {}), UserError);  // --config is required
  EXPECT_THROW(P(Spec(), {"--config", "c", "--realtime=1"}), UserError);
  AppSpec sub = Spec();
  sub.subcommands = {"design", "simulate"};
  EXPECT_THROW(P(sub, {"--config", "c"}), UserError);
  EXPECT_THROW(P(sub, {"nope", "--config", "c"}), UserError);
  EXPECT_EQ(P(sub, {"design", "--config", "c"})->subcommand, "design");
  EXPECT_EQ(P(sub, {"--config", "c", "--check"})->subcommand, "");
}

std::string UsageError(const AppSpec& spec, std::vector<const char*> argv) {
  try {
    P(spec, std::move(argv));
  } catch (const UserError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Cli, FlagsWithOneValueAreGivenOnceAndNotEmpty) {
  EXPECT_EQ(UsageError(Spec(), {"--config", "a.yaml", "--config", "b.yaml"}),
            "--config is given more than once; see --help");
  EXPECT_EQ(UsageError(Spec(), {"--config", "a.yaml", "--out", "o", "--out=p"}),
            "--out is given more than once; see --help");
  EXPECT_EQ(UsageError(Spec(), {"--config", "c", "--lcm-url", "u1", "--lcm-url=u2"}),
            "--lcm-url is given more than once; see --help");
  EXPECT_EQ(UsageError(Spec(), {"--config="}), "--config needs a non-empty value; see --help");
  EXPECT_EQ(UsageError(Spec(), {"--config", "c", "--out", ""}), "--out needs a non-empty value; see --help");
  // The next argument is another option, not the value.
  EXPECT_EQ(UsageError(Spec(), {"--config", "--check"}), "--config needs a value; see --help");
  EXPECT_EQ(UsageError(Spec(), {"--config", "c", "--set", "--check"}), "--set needs a value; see --help");
  // Switches and --set may repeat.
  EXPECT_EQ(
      P(Spec(), {"--config", "c", "--check", "--check", "--realtime", "--realtime", "--set", "a=1", "--set", "a=2"})
          ->sets.size(),
      2u);
}

TEST(Cli, ErrorsAreOneLine) {
  const char* argv[] = {"app", "--config", "c"};
  testing::internal::CaptureStderr();
  EXPECT_EQ(RunApp(Spec(), 3, argv, [](const Args&) -> int { throw UserError("name = a\nb\r\x1b[31m is bad"); }), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "app: error: name = a\\nb\\r\\x1b[31m is bad\n");
}

TEST(Cli, HelpAndVersionExitZero) {
  testing::internal::CaptureStdout();
  EXPECT_FALSE(P(Spec(), {"--help"}));
  EXPECT_THAT(testing::internal::GetCapturedStdout(), ::testing::HasSubstr("usage: app --config FILE"));
}

TEST(Cli, RunAppMapsErrorsToExitCodes) {
  const char* argv[] = {"app", "--config", "c"};
  EXPECT_EQ(RunApp(Spec(), 3, argv, [](const Args&) -> int { throw UserError("bad"); }), 2);
  EXPECT_EQ(RunApp(Spec(), 3, argv, [](const Args&) -> int { throw RunError("failed"); }), 1);
  EXPECT_EQ(RunApp(Spec(), 3, argv, [](const Args&) -> int { throw std::runtime_error("x"); }), 1);
  EXPECT_EQ(RunApp(Spec(), 3, argv, [](const Args&) { return 0; }), 0);
}

TEST(Cli, ParsesNumberPairs) {
  EXPECT_EQ(ParsePair("--p_WC", "0.1,-2").second, -2.0);
  EXPECT_THROW(ParsePair("--p_WC", "0.1"), UserError);
  EXPECT_THROW(ParsePair("--p_WC", "a,b"), UserError);
  EXPECT_THROW(ParseNumber("--theta", "1x"), UserError);
}

// The commands that take folders and files (mrvs_sweep's subcommands, mrvs_compare), parsed by the same
// code as the scenario apps.
CommandSpec Sweepish() {
  CommandSpec c;
  c.app = "tool";
  c.name = "run-point";
  c.summary = "Runs one point.";
  c.positionals = {{"DIR", "the folder"}, {"INDEX", "the point"}};
  c.flags = {{"out", "DIR", "where", /*required=*/true, /*non_empty=*/true},
             {"label", "L", "a label, any number of times", false, false, /*repeatable=*/true},
             {"jobs", "N", "how many"},
             {"force", "", "again"}};
  return c;
}

std::string CommandError(const std::vector<std::string>& args) {
  return test::ErrorOf([&] { ParseCommand(Sweepish(), args); });
}

TEST(Command, TakesPositionalsFlagsInlineValuesAndRepeatsInOrder) {
  const CommandArgs a =
      ParseCommand(Sweepish(), {"d", "--out=o", "--label", "x", "3", "--force", "--label=", "--jobs", "2"});
  EXPECT_EQ(a.positional, (std::vector<std::string>{"d", "3"}));
  EXPECT_EQ(a.Value("out"), "o");
  EXPECT_EQ(a.Value("jobs"), "2");
  EXPECT_EQ(a.lists.at("label"), (std::vector<std::string>{"x", ""}));
  EXPECT_TRUE(a.Has("force"));
  EXPECT_FALSE(a.Has("nothing"));
  // After "--", everything is a positional.
  EXPECT_EQ(ParseCommand(Sweepish(), {"--out", "o", "--", "--d", "-1"}).positional,
            (std::vector<std::string>{"--d", "-1"}));
}

TEST(Command, RefusesBadUsageInOneLineEach) {
  EXPECT_EQ(CommandError({"d", "1", "--bogus"}), "unknown option '--bogus'; see --help");
  EXPECT_EQ(CommandError({"d", "1", "--out"}), "--out needs a value; see --help");
  EXPECT_EQ(CommandError({"d", "1", "--out", "--force"}), "--out needs a value; see --help");
  EXPECT_EQ(CommandError({"d", "1", "--out", "a", "--out", "b"}), "--out is given more than once; see --help");
  EXPECT_EQ(CommandError({"d", "1", "--out="}), "--out needs a non-empty value; see --help");
  EXPECT_EQ(CommandError({"d", "1", "--out", "o", "--force=yes"}), "--force takes no value");
  EXPECT_EQ(CommandError({"d", "1"}), "--out DIR is required; see --help");
  EXPECT_EQ(CommandError({"d", "--out", "o"}), "run-point needs DIR and INDEX; see --help");
  EXPECT_EQ(CommandError({"d", "1", "2", "--out", "o"}), "unexpected argument '2'; see --help");
}

TEST(Command, HelpNamesEveryArgumentAndOptionWithinItsWidth) {
  const std::string help = CommandHelp(Sweepish());
  EXPECT_THAT(help, HasSubstr("usage: tool run-point DIR INDEX --out DIR [--label L]... [--jobs N] [--force]\n"));
  for (const char* s : {"DIR ", "INDEX ", "--out DIR ", "--label L ", "--jobs N ", "--force ", "--help ", "(required)"})
    EXPECT_THAT(help, HasSubstr(s));
  CommandSpec wide = Sweepish();
  wide.flags[0].help = std::string(300, 'x').replace(100, 1, " ").replace(200, 1, " ");
  for (size_t at = 0, next = 0; at < CommandHelp(wide).size(); at = next + 1) {
    const std::string text = CommandHelp(wide);
    next = text.find('\n', at);
    EXPECT_LE(next - at, 110u + 24u) << text.substr(at, next - at);  // a word longer than a line stays whole
  }
  EXPECT_EQ(Wrapped("usage: a [--b C] [--d E]", 9, 16), "usage: a [--b C]\n         [--d E]\n");
  EXPECT_EQ(Wrapped("usage: a [--b C] [--d E]", 9, 15), "usage: a\n         [--b C]\n         [--d E]\n");
  EXPECT_EQ(Wrapped("       b c", 7, 80), "       b c\n");  // its own leading spaces stay
}

}  // namespace
}  // namespace mrvs::cli
