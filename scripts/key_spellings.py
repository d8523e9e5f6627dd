#!/usr/bin/env python3
"""Count the production places where each parameter key is spelled.

A *spelling* is a Rust string literal in production code (a crate's src/, outside its
`#[cfg(test)]` modules; tests/, benches/ and examples/ are not production) that is the key
(`"nozzle_efficiency"`), its full key (`"actuator.nozzle_efficiency"`), or holds the full key
among other text (`"--free actuator.nozzle_efficiency"`), or the vehicle prefix `"vehicle."`
that code parses component keys by. Parameters are those of the schema's table, found in
model/src/params/schema.rs itself (no name is typed here). Spellings in one file less than
eight lines apart are one place (a row of a table, one check and its message).

Usage: scripts/key_spellings.py [--where]   (from the repository root; --where lists each place)
"""
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CRATES = ["model", "telemetry", "link", "fit", "cli", "bridge", "fmu", "xtask"]
LITERAL = re.compile(r'"((?:[^"\\\n]|\\.)*)"')


def production_lines(path):
    """The file's lines before its first `#[cfg(test)]` (test modules sit at the end)."""
    out = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if line.strip().startswith("#[cfg(test)]"):
            break
        if line.lstrip().startswith("//"):
            continue
        out.append((n, line))
    return out


def table_keys():
    """(section, key) of every entry of the table, read from the schema's source."""
    src = (ROOT / "model/src/params/schema.rs").read_text()
    sections = {"Environment": "environment", "Actuator": "actuator", "Hull": "hull"}
    keys = []
    # Rows of the table: `Key = Section "name" ...` (or `key!(Key, Section, "name", ...`).
    for m in re.finditer(r'\b(Environment|Actuator|Hull)\s*,?\s*"([a-z_0-9]+)"', src):
        k = (sections[m.group(1)], m.group(2))
        if k not in keys:
            keys.append(k)
    return keys


def main():
    show = "--where" in sys.argv
    keys = table_keys()
    fields = ["mass", "buoyancy"]  # "x" and "z" are also the FMU's position names
    places = {f"{s}.{k}": [] for s, k in keys}
    places.update({f"vehicle.*.{f}": [] for f in fields})
    places["vehicle. (prefix)"] = []
    for crate in CRATES:
        for path in sorted((ROOT / crate / "src").rglob("*.rs")):
            rel = path.relative_to(ROOT)
            for n, line in production_lines(path):
                for lit in LITERAL.findall(line):
                    for s, k in keys:
                        full = f"{s}.{k}"
                        if lit == k or lit == full or re.search(
                            rf"(^|[^a-z_.]){re.escape(full)}($|[^a-z_])", lit
                        ):
                            places[full].append(f"{rel}:{n}")
                    for f in fields:
                        if lit == f:
                            places[f"vehicle.*.{f}"].append(f"{rel}:{n}")
                    if lit == "vehicle." or lit.startswith("vehicle.{"):
                        places["vehicle. (prefix)"].append(f"{rel}:{n}")
    total, most = 0, 0
    for key, where in places.items():
        merged = []
        for w in where:
            f, n = w.split(":")
            if merged and merged[-1][0] == f and int(n) - merged[-1][2] < 8:
                merged[-1][2] = int(n)
            else:
                merged.append([f, int(n), int(n)])
        total += len(merged)
        most = max(most, len(merged))
        files = len({m[0] for m in merged})
        print(f"{len(merged):3} places in {files} files  {key}")
        if show:
            for f, a, b in merged:
                print(f"      {f}:{a}" + (f"-{b}" if b != a else ""))
    print(f"{total:3} places in all; most for one key: {most}")


if __name__ == "__main__":
    main()
