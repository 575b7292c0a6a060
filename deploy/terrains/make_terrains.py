#!/usr/bin/env python3
"""Writes the example terrains of deploy/terrains/ (docs/design.md "Terrain files").

    python3 deploy/terrains/make_terrains.py [OUT_DIR]

ridge.pgm        P2 (plain) grey map, 50 x 50, 10 m cells, 0.25 m per grey level: a ridge
                 40 m high running north-south (along y) at x = 36, gently rising to +y.
hill_valley.csv  CSV of metres, 50 x 50, 10 m cells: a 30 m hill north-west of the centre and a
                 20 m deep valley south-east of it.

Plain python3, no numpy; the output is deterministic (the files in the repo are this script's).
The first row written is lattice row 0, the top of the pictures (highest y); column c is x = c + 1.
"""
import math
import os
import sys

SIDE = 50
CELL_M = 10.0


def ridge(row, col):
    x = col + 1
    y = SIDE - row
    across = (x - 36) / 7.0
    return 40.0 * math.exp(-across * across) + 0.1 * y


def hill_valley(row, col):
    x = col + 1
    y = SIDE - row
    hill = 30.0 * math.exp(-((x - 17) ** 2 + (y - 33) ** 2) / (2 * 6.0 ** 2))
    valley = -20.0 * math.exp(-((x - 34) ** 2 + (y - 17) ** 2) / (2 * 7.0 ** 2))
    return 25.0 + hill + valley


def write_pgm(path, fn, metres_per_level):
    levels = [[round(fn(r, c) / metres_per_level) for c in range(SIDE)] for r in range(SIDE)]
    maxval = max(max(row) for row in levels)
    with open(path, "w", encoding="ascii") as out:
        out.write("P2\n")
        out.write(f"# firefleet terrain: metres_per_cell {CELL_M:g} metres_per_level {metres_per_level:g}\n")
        out.write(f"{SIDE} {SIDE}\n{maxval}\n")
        for row in levels:
            out.write(" ".join(str(v) for v in row) + "\n")


def write_csv(path, fn):
    with open(path, "w", encoding="ascii") as out:
        out.write(f"# firefleet terrain: metres_per_cell {CELL_M:g} (values in metres)\n")
        for r in range(SIDE):
            out.write(",".join(f"{fn(r, c):.2f}" for c in range(SIDE)) + "\n")


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    write_pgm(os.path.join(out_dir, "ridge.pgm"), ridge, 0.25)
    write_csv(os.path.join(out_dir, "hill_valley.csv"), hill_valley)


if __name__ == "__main__":
    main()
