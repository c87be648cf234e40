#!/usr/bin/env python3
"""Holds a new `sailstab` binary to an old one's output.

Runs a fixed list of commands (every command and example of the README,
`roots` on the three benchmark sets of benches/numpy_ratio.py, `check`,
and every shipped design in `design check`, `eig`, `table` and `simulate`)
with both binaries and requires that every key and value of the old
JSON output is present and equal in the new one (new keys are allowed);
CSV outputs must keep every old column with equal cells. Exit status 0
when everything agrees, 1 on any difference (each one printed).

    python3 tools/compare_outputs.py OLD_BINARY NEW_BINARY

An old binary comes from a git worktree of the commit to compare with:

    git worktree add /tmp/old COMMIT
    (cd /tmp/old && CARGO_TARGET_DIR=/tmp/oldtarget cargo build --release)
    python3 tools/compare_outputs.py /tmp/oldtarget/release/sailstab target/release/sailstab

Each entry of COMMANDS is (name, old arguments, new arguments or None for
the same); the new spelling is given where a flag was renamed.
"""
import csv
import io
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benches"))

FIG3A_GAMMA = ["--preset", "fig3a", "--over", "gamma", "--from", "1e-4", "--to", "1", "--points", "400", "--log"]
FIG3B_TRACE = ["--preset", "fig3b", "--over", "gamma", "--from", "1e-4", "--to", "1", "--points", "300", "--log"]
MAP = ["--x", "phi-ratio", "--x-from", "0.9", "--x-to", "1.3", "--y", "k-ratio", "--y-from", "0.5",
       "--y-to", "5", "--x-points", "21", "--y-points", "17"]

DESIGNS = sorted(f for f in os.listdir(os.path.join(ROOT, "data", "designs")) if f.endswith(".toml"))

COMMANDS = [
    # eig: the README's main job, every preset, every model.
    ("eig", ["eig", "--json"], None),
    *[(f"eig {p}", ["eig", "--preset", p, "--json"], None)
      for p in ["fig3a", "fig3b", "fig3c", "fig4", "sec6-default", "appc-nominal", "simple-default", "ma-default"]],
    ("eig ma", ["eig", "--model", "ma", "--json"], None),
    ("eig simple", ["eig", "--model", "simple", "--json"], None),
    ("eig mm flags", ["eig", "--delta0", "0.2", "--epsilon", "0.3", "--phi", "1.0", "--k", "0.05", "--gamma", "0.2", "--json"], None),
    ("eig ma flags", ["eig", "--model", "ma", "--alpha0", "0.9", "--phi", "0.25", "--json"], None),
    # roots
    ("roots 1 0 -2", ["roots", "1", "0", "-2", "--json"], None),
    ("roots 1 0 1", ["roots", "1", "0", "1", "--json"], None),
    ("roots csv", ["roots", "1", "2", "3", "4", "--format", "csv"], None),
    # table: Fig. 3(a), JSON and CSV, and other sweeps.
    ("table fig3a json", ["table", *FIG3A_GAMMA, "--format", "json"], None),
    ("table fig3a csv", ["table", *FIG3A_GAMMA], None),
    ("table k-ratio", ["table", "--preset", "fig3b", "--over", "k-ratio", "--from", "0.5", "--to", "40", "--points", "200", "--json"], None),
    ("table ma alpha0", ["table", "--preset", "ma-default", "--over", "alpha0", "--from", "0.8", "--to", "1.2", "--points", "50", "--json"], None),
    ("table simple phi", ["table", "--model", "simple", "--over", "phi", "--from", "0.7", "--to", "1.2", "--points", "50", "--json"], None),
    # trace
    ("trace fig3b", ["trace", *FIG3B_TRACE, "--json"], None),
    ("trace k-ratio", ["trace", "--preset", "fig3a", "--over", "k-ratio", "--from", "0.5", "--to", "2", "--points", "60", "--json"], None),
    ("trace phi-ratio", ["trace", "--preset", "fig3a", "--over", "phi-ratio", "--from", "0.8", "--to", "1.3", "--points", "60", "--json"], None),
    # locate
    ("locate ep", ["locate", "ep", "--json"], None),
    ("locate ep fig3b", ["locate", "ep", "--preset", "fig3b", "--json"], None),
    ("locate ep ma", ["locate", "ep", "--preset", "ma-default", "--json"], None),
    ("locate ep-curve", ["locate", "ep-curve", "--k-ratio-from", "5", "--k-ratio-to", "40", "--points", "8", "--json"], None),
    ("locate coalescence fig3b", ["locate", "coalescence", "--preset", "fig3b", "--near-k-ratio", "4.69", "--json"], None),
    ("locate coalescence fig3c", ["locate", "coalescence", "--preset", "fig3c", "--near-k-ratio", "33.7", "--json"], None),
    ("locate coalescence gamma", ["locate", "coalescence", "--preset", "fig3b", "--near-k-ratio", "4.69", "--near-gamma", "0.0125", "--json"], None),
    # map
    ("map json", ["map", *MAP, "--json"], None),
    ("map csv", ["map", *MAP], None),
    ("map simple", ["map", "--model", "simple", "--x", "phi-ratio", "--x-from", "0.9", "--x-to", "1.2", "--y", "delta0",
                    "--y-from", "0", "--y-to", "0.3", "--x-points", "7", "--y-points", "5", "--json"], None),
    # check
    ("check", ["check", "--json"], None),
    # designs: every shipped file checked, linearised, swept and integrated
    # (the machine code's and the interpreter's results alike).
    *[(f"design check {d}", ["design", "check", f"data/designs/{d}", "--format", "json"], None)
      for d in DESIGNS],
    *[(f"eig design {d}", ["eig", "--design", f"data/designs/{d}", "--json"], None) for d in DESIGNS],
    ("table design pendulum", ["table", "--design", "data/designs/pendulum.toml", "--over", "ell",
                               "--from", "-0.5", "--to", "0.5", "--points", "41", "--json"], None),
    ("table design grating-table", ["table", "--design", "data/designs/grating-table.toml", "--over", "gamma",
                                    "--from", "0.001", "--to", "0.1", "--points", "30", "--json"], None),
    *[(f"simulate design {d}", ["simulate", "--design", f"data/designs/{d}", "--init", "x=0.05",
                                "--t-end", "200", "--format", "json"], None)
      for d in ["mm.toml", "pendulum.toml", "grating-table.toml", "ma-internal.toml"]],
]


