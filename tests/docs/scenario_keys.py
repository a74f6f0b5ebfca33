#!/usr/bin/env python3
"""docs/SCENARIO.md against the loader: every key the loader writes into a resolved scenario is in the
document's tables, every key of the tables is one the loader writes, and every default the tables give as a
value is the loader's default.

The resolved scenarios are those of three smallest scenario files (only the required keys; a circle, a sine
and a harmonics target, so that each target type's keys appear), printed by `mrvs_run --print-scenario`.
Defaults that the tables give in words (`Tu`, "every k below T0/(2 Ty)", `out/<name>`) or as "—"
(required) are not compared.

usage: scenario_keys.py BIN_DIR SOURCE_DIR      prints "scenario keys: ok (...)" or one line per problem
"""
import os
import re
import subprocess
import sys
import tempfile

import yaml

REQUIRED = """name: smallest
duration_sec: 1.0
plant: {kp: 900, kd: 60}
controller: {type: multirate_feedback_repetitive}
timing: {output_period_sec: 0.04, input_period_sec: 0.01}
"""
TARGETS = {
    "circle": "target: {type: circle, center_m: [0.2854, 0.4022], period_sec: 1.0, radius_m: 0.05}\n",
    "sine": "target: {type: sine, center_m: [0.2854, 0.4022], period_sec: 1.0, amplitude_m: [0.05, 0.0]}\n",
    "harmonics": "target: {type: harmonics, center_m: [0.2854, 0.4022], period_sec: 1.0, "
    "terms: [{k: 1, amplitude_m: [0.05, 0.0]}]}\n",
}
# The keys each smallest file sets itself: their values are the file's, not defaults.
GIVEN = {"name", "duration_sec", "plant.kp", "plant.kd", "controller.type", "timing.output_period_sec",
         "timing.input_period_sec", "target.type", "target.center_m", "target.period_sec", "target.radius_m",
         "target.amplitude_m", "target.terms"}
# Section headings of the tables: the prefix of their short keys ("" where the keys are written whole).
# The other sections ("Limits", ...) hold no key table.
SECTIONS = {"Top level": "", "plant": "plant.", "timing": "timing.", "controller": "controller.", "arm": "arm.",
            "camera": "", "target": "target.", "faults,": ""}


def leaves(node, prefix=""):
    for k, v in node.items():
        path = prefix + k
        if isinstance(v, dict):
            yield from leaves(v, path + ".")
        else:
            yield path, v


def doc_rows(text):
    """(key path, default text or None, rule text) for each key of each table, in the order written."""
    prefix = None
    for line in text.splitlines():
        heading = re.match(r"^## (\S+(?: level)?)", line)
        if heading:
            prefix = SECTIONS.get(heading.group(1))
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("| `") else None
        if not cells or len(cells) < 3 or prefix is None:
            continue
        keys = re.findall(r"`([a-z_.0-9]+)`", cells[0])
        defaults = split_defaults(cells[1], len(keys))
        for i, key in enumerate(keys):
            yield (key if "." in key else prefix + key), defaults[i] if defaults else None, cells[2]


def split_defaults(cell, n):
    """The default of each of n keys in a cell ("640, 480", "1, —, [0, 0]"); None when not one per key."""
    parts, depth, cur = [], 0, ""
    for ch in cell:
        if ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
            continue
        depth += ch == "["
        depth -= ch == "]"
        cur += ch
    parts.append(cur.strip())
    return parts if len(parts) == n else None


def literal(text):
    """A default written as a value ("0.001", "[320, 240]", "`opencv`", "true"), else None."""
    t = text.strip("`").strip()
    if t in ("", "—") or re.search(r"[a-zA-Z]", t) and not re.fullmatch(r"true|false|[a-z_0-9]+", t):
        return None
    try:
        return yaml.safe_load(t)
    except yaml.YAMLError:
        return None


def same(a, b):
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


def main():
    bin_dir, src = sys.argv[1], sys.argv[2]
    resolved, by_kind = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for kind, target in TARGETS.items():
            path = os.path.join(tmp, f"{kind}.yaml")
            with open(path, "w") as f:
                f.write(REQUIRED + target)
            out = subprocess.run([os.path.join(bin_dir, "mrvs_run"), "--config", path, "--print-scenario"],
                                 capture_output=True, text=True, check=False)
            if out.returncode != 0:
                print(f"{kind}: mrvs_run --print-scenario failed: {out.stderr.strip()}")
                return 1
            by_kind[kind] = dict(leaves(yaml.safe_load(out.stdout)))
            for key, value in by_kind[kind].items():
                resolved.setdefault(key, value)
    rows = list(doc_rows(open(os.path.join(src, "docs", "SCENARIO.md"), encoding="utf-8").read()))
    documented = {k for k, _, _ in rows}
    problems = [f"docs/SCENARIO.md: {k} is a key of the resolved scenario but not in the tables"
                for k in resolved if k not in documented]
    problems += [f"docs/SCENARIO.md: {k} is in the tables but not a key the loader writes"
                 for k in sorted(documented) if k not in resolved]
    compared = 0
    for key, default, rule in rows:
        if key in GIVEN or key not in resolved or default is None:
            continue
        want = literal(default)
        if want is None:
            continue
        # A target key of one motion only (the rule names it): that motion's default.
        kind = next((k for k in TARGETS if rule.startswith(k)), None) if key.startswith("target.") else None
        have = by_kind[kind][key] if kind else resolved[key]
        compared += 1
        if not same(want, have):
            problems.append(f"docs/SCENARIO.md: {key} default {default} but the loader's is {have!r}")
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"scenario keys: ok ({len(resolved)} keys documented, {compared} defaults equal the loader's)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
