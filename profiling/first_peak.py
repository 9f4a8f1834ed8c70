#!/usr/bin/env python3
"""A pressure gauge's first impact, sample by sample, beside the measured one
(docs/validation.md, "What P1's first peak is in 3D"): the run's reading and the
experiment's every `--every` seconds over a window, then the first peak (the largest
reading over the 50 ms after the impact, the first one over 100 Pa, as `sluice validate`
takes it) three ways: over every sample, over a 1 ms grid of instantaneous samples (what
a gauge every 1 ms records), and as the largest mean over a 1 ms window (what an
acquisition that averages over its 1 ms interval would record), with how long the
reading stays above half its peak.

    python3 profiling/first_peak.py OUT/gauges.csv \
        --experiment scenes/data/spheric_test2/test_case_2_exp_data.dat \
        [--gauge P1_fluid] [--column 1] [--window 0.385,0.52] [--every 0.005]

Run the scene with a gauge interval shorter than its dt (`gauges: (interval: 0.00002,
...)`) so that `gauges.csv` has a row every step. `--column` is the experiment's column
of the gauge (1-8: P1-P8, SOURCE.md).
"""
import argparse
import csv

IMPACT = 100.0
AFTER = 0.05
MS = 0.001


def series(path, gauge):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [float(r["time"]) for r in rows], [float(r[gauge]) for r in rows]


def experiment(path, column):
    t, p = [], []
    with open(path) as f:
        next(f)
        for line in f:
            cols = line.split()
            if cols:
                t.append(float(cols[0]))
                p.append(float(cols[column]))
    return t, p


def held(t, p, x):
    """The last sample at or before x (0 before the first)."""
    value = 0.0
    for ti, pi in zip(t, p):
        if ti > x:
            break
        value = pi
    return value


def window_mean(t, p, a, b):
    """The mean over [a, b] of the reading held from each sample to the next."""
    total = 0.0
    for i in range(len(t) - 1):
        lo, hi = max(t[i], a), min(t[i + 1], b)
        if hi > lo:
            total += p[i] * (hi - lo)
    return total / (b - a)


def first_peak(t, p):
    impact = next((i for i, x in enumerate(p) if x > IMPACT), None)
    if impact is None:
        return None
    t0 = t[impact]
    inside = [i for i in range(impact, len(t)) if t[i] <= t0 + AFTER]
    k = max(inside, key=lambda i: p[i])
    half = p[k] / 2
    i0, i1 = k, k
    while i0 > 0 and p[i0 - 1] > half:
        i0 -= 1
    while i1 + 1 < len(p) and p[i1 + 1] > half:
        i1 += 1
    grid = [t0 + j * MS for j in range(int(AFTER / MS) + 1)]
    sampled = max((held(t, p, x), x) for x in grid)
    means = max((window_mean(t, p, x, x + MS), x) for x in grid)
    return t0, (p[k], t[k]), t[i1] - t[i0], sampled, means


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("gauges")
    ap.add_argument("--experiment", required=True)
    ap.add_argument("--gauge", default="P1_fluid")
    ap.add_argument("--column", type=int, default=1)
    ap.add_argument("--window", default="0.385,0.52")
    ap.add_argument("--every", type=float, default=0.005)
    a = ap.parse_args()
    t, p = series(a.gauges, a.gauge)
    te, pe = experiment(a.experiment, a.column)
    lo, hi = (float(x) for x in a.window.split(","))
    print(f"| t (s) | measured (Pa) | {a.gauge} (Pa) |")
    print("|---|---|---|")
    steps = int(round((hi - lo) / a.every))
    for j in range(steps + 1):
        x = lo + j * a.every
        print(f"| {x:.3f} | {held(te, pe, x):.0f} | {held(t, p, x):.0f} |")
    for name, (ts, ps) in (("measured", (te, pe)), (a.gauge, (t, p))):
        peak = first_peak(ts, ps)
        if peak is None:
            print(f"{name}: no impact")
            continue
        t0, (value, at), width, sampled, means = peak
        print(
            f"{name}: impact at {t0:.4f} s; first peak {value:.0f} Pa at {at:.4f} s, "
            f"above half of it for {width * 1000:.1f} ms; on a 1 ms grid "
            f"{sampled[0]:.0f} Pa at {sampled[1]:.3f} s; largest 1 ms mean "
            f"{means[0]:.0f} Pa from {means[1]:.3f} s"
        )


if __name__ == "__main__":
    main()
