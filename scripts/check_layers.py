#!/usr/bin/env python3
"""Layering check: a module of src/mrvs/ includes only its own headers and those of the modules it
depends on, directly or through them, as its CMakeLists.txt declares (`DEPS mrvs::x ...`, and
`mrvs::lcmtypes` for the generated message headers). So no module includes one above it.

usage: check_layers.py [SOURCE_DIR]   prints one line per violation and exits 1, or "layers: ok".
"""
import os
import re
import sys


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    src = os.path.join(root, "src", "mrvs")
    modules = sorted(d for d in os.listdir(src) if os.path.isfile(os.path.join(src, d, "CMakeLists.txt")))
    deps = {}
    for m in modules:
        text = open(os.path.join(src, m, "CMakeLists.txt")).read()
        deps[m] = set(re.findall(r"mrvs::([a-z_]+)", text)) - {m}
    unknown = {d for ds in deps.values() for d in ds} - set(modules) - {"lcmtypes"}
    problems = [f"src/mrvs/*/CMakeLists.txt: unknown module mrvs::{u}" for u in sorted(unknown)]

    def closure(m, seen=()):
        out = set()
        for d in deps.get(m, ()):
            if d in seen:
                problems.append(f"src/mrvs/{m}/CMakeLists.txt: a cycle through mrvs::{d}")
                continue
            out |= {d} | closure(d, seen + (m,))
        return out

    include = re.compile(r'^\s*#\s*include\s+"mrvs/([a-z_]+)/', re.M)
    for m in modules:
        allowed = closure(m) | {m}
        for dirpath, _, files in os.walk(os.path.join(src, m)):
            for f in sorted(files):
                if not f.endswith((".h", ".cc")):
                    continue
                path = os.path.join(dirpath, f)
                text = open(path, encoding="utf-8").read()
                for mm in include.finditer(text):
                    target = mm.group(1)
                    line = text.count("\n", 0, mm.start()) + 1
                    if target in modules and target not in allowed:
                        problems.append(f"{os.path.relpath(path, root)}:{line}: module {m} includes mrvs/{target}/, "
                                        f"which it does not depend on (its DEPS: {', '.join(sorted(deps[m])) or 'none'})")
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"layers: ok ({len(modules)} modules)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
