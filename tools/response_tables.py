#!/usr/bin/env python3
"""Writes the response tables the shipped designs read (data/designs/tables/).

    python3 tools/response_tables.py

- mm-ideal.csv: the paper's ideal mirror (Eq. eq:laser_force) as a table,
  f_x = -cos²ϑ sin ϑ, f_y = cos³ϑ, at every degree from -90° to 90° (the
  angles ϑ = θ ∓ φ the MM sail's mirrors can reach, 0 < φ ± θ < π/2).
  data/designs/mm-table.toml reads it.
- grating.csv: a grating-like surface that pushes sideways at normal
  incidence, f_x = cos²ϑ (a − sin ϑ), f_y = cos³ϑ with a = 0.05, at every
  degree from -90° to 90°. data/designs/grating-table.toml reads it;
  data/designs/grating.toml writes the same law as formula forces.

Only the standard library: the values are the laws at the grid points,
printed to 17 significant digits (round trip exact).
"""
import math
import pathlib

OUT = pathlib.Path(__file__).resolve().parent.parent / "data" / "designs" / "tables"
A = 0.05  # the grating's lateral factor at normal incidence


def write(name, header, law):
    rows = []
    for deg in range(-90, 91):
        t = math.radians(deg)
        fx, fy = law(t)
        rows.append(f"{t!r},{fx!r},{fy!r}")
    (OUT / name).write_text(header + "angle,fx,fy\n" + "\n".join(rows) + "\n")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    write(
        "mm-ideal.csv",
        "# The ideal mirror of Eq. eq:laser_force, f_x = -cos^2(t) sin(t), f_y = cos^3(t),\n"
        "# at every degree from -90 to 90 (tools/response_tables.py).\n",
        lambda t: (-math.cos(t) ** 2 * math.sin(t), math.cos(t) ** 3),
    )
    write(
        "grating.csv",
        "# A grating-like surface: f_x = cos^2(t) (0.05 - sin(t)), f_y = cos^3(t),\n"
        "# a lateral push of 0.05 at normal incidence, at every degree from -90 to 90\n"
        "# (tools/response_tables.py).\n",
        lambda t: (math.cos(t) ** 2 * (A - math.sin(t)), math.cos(t) ** 3),
    )


if __name__ == "__main__":
    main()
