#!/usr/bin/env python3
"""The house's numbers (issue 21's closing note): production functions over 80 lines, lines per
room, README lines. Production code: every crate's src/ except tests (`#[cfg(test)]` modules,
`tests.rs` files), examples and benches. A function's length counts from its `fn` line to its
closing brace at the same indentation.

Usage: scripts/house_numbers.py [--limit 80] [--list]
"""
import argparse
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FN = re.compile(r"^(\s*)(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?(extern\s+\"C\"\s+)?fn\s+(\w+)")


def production_files():
    out = subprocess.run(["git", "ls-files", "*.rs"], cwd=ROOT, capture_output=True, text=True).stdout
    for f in out.split():
        p = Path(f)
        parts = p.parts
        if "src" not in parts or "tests" in parts or "examples" in parts or "benches" in parts:
            continue
        if p.name == "tests.rs" or parts[0] in ("xtask",) or "bench" in parts:
            continue
        yield p


def functions(path):
    lines = (ROOT / path).read_text().splitlines()
    test_from = None
    for i, l in enumerate(lines):
        if l.strip().startswith("#[cfg(test)]"):
            test_from = i
            break
    end = test_from if test_from is not None else len(lines)
    i = 0
    while i < end:
        m = FN.match(lines[i])
        if m and not lines[i].rstrip().endswith(";"):
            indent = m.group(1)
            j = i
            while j < end and not (lines[j].startswith(indent + "}") and len(lines[j].rstrip()) == len(indent) + 1):
                j += 1
            yield m.group(8), i + 1, j - i + 1
            i += 1
        else:
            i += 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=int, default=80)
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    long = []
    rooms = {}
    for p in production_files():
        text = (ROOT / p).read_text().splitlines()
        rooms[p.parts[0]] = rooms.get(p.parts[0], 0) + len(text)
        for name, line, n in functions(p):
            if n > a.limit:
                long.append((n, f"{p}:{line}", name))
    long.sort(reverse=True)
    print(f"production functions over {a.limit} lines: {len(long)}")
    if a.list:
        for n, where, name in long:
            print(f"  {n:4d}  {name}  {where}")
    print("lines per room (production src/): " + ", ".join(f"{k} {v}" for k, v in sorted(rooms.items())))
    print(f"README.md lines: {len((ROOT / 'README.md').read_text().splitlines())}")


if __name__ == "__main__":
    main()
