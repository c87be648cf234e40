#!/usr/bin/env python3
"""Lists the `use` edges between the modules of one crate and fails on a cycle.

    python3 tools/module_cycles.py crates/sailstab-poly [--edges]

A module is a file (`src/a.rs` or `src/a/mod.rs` is `a`, `src/a/b.rs` is
`a::b`). An edge a -> b is a path into b written in a (`use crate::b::…`,
`use super::…`, or `crate::b::…` in code), a re-export included; the
declaration of a child (`mod b;`) is not one, and neither is code under
`#[cfg(test)]` (tests may reach anywhere). Exit status 0 without a cycle,
1 with one (each cycle printed), 2 on bad arguments.
"""
import os
import re
import sys


def modules(src):
    """Module path -> file, for every .rs file under src."""
    out = {}
    for root, _, files in os.walk(src):
        for f in files:
            if not f.endswith(".rs"):
                continue
            rel = os.path.relpath(os.path.join(root, f), src)[:-3].split(os.sep)
            if rel[-1] in ("mod", "lib"):
                rel = rel[:-1]
            out["::".join(rel)] = os.path.join(root, f)
    return out


def strip(text):
    """The code without comments, string literals and #[cfg(test)] items."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]", text):
        if m.start() < i:
            continue
        out.append(text[i:m.start()])
        # Skip the item: up to its end, a `;` or the brace matching its first `{`.
        j, depth = m.end(), 0
        while j < len(text):
            c = text[j]
            if c == "{":
                depth += 1
            elif c == "}":
                depth -= 1
                if depth == 0:
                    j += 1
                    break
            elif c == ";" and depth == 0:
                j += 1
                break
            j += 1
        i = j
    out.append(text[i:])
    return "".join(out)


def expand(tree):
    """`a::{b, c::{d, e}}` -> ['a::b', 'a::c::d', 'a::c::e']."""
    tree = tree.replace(" ", "").replace("\n", "")
    m = re.match(r"^([^{]*)\{(.*)\}$", tree)
    if not m:
        return [re.sub(r"as\w+$", "", tree)]
    prefix, body = m.groups()
    parts, depth, cur = [], 0, ""
    for c in body:
        if c == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += c == "{"
        depth -= c == "}"
        cur += c
    parts.append(cur)
    return [p for part in parts if part for p in expand(prefix + part)]


def resolve(path, here, mods):
    """The module a path names (its longest module prefix), or None."""
    parts = path.split("::")
    base = here.split("::") if here else []
    if parts[0] == "crate":
        parts = parts[1:]
    elif parts[0] == "self":
        parts = base + parts[1:]
    elif parts[0] == "super":
        while parts and parts[0] == "super":
            base = base[:-1]
            parts = parts[1:]
        parts = base + parts
    else:
        return None
    for n in range(len(parts), 0, -1):
        cand = "::".join(parts[:n])
        if cand in mods:
            return cand
    return None


def edges(mods):
    out = set()
    for here, path in mods.items():
        code = strip(open(path, encoding="utf-8").read())
        paths = []
        for m in re.finditer(r"\buse\s+([^;]+);", code):
            paths += expand(m.group(1))
        code_wo_use = re.sub(r"\buse\s+[^;]+;", "", code)
        paths += re.findall(r"\b((?:crate|super|self)(?:::\w+)+)", code_wo_use)
        for p in paths:
            if p.startswith("self::") and here and f"{here}::{p.split('::')[1]}" in mods:
                pass  # a child of this module (mod.rs re-exporting it): an edge
            target = resolve(p, here, mods)
            if target is not None and target != here and target != "":
                out.add((here, target))
    return out


def cycles(nodes, es):
    """Strongly connected components with more than one module."""
    graph = {n: sorted(b for a, b in es if a == n) for n in nodes}
    index, low, stack, on, comps, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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
                comps.append(sorted(comp))

    for n in sorted(nodes):
        if n not in index:
            visit(n)
    return comps


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 1 or not os.path.isdir(os.path.join(args[0], "src")):
        print("usage: module_cycles.py CRATE_DIR [--edges]", file=sys.stderr)
        return 2
    mods = modules(os.path.join(args[0], "src"))
    es = edges(mods)
    if "--edges" in sys.argv:
        for a, b in sorted(es):
            print(f"{a} -> {b}")
    found = cycles(mods, es)
    for comp in found:
        inner = sorted((a, b) for a, b in es if a in comp and b in comp)
        print("cycle: " + ", ".join(comp))
        for a, b in inner:
            print(f"    {a} -> {b}")
    print(f"{args[0]}: {len(mods)} modules, {len(es)} edges, {len(found)} cycles")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