def run(binary, args, stdin=None):
    p = subprocess.run([binary, *args], capture_output=True, text=True, input=stdin)
    if p.returncode != 0:
        raise RuntimeError(f"{binary} {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def parse(text):
    """One JSON document, or one per line (roots)."""
    text = text.strip()
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return [json.loads(line) for line in text.splitlines()]


def subset(old, new, path, out):
    """Appends to `out` every place where `old` is not contained in `new`."""
    if isinstance(old, dict):
        if not isinstance(new, dict):
            out.append(f"{path}: was an object, now {type(new).__name__}")
            return
        for k, v in old.items():
            if k not in new:
                out.append(f"{path}.{k}: missing")
            else:
                subset(v, new[k], f"{path}.{k}", out)
    elif isinstance(old, list):
        if not isinstance(new, list) or len(new) != len(old):
            out.append(f"{path}: list of {len(old)} became {len(new) if isinstance(new, list) else type(new).__name__}")
            return
        for i, (a, b) in enumerate(zip(old, new)):
            subset(a, b, f"{path}[{i}]", out)
    elif old != new and not (old != old and new != new):  # NaN equals NaN here
        out.append(f"{path}: {old!r} became {new!r}")


def csv_subset(old, new, out):
    o = list(csv.DictReader(io.StringIO(old)))
    n = list(csv.DictReader(io.StringIO(new)))
    if len(o) != len(n):
        out.append(f"rows: {len(o)} became {len(n)}")
        return
    for i, (a, b) in enumerate(zip(o, n)):
        for k, v in a.items():
            if k not in b:
                out.append(f"row {i}: column {k} missing")
                return
            if v != b[k]:
                out.append(f"row {i} column {k}: {v!r} became {b[k]!r}")


def compare(name, old_text, new_text):
    diffs = []
    if name.endswith("csv"):
        csv_subset(old_text, new_text, diffs)
    else:
        subset(parse(old_text), parse(new_text), "$", diffs)
    return diffs


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[0], file=sys.stderr)
        print("usage: compare_outputs.py OLD_BINARY NEW_BINARY", file=sys.stderr)
        return 2
    old_bin, new_bin = sys.argv[1:]
    from numpy_ratio import sets  # the benchmark sets, without numpy
    commands = list(COMMANDS)
    with tempfile.TemporaryDirectory() as d:
        for set_name, polys in sets().items():
            path = os.path.join(d, f"{set_name}.txt")
            with open(path, "w") as f:
                for p in polys:
                    f.write(" ".join(f"{c:.17g}" for c in p) + "\n")
            commands.append((f"roots {set_name}", ["roots", "--file", path, "--json"], None))
        failures = 0
        for name, old_args, new_args in commands:
            try:
                diffs = compare(name, run(old_bin, old_args), run(new_bin, new_args or old_args))
            except (RuntimeError, json.JSONDecodeError) as e:
                diffs = [str(e)]
            if diffs:
                failures += 1
                print(f"DIFFERS  {name}: {len(diffs)} differences")
                for line in diffs[:10]:
                    print(f"    {line}")
            else:
                print(f"same     {name}")
    print(f"{len(commands) - failures} same, {failures} differ")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
