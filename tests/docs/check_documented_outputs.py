#!/usr/bin/env python3
"""Checks that the outputs README.md and docs/*.md show are what the program prints.

Usage: check_documented_outputs.py ROOT OUT
Every fenced block in ROOT/README.md and ROOT/docs/*.md that follows a line
`<!-- output: build/PATH -->` must match the file OUT/PATH, which the test wrote by running the
demos into OUT (as `cmake --build build --target demo dem-demo` writes into build/). Words must be
equal, except that numbers agree within a relative 1e-3 (absolute 1e-9), numbers followed by a unit
of time ("s", "min") are times and not compared, and paths are compared by their last component.
Exit 0 when every block matches; otherwise each difference is printed and the exit code is 1.
"""
import os
import re
import sys

MARK = re.compile(r"^<!-- output: build/(\S+) -->\s*$")
NUMBER = re.compile(r"^[\[(]*([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)[\])%,;:]*$")
TIME_UNITS = {"s", "s,", "s)", "min", "min,", "ms", "ms,"}


def blocks(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    out = []
    for i, line in enumerate(lines):
        m = MARK.match(line)
        if not m:
            continue
        if i + 1 >= len(lines) or not lines[i + 1].startswith("```"):
            out.append((i + 1, m.group(1), None))
            continue
        end = i + 2
        while end < len(lines) and not lines[end].startswith("```"):
            end += 1
        out.append((i + 1, m.group(1), "\n".join(lines[i + 2:end])))
    return out


def differences(shown, printed):
    a = shown.split()
    b = printed.split()
    if len(a) != len(b):
        return [f"{len(a)} words shown, {len(b)} printed"]
    found = []
    for k, (x, y) in enumerate(zip(a, b)):
        if x == y:
            continue
        mx, my = NUMBER.match(x), NUMBER.match(y)
        if mx and my:
            if k + 1 < len(a) and a[k + 1] in TIME_UNITS:
                continue
            u, v = float(mx.group(1)), float(my.group(1))
            if abs(u - v) <= 1e-9 + 1e-3 * max(abs(u), abs(v)):
                continue
        if "/" in x and "/" in y and os.path.basename(x) == os.path.basename(y):
            continue
        found.append(f"word {k + 1}: shown '{x}', printed '{y}'")
    return found


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    root, out = sys.argv[1], sys.argv[2]
    pages = [os.path.join(root, "README.md")]
    docs = os.path.join(root, "docs")
    pages += sorted(os.path.join(docs, f) for f in os.listdir(docs) if f.endswith(".md"))
    failures = 0
    checked = 0
    for page in pages:
        for line, name, shown in blocks(page):
            where = f"{os.path.relpath(page, root)}:{line}"
            if shown is None:
                print(f"{where}: the output mark is not followed by a fenced block")
                failures += 1
                continue
            printed_path = os.path.join(out, name)
            if not os.path.exists(printed_path):
                print(f"{where}: {printed_path} was not written by the demos")
                failures += 1
                continue
            diff = differences(shown, open(printed_path, encoding="utf-8").read())
            checked += 1
            if diff:
                failures += 1
                print(f"{where}: the block differs from {name}:")
                for d in diff[:20]:
                    print(f"  {d}")
    print(f"{checked} documented outputs checked, {failures} differ or are missing")
    sys.exit(1 if failures or checked == 0 else 0)


if __name__ == "__main__":
    main()
