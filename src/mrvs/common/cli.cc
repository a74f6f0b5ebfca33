#include "mrvs/common/cli.h"

#include <cmath>
#include <cstdio>
#include <exception>
#include <set>
#include <sstream>

#include <fmt/core.h>

#include "mrvs/common/error.h"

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
  // A value is the next argument, unless that is another option ("--config --check" lacks a file).
  auto need_value = [&](const std::string& flag) -> std::string {
    if (i + 1 >= rest.size() || rest[i + 1].rfind("--", 0) == 0) throw UserError(flag + " needs a value; see --help");
    return rest[++i];
  };
  // A flag with one value may be given once: a second one would silently win.
  std::set<std::string> given;
  auto once = [&](const std::string& flag) {
    if (!given.insert(flag).second) throw UserError(flag + " is given more than once; see --help");
  };
  for (; i < rest.size(); ++i) {
    std::string s = rest[i];
    std::string inline_value;
    bool has_inline = false;
    if (s.rfind("--", 0) == 0) {
      auto eq = s.find('=');
      if (eq != std::string::npos && s.rfind("--set", 0) != 0) {
        inline_value = s.substr(eq + 1);
        s = s.substr(0, eq);
        has_inline = true;
      }
    }
    auto value = [&](const std::string& flag) { return has_inline ? inline_value : need_value(flag); };
    auto path_value = [&](const std::string& flag) {
      once(flag);
      std::string v = value(flag);
      if (v.empty()) throw UserError(flag + " needs a non-empty value; see --help");
      return v;
    };
    if (s == "--config") {
      a.config = path_value(s);
    } else if (s == "--out") {
      a.out = path_value(s);
    } else if (s == "--set") {
      a.sets.push_back(need_value(s));
    } else if (s.rfind("--set=", 0) == 0) {
      a.sets.push_back(s.substr(6));
    } else if (s == "--check") {
      a.check = true;
    } else if (s == "--print-scenario") {
      a.print_scenario = true;
    } else if (s.rfind("--", 0) == 0) {
      const std::string name = s.substr(2);
      const FlagSpec* f = nullptr;
      for (const auto& fs : spec.flags)
        if (fs.name == name) f = &fs;
      if (!f) throw UserError("unknown option '" + s + "'; see --help");
      if (f->value_name.empty()) {
        if (has_inline) throw UserError(s + " takes no value");
        a.switches[name] = true;
      } else {
        once(s);
        a.values[name] = value(s);
      }
    } else {
      throw UserError("unexpected argument '" + s + "'; see --help");
    }
  }
  if (spec.config_required && a.config.empty()) throw UserError("--config FILE is required; see --help");
  return a;
}

int RunGuarded(const std::string& app, const std::function<int()>& fn) {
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
