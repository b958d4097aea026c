#!/usr/bin/env python3
"""Lists the longest Rust functions under src/ (lines from `fn` to its closing brace).

    python3 scripts/fn_lengths.py [--top N] [--over LINES] [--except NAME ...] [DIR]

A function's length counts every line of its body, nested closures and items included; a
nested `fn` is listed too. Strings, chars and comments are skipped when matching braces.
Exits 1 when --over is given and a function is longer, so CI can hold the line; --except
names functions that are data tables (a font's glyphs), not logic.
"""
import argparse
import pathlib
import re
import sys

FN = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?(?:extern\s+\"[^\"]*\"\s+)?fn\s+(\w+)")


def strip(line, state):
    """Returns the line's code with strings, chars and comments blanked; state carries a
    block comment or a string over lines."""
    out = []
    i = 0
    n = len(line)
    while i < n:
        c = line[i]
        if state["block"]:
            if line.startswith("*/", i):
                state["block"] -= 1
                i += 2
            elif line.startswith("/*", i):
                state["block"] += 1
                i += 2
            else:
                i += 1
            continue
        if state["str"]:
            if c == "\\":
                i += 2
                continue
            if c == '"':
                state["str"] = False
            i += 1
            continue
        if line.startswith("//", i):
            break
        if line.startswith("/*", i):
            state["block"] += 1
            i += 2
            continue
        if c == '"':
            state["str"] = True
            i += 1
            continue
        if c == "'":
            # a char literal ('x', '\n', '{') and not a lifetime ('a)
            m = re.match(r"'(\\.[^']*|[^\\'])'", line[i:])
            if m:
                i += len(m.group(0))
                continue
        out.append(c)
        i += 1
    return "".join(out)


def functions(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    state = {"block": 0, "str": False}
    code = [strip(line, state) for line in lines]
    found = []
    for start, text in enumerate(code):
        m = FN.match(text)
        if not m:
            continue
        depth = 0
        nest = 0  # parentheses and brackets of the signature: `[f64; 2]` holds a `;`
        opened = False
        for end in range(start, len(code)):
            for ch in code[end]:
                if ch == "{":
                    depth += 1
                    opened = True
                elif ch == "}":
                    depth -= 1
                elif ch in "([":
                    nest += 1
                elif ch in ")]":
                    nest -= 1
                elif ch == ";" and not opened and depth == 0 and nest == 0:
                    break  # a declaration without a body
            else:
                if opened and depth == 0:
                    found.append((end - start + 1, str(path), start + 1, m.group(1)))
                    break
                continue
            break
    return found


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", nargs="?", default="src")
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--over", type=int)
    ap.add_argument("--except", dest="exempt", action="append", default=[])
    args = ap.parse_args()
    every = []
    for path in sorted(pathlib.Path(args.dir).rglob("*.rs")):
        every.extend(functions(path))
    every.sort(key=lambda f: (-f[0], f[1], f[2]))
    for length, path, line, name in every[: args.top]:
        print(f"{length:5} {path}:{line} {name}")
    if args.over is not None:
        over = [f for f in every if f[0] > args.over and f[3] not in args.exempt]
        print(f"{len(over)} of {len(every)} functions are over {args.over} lines (not counting {', '.join(args.exempt) or 'none'})")
        return 1 if over else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
