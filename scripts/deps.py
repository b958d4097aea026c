#!/usr/bin/env python3
"""The module dependency graph of src/, read from the code's paths, and its cycles.

    python3 scripts/deps.py [--stages] [--dot]

A module depends on another when its code (not its comments or doc links) names a path into
it: `crate::a::b`, `super::b`, `self::b`, or `use super::{b, c}`. Tests (`#[cfg(test)]`
modules) count too. Prints each module's dependencies, then every cycle (strongly connected
set of two or more modules); exits 1 if there is one. --stages folds the graph onto the
top-level modules (the pipeline's stages) and checks that each stage depends only on the
stages before it in STAGES; --dot prints Graphviz.
"""
import argparse
import pathlib
import re
import sys

SRC = pathlib.Path("src")
# the stages in order: each may use only those before it
STAGES = ["geom", "contour", "skin", "flatten", "verify", "nest", "export", "report", "pipeline", "daemon"]


def module_of(path):
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return parts


def code_lines(text):
    """The text without comments and string literals (roughly: enough for paths)."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    out = []
    for line in text.splitlines():
        line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
        i = line.find("//")
        out.append(line if i < 0 else line[:i])
    return "\n".join(out)


def known_modules():
    mods = set()
    for path in SRC.rglob("*.rs"):
        m = module_of(path)
        if path.name == "main.rs":
            continue
        mods.add(tuple(m))
    return mods


def resolve(base, segments, mods):
    """The longest known module that the path `segments`, relative to `base`, names."""
    path = list(base)
    for s in segments:
        if s == "super":
            path = path[:-1]
        elif s == "self":
            pass
        elif s == "crate":
            path = []
        else:
            path.append(s)
    while path and tuple(path) not in mods:
        path.pop()
    return tuple(path)


def dependencies(mods):
    deps = {}
    for path in sorted(SRC.rglob("*.rs")):
        if path.name == "main.rs":
            continue
        me = tuple(module_of(path))
        text = code_lines(path.read_text(encoding="utf-8"))
        found = set()
        for m in re.finditer(r"\b((?:crate|super|self)(?:::\w+)+)(?:::\{([^}]*)\})?", text):
            segs = m.group(1).split("::")
            targets = [segs]
            if m.group(2):
                targets = [segs + [t.strip().split("::")[0].split(" ")[0]] for t in m.group(2).split(",") if t.strip()]
            for t in targets:
                r = resolve(me if t[0] != "crate" else (), t, mods)
                if r and r != me and not (len(r) < len(me) and me[: len(r)] == r):
                    found.add(r)
        deps[me] = found
    return deps


def fold(deps):
    folded = {}
    for m, ds in deps.items():
        top = m[:1]
        if not top:
            continue
        folded.setdefault(top, set())
        folded[top] |= {d[:1] for d in ds if d[:1] != top}
    return folded


def cycles(deps):
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(deps.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(deps):
        if v not in index:
            visit(v)
    return out


def name(m):
    return "::".join(m) or "crate"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--stages", action="store_true")
    ap.add_argument("--dot", action="store_true")
    args = ap.parse_args()
    mods = known_modules()
    deps = dependencies(mods)
    if args.stages:
        deps = fold(deps)
    if args.dot:
        print("digraph flatloft {")
        for m in sorted(deps):
            for d in sorted(deps[m]):
                print(f'  "{name(m)}" -> "{name(d)}";')
        print("}")
    else:
        for m in sorted(deps):
            print(f"{name(m)}: {', '.join(name(d) for d in sorted(deps[m]))}")
    found = cycles(deps)
    for c in found:
        print("cycle:", " <-> ".join(name(m) for m in c))
    print(f"{len(found)} cycle(s)")
    upward = []
    if args.stages:
        rank = {(s,): i for i, s in enumerate(STAGES)}
        for m in sorted(deps):
            if m not in rank:
                upward.append(f"{name(m)} is not in STAGES")
                continue
            upward += [f"{name(m)} uses {name(d)}, a later stage" for d in sorted(deps[m]) if rank.get(d, -1) >= rank[m]]
        for u in upward:
            print(u)
        print(f"{len(upward)} use(s) against the stage order")
    return 1 if found or upward else 0


if __name__ == "__main__":
    sys.exit(main())
