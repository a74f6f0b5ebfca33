#include "mrvs/common/cli.h"

#include <cmath>
#include <cstdio>
#include <exception>
#include <set>
#include <sstream>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/process.h"

#ifndef MRVS_VERSION
#define MRVS_VERSION "0.0.0"
#endif

namespace mrvs::cli {

const char* Version() { return MRVS_VERSION; }

std::string OneLine(const std::string& text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else if (u < 0x20 || u == 0x7f)
      out += fmt::format("\\x{:02x}", u);
    else
      out += c;
  }
  return out;
}

std::string Args::Value(const std::string& flag, const std::string& fallback) const {
  auto it = values.find(flag);
  return it == values.end() ? fallback : it->second;
}

std::string Usage(const AppSpec& spec) {
  std::ostringstream o;
  o << spec.name << " " << Version() << " - " << spec.summary << "\n\nusage: " << spec.name;
  if (!spec.subcommands.empty()) o << " SUBCOMMAND";
  o << (spec.config_required ? " --config FILE" : " [--config FILE]") << " [options]\n";
  if (!spec.subcommands.empty()) {
    o << "\nsubcommands:\n";
    for (const auto& s : spec.subcommands) {
      auto it = spec.subcommand_help.find(s);
      o << "  " << s;
      if (it != spec.subcommand_help.end()) o << std::string(s.size() < 20 ? 20 - s.size() : 1, ' ') << it->second;
      o << "\n";
    }
  }
  o << "\noptions:\n"
    << "  --config FILE         scenario file (YAML), e.g. config/default.yaml\n"
    << "  --out DIR             output folder (default: the scenario's output.dir)\n"
    << "  --set KEY.PATH=VALUE  override one scenario value (repeatable), validated like the file\n"
    << "  --check               validate the scenario and exit\n"
    << "  --print-scenario      print the resolved scenario (every key, defaults included) and exit\n";
  for (const auto& f : spec.flags) {
    std::string left = "--" + f.name + (f.value_name.empty() ? "" : " " + f.value_name);
    o << "  " << left << std::string(left.size() < 22 ? 22 - left.size() : 1, ' ') << f.help << "\n";
  }
  o << "  --help                this text\n"
    << "  --version             print the version\n"
    << "\nexit codes: 0 success, 2 bad usage or bad scenario, 1 failure while running\n";
  return o.str();
}

std::string CommandArgs::Value(const std::string& flag, const std::string& fallback) const {
  auto it = values.find(flag);
  return it == values.end() ? fallback : it->second;
}

namespace {

std::string FlagText(const FlagSpec& f) { return "--" + f.name + (f.value_name.empty() ? "" : " " + f.value_name); }

// "  LEFT  HELP", the help from column `column` on, its words wrapped at `width`.
void Row(std::ostringstream& o, const std::string& left, const std::string& help, size_t column = 24,
         size_t width = 110) {
  std::string line = "  " + left;
  line += std::string(line.size() < column ? column - line.size() : 1, ' ');
  const size_t start = line.size();
  std::istringstream words(help);
  std::string word;
  bool first = true;
  while (words >> word) {
    if (!first && line.size() + 1 + word.size() > width) {
      o << line << "\n";
      line = std::string(column, ' ');
      first = true;
    }
    line += (first || line.size() == start ? "" : " ") + word;
    first = false;
  }
  o << line << "\n";
}

}  // namespace

