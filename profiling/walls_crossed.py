#!/usr/bin/env python3
"""Fluid inside the walls of SPHERIC Test 2, snapshot by snapshot (docs/validation.md,
"Fluid inside mDBC walls"): the fluid particles of each `snap_*.vtp` of a run's folder
that lie beyond the outermost particle layer of a wall, by wall.

    python3 profiling/walls_crossed.py OUT/folder [--dp 0.04] [--every 10]

The walls' outermost layers at spacing dp: the tank's at x = 0 and x = 3.22 - dp/2
rounded down to the lattice, y = 0 and y = 1, z = 0; the box's particle hull from its
faces (0.6635 .. 0.8245, 0.2985 .. 0.7015, up to 0.161) inward to the lattice. A
particle excluded from the run is no longer in a snapshot, so the count is of fluid
caught inside a wall, not of what left the domain (the run's summary counts that).
Reads the files `sluice run` writes (binary base64 arrays with a UInt64 header).
"""
import argparse
import base64
import glob
import math
import os
import re
import struct

ARRAY = re.compile(
    r'<DataArray type="(\w+)"(?: Name="(\w+)")? format="binary"'
    r' NumberOfComponents="(\d+)">([^<]*)</DataArray>'
)
FORMATS = {"Float32": "f", "UInt32": "I", "Int32": "i", "UInt8": "B"}


def arrays(path):
    """The named point arrays of a snapshot, and its points as `pos`."""
    text = open(path).read()
    out = {}
    for kind, name, comps, data in ARRAY.findall(text):
        if kind not in FORMATS:
            continue
        raw = base64.b64decode(data.strip())
        size = struct.unpack("<Q", raw[:8])[0]
        fmt = FORMATS[kind]
        values = struct.unpack("<%d%s" % (size // struct.calcsize(fmt), fmt), raw[8 : 8 + size])
        comps = int(comps)
        if comps > 1:
            values = [values[i : i + comps] for i in range(0, len(values), comps)]
        out[name or "pos"] = values
    return out


def lattice_below(x, dp):
    return math.floor(x / dp + 1e-4) * dp


def lattice_above(x, dp):
    return math.ceil(x / dp - 1e-4) * dp


def wall_of(r, dp):
    """Which wall a fluid particle at r is inside, or None."""
    far = lattice_below(3.22, dp)
    if r[2] < 0.0:
        return "floor"
    if r[0] < 0.0:
        return "x=0 wall"
    if r[0] > far:
        return "x=3.22 wall"
    if r[1] < 0.0 or r[1] > 1.0:
        return "side walls"
    lo = (lattice_above(0.6635, dp), lattice_above(0.2985, dp))
    hi = (lattice_below(0.8245, dp), lattice_below(0.7015, dp), lattice_below(0.161, dp))
    if lo[0] < r[0] < hi[0] and lo[1] < r[1] < hi[1] and r[2] < hi[2]:
        return "box"
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder")
    parser.add_argument("--dp", type=float, default=0.04)
    parser.add_argument("--every", type=int, default=1, help="print every n-th snapshot")
    args = parser.parse_args()
    files = sorted(glob.glob(os.path.join(args.folder, "snap_*.vtp")))
    if not files:
        raise SystemExit(f"{args.folder}: no snap_*.vtp")
    most = (0, None)
    for n, path in enumerate(files):
        d = arrays(path)
        walls = {}
        for r, kind in zip(d["pos"], d["kind"]):
            if kind == 1:
                w = wall_of(r, args.dp)
                if w:
                    walls[w] = walls.get(w, 0) + 1
        total = sum(walls.values())
        if total > most[0]:
            most = (total, os.path.basename(path))
        if n % args.every == 0 or n == len(files) - 1:
            parts = ", ".join(f"{w} {c}" for w, c in sorted(walls.items()))
            print(f"{os.path.basename(path)}  {total:5d}  {parts}")
    print(f"most: {most[0]} ({most[1]})")


if __name__ == "__main__":
    main()