CommandArgs ParseCommand(const CommandSpec& spec, const std::vector<std::string>& args) {
  CommandArgs a;
  const std::string who = spec.name.empty() ? spec.app : spec.name;
  std::set<std::string> given;
  bool options_end = false;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string s = args[i];
    if (options_end || s.rfind("--", 0) != 0) {
      a.positional.push_back(s);
      continue;
    }
    if (s == "--") {
      options_end = true;
      continue;
    }
    std::string inline_value;
    bool has_inline = false;
    if (const size_t eq = s.find('='); eq != std::string::npos) {
      inline_value = s.substr(eq + 1);
      s = s.substr(0, eq);
      has_inline = true;
    }
    const std::string name = s.substr(2);
    const FlagSpec* f = nullptr;
    for (const FlagSpec& fs : spec.flags)
      if (fs.name == name) f = &fs;
    if (!f) throw UserError("unknown option '" + s + "'; see --help");
    if (f->value_name.empty()) {
      if (has_inline) throw UserError(s + " takes no value");
      a.switches[name] = true;
      continue;
    }
    // A flag with one value may be given once: a second one would silently win.
    if (!f->repeatable && !given.insert(name).second) throw UserError(s + " is given more than once; see --help");
    // A value is the next argument, unless that is another option ("--config --check" lacks a file).
    std::string value = inline_value;
    if (!has_inline) {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) throw UserError(s + " needs a value; see --help");
      value = args[++i];
    }
    if (f->non_empty && value.empty()) throw UserError(s + " needs a non-empty value; see --help");
    if (f->repeatable)
      a.lists[name].push_back(value);
    else
      a.values[name] = value;
  }
  for (const FlagSpec& f : spec.flags)
    if (f.required && !a.Has(f.name)) throw UserError(FlagText(f) + " is required; see --help");
  size_t wanted = spec.positionals.size();
  const bool repeated = !spec.positionals.empty() && spec.positionals.back().repeated;
  if (a.positional.size() < wanted) {
    std::string names;
    for (size_t k = 0; k < spec.positionals.size(); ++k)
      names += (k == 0 ? "" : k + 1 == spec.positionals.size() ? " and " : ", ") + spec.positionals[k].name;
    throw UserError(who + " needs " + names + "; see --help");
  }
  if (!repeated && a.positional.size() > wanted)
    throw UserError("unexpected argument '" + a.positional[wanted] + "'; see --help");
  return a;
}

std::string CommandLine(const CommandSpec& spec) {
  std::string line = spec.app + (spec.name.empty() ? "" : " " + spec.name);
  for (const PositionalSpec& p : spec.positionals) line += " " + p.name + (p.repeated ? "..." : "");
  for (const FlagSpec& f : spec.flags) {
    const std::string text = FlagText(f);
    line += " " + (f.required ? text : "[" + text + "]") + (f.repeatable ? "..." : "");
  }
  return line;
}

std::string Wrapped(const std::string& text, size_t indent, size_t width) {
  // Words at spaces, but "[--flag VALUE]" stays whole; the text's own leading spaces stay.
  const size_t lead = text.find_first_not_of(' ');
  std::vector<std::string> words;
  std::string word;
  int depth = 0;
  for (size_t i = lead == std::string::npos ? text.size() : lead; i < text.size(); ++i) {
    const char c = text[i];
    depth += (c == '[') - (c == ']');
    if (c == ' ' && depth == 0) {
      if (!word.empty()) words.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(word);
  std::string out, line(lead == std::string::npos ? 0 : lead, ' ');
  bool has_word = false;  // the line holds a word (a longer word than a line stays whole)
  for (const std::string& w : words) {
    if (has_word && line.size() + 1 + w.size() > width) {
      out += line + "\n";
      line = std::string(indent, ' ');
      has_word = false;
    }
    line += (has_word ? " " : "") + w;
    has_word = true;
  }
  return out + line + "\n";
}

std::string CommandHelp(const CommandSpec& spec) {
  std::ostringstream o;
  const std::string head = "usage: " + spec.app + (spec.name.empty() ? "" : " " + spec.name) + " ";
  o << Wrapped("usage: " + CommandLine(spec), head.size()) << "\n" << spec.summary << "\n";
  if (!spec.positionals.empty()) {
    o << "\narguments:\n";
    for (const PositionalSpec& p : spec.positionals) Row(o, p.name + (p.repeated ? "..." : ""), p.help);
  }
  o << "\noptions:\n";
  for (const FlagSpec& f : spec.flags) Row(o, FlagText(f), f.help + (f.required ? " (required)" : ""));
  Row(o, "--help", "this text");
  Row(o, "--version", "print the version");
  if (!spec.details.empty()) o << "\n" << spec.details;
  return o.str();
}

std::optional<Args> Parse(const AppSpec& spec, int argc, const char* const* argv, int* exit_code) {
  *exit_code = 0;
  Args a;
  a.argv.assign(argv, argv + argc);
  std::vector<std::string> rest(argv + 1, argv + argc);
  for (const auto& s : rest) {
    if (s == "--help" || s == "-h") {
      fmt::print("{}", Usage(spec));
      return std::nullopt;
    }
    if (s == "--version") {
      fmt::print("{} {}{}\n", spec.name, Version(), *GitDescribe() ? fmt::format(" ({})", GitDescribe()) : "");
      return std::nullopt;
    }
  }
  size_t i = 0;
  bool check_only = false;
  for (const auto& s : rest) check_only |= (s == "--check" || s == "--print-scenario");
  if (!spec.subcommands.empty() && !(check_only && (rest.empty() || rest[0].rfind("--", 0) == 0))) {
    if (rest.empty() || rest[0].rfind("--", 0) == 0) {
      std::string list;
      for (const auto& s : spec.subcommands) list += (list.empty() ? "" : ", ") + s;
      throw UserError("a subcommand is required (one of: " + list + "); see --help");
    }
    bool known = false;
    for (const auto& s : spec.subcommands) known |= (s == rest[0]);
    if (!known) throw UserError("unknown subcommand '" + rest[0] + "'; see --help");
    a.subcommand = rest[0];
    i = 1;
  }
  // The options every scenario app shares, then the app's own, parsed as every command's are.
  CommandSpec command;
  command.app = spec.name;
  command.flags = {{"config", "FILE", "", false, /*non_empty=*/true},
                   {"out", "DIR", "", false, /*non_empty=*/true},
                   {"set", "KEY.PATH=VALUE", "", false, false, /*repeatable=*/true},
                   {"check", "", ""},
                   {"print-scenario", "", ""}};
  command.flags.insert(command.flags.end(), spec.flags.begin(), spec.flags.end());
  CommandArgs c =
      ParseCommand(command, std::vector<std::string>(rest.begin() + static_cast<std::ptrdiff_t>(i), rest.end()));
  a.config = c.Value("config");
  if (c.values.count("out")) a.out = c.values["out"];
  if (c.lists.count("set")) a.sets = c.lists["set"];
  a.check = c.switches.count("check") > 0;
  a.print_scenario = c.switches.count("print-scenario") > 0;
  for (const FlagSpec& f : spec.flags) {
    if (c.values.count(f.name)) a.values[f.name] = c.values[f.name];
    if (c.switches.count(f.name)) a.switches[f.name] = true;
  }
  if (spec.config_required && a.config.empty()) throw UserError("--config FILE is required; see --help");
  return a;
}

int RunGuarded(const std::string& app, const std::function<int()>& fn) {
  DieWithLauncher();  // a process of a run ends with its launcher
  try {
    return fn();
  } catch (const UserError& e) {
    // std::fprintf: fmt::print throws when stderr cannot be written, and nothing may leave this guard.
    std::fprintf(stderr, "%s: error: %s\n", app.c_str(), OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {  // RunError and anything else
    std::fprintf(stderr, "%s: error: %s\n", app.c_str(), OneLine(e.what()).c_str());
    return 1;
  }
}

int RunApp(const AppSpec& spec, int argc, const char* const* argv, const std::function<int(const Args&)>& main_fn) {
  return RunGuarded(spec.name, [&] {
    int code = 0;
    auto args = Parse(spec, argc, argv, &code);
    if (!args) return code;
    return main_fn(*args);
  });
}

double ParseNumber(const std::string& flag, const std::string& text) {
  try {
    size_t pos = 0;
    double v = std::stod(text, &pos);
    if (pos == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw UserError(flag + " " + text + ": expected a number");
}

std::pair<double, double> ParsePair(const std::string& flag, const std::string& text) {
  auto comma = text.find(',');
  if (comma == std::string::npos) throw UserError(flag + " " + text + ": expected two numbers X,Y");
  try {
    return {ParseNumber(flag, text.substr(0, comma)), ParseNumber(flag, text.substr(comma + 1))};
  } catch (const UserError&) {
    throw UserError(flag + " " + text + ": expected two numbers X,Y");
  }
}

}  // namespace mrvs::cli
