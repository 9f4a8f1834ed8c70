#!/usr/bin/env python3
"""The cost model of a distributed step in docs/distributed.md, "A cost model of the
step": prints its CPU table (8, 64 and 512 ranks for the 8M and 100M SPHERIC Test 2
cases, slabs and recursive bisection, InfiniBand and 25 GbE) and its GPU table.

    python3 profiling/cost_model.py

Every parameter is one of that page's tables; change one here to see what it moves.
"""
import math

WALL = 0.17  # a wall particle's work, in fluid particles (decompose::wall_cost)
C_H = 0.2  # a halo particle's work (decompose::HALO_COST)
BYTES = 68.0  # a halo particle's bytes over the three exchanges of a step
T_P02 = 1.895e-6  # s per unit of load per step at dp 0.02, one AMD EPYC core (AVX2)
LINKS = {"IB": (2e-6, 20e9), "25GbE": (15e-6, 2.5e9)}  # latency s, bandwidth B/s
PCIE = 25e9  # B/s each way, host staging of a GPU rank's halo
PCIE_LATENCY = 10e-6  # s per transfer, six a step
STEPS_6S = {"8M": 218_000, "100M": 517_000}
CASES = [("8M", 0.0045), ("100M", 0.0019)]


def pairs_per_particle(dp):
    """A line through the dp 0.02 run and the 1M-particle run."""
    return 169.0 - 2219 * dp


def case(dp):
    r = 0.02 / dp
    fluid, walls = 80703 * r**3, 29908 * r**2
    n = fluid + walls
    halo = 4553 * r**2 + 606 * r
    width = 2 * math.sqrt(3) * dp
    return {
        "N": n,
        "L": fluid + WALL * walls,
        "H": halo,
        "w": width,
        "box": n * width / halo,
        "t_p": T_P02 * pairs_per_particle(dp) / pairs_per_particle(0.02),
    }


def parts_of(p, axes, sides):
    """Recursive bisection: each factor of p cuts the side longest per part."""
    parts = [1, 1, 1]
    while p > 1:
        a = max(range(axes), key=lambda a: sides[a] / parts[a])
        f = next(f for f in range(2, p + 1) if p % f == 0)
        parts[a] *= f
        p //= f
    return parts


def shell(sides, parts, width, axes):
    """An inner part's volume, the volume of its halo shell, and its cut axes."""
    own, grown, cut = 1.0, 1.0, 0
    for a in range(3):
        s = sides[a] / parts[a]
        own *= s
        if a < axes and parts[a] > 1:
            grown *= s + 2 * width
            cut += 1
        else:
            grown *= s
    return own, grown - own, cut


def cut(c, p, kind):
    """(label, owned load, halo, messages each way) of an inner rank."""
    sides = [c["box"], 1.0, 0.55]
    density = c["N"] / (c["box"] * 0.55)
    if kind == "slabs":
        if p > 1 and c["box"] / p < c["w"] * 0.999:
            return None
        halo = 2 * c["H"] if p > 2 else (c["H"] if p == 2 else 0)
        return "slabs", c["L"] / p, halo, 2 * (p > 1), 2 * c["H"]
    axes = 2 if kind == "2 axes" else 3
    parts = parts_of(p, axes, sides)
    _, grown, cuts = shell(sides, parts, c["w"], axes)
    halo = density * grown
    node_halo = halo
    if p > 64:
        node_parts = parts_of(p // 64, axes, sides)
        node_halo = density * shell(sides, node_parts, c["w"], axes)[1]
    label = f"bisection, {kind} ({' x '.join(map(str, parts))})"
    return label, c["L"] / p, halo, 2 * cuts, node_halo


def cpu_row(c, p, kind, link):
    latency, bandwidth = LINKS[link]
    shape = cut(c, p, kind)
    if shape is None:
        return None
    label, own, halo, messages, node_halo = shape
    work = c["t_p"] * (own + C_H * halo)
    sent = max(halo, node_halo) if p > 64 else halo
    net = 0.0
    if p > 1:
        net = 3 * messages * latency + sent * BYTES / bandwidth
        net += latency * math.ceil(math.log2(p))
    step = work + net
    return label, own, halo, c["t_p"] * c["L"] / (p * step), 1 / step, net / step


def gpu_row(c, dp, p, link, gpips):
    latency, bandwidth = LINKS[link]
    label, own, halo, messages, _ = cut(c, p, "3 axes")
    t_g = pairs_per_particle(dp) / gpips
    work = t_g * (own + C_H * halo)
    net = 3 * messages * latency + halo * BYTES / bandwidth
    net += latency * math.ceil(math.log2(p))
    comm = net + 2 * halo * BYTES / PCIE + 6 * PCIE_LATENCY
    one = t_g * c["L"]
    return label, halo, work, one / (p * (work + comm)), comm / (work + comm), one / (
        p * max(work, comm)
    )


def duration(seconds):
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.1f} h" if seconds < 10 * 3600 else f"{seconds / 3600:.0f} h"
    if seconds < 1000 * 86400:
        return f"{seconds / 86400:.0f} days"
    return f"{seconds / 86400 / 365:.1f} years"


def main():
    print("CPU ranks, one per core:")
    print("| N | P | cut | owned | halo | E, IB | steps/s, IB | E, 25 GbE | steps/s, 25 GbE | 6 s on IB | net IB | net 25 GbE |")
    for name, dp in CASES:
        c = case(dp)
        for p in [1, 8, 64, 512]:
            for kind in ["slabs"] if p == 1 else ["slabs", "2 axes", "3 axes"]:
                ib, eth = cpu_row(c, p, kind, "IB"), cpu_row(c, p, kind, "25GbE")
                if ib is None:
                    print(f"| {name} | {p} | slabs | refused: at most about {int(c['box'] / c['w'])} fit |")
                    continue
                label, own, halo, e, rate, net = ib
                print(
                    f"| {name} | {p} | {label} | {own / 1e3:.0f}k | {halo / 1e3:.0f}k | "
                    f"{100 * e:.1f}% | {rate:.3g} | {100 * eth[3]:.1f}% | {eth[4]:.3g} | "
                    f"{duration(STEPS_6S[name] / rate)} | {100 * net:.1f}% | {100 * eth[5]:.1f}% |"
                )
    print("\nGPU ranks, one per node, 3-axis bisection:")
    print("| GPIPS | N | GPUs | parts | halo | work | E, IB | comm, IB | E, IB, overlapped | E, 25 GbE | comm, 25 GbE | E, 25 GbE, overlapped |")
    for gpips in [65e9, 150e9]:
        for name, dp in CASES:
            c = case(dp)
            for p in [8, 64, 512]:
                label, halo, work, e, comm, over = gpu_row(c, dp, p, "IB", gpips)
                eth = gpu_row(c, dp, p, "25GbE", gpips)
                print(
                    f"| {gpips / 1e9:.0f} | {name} | {p} | {label} | {halo / 1e3:.0f}k | "
                    f"{work * 1e3:.3g} ms | {100 * e:.0f}% | {100 * comm:.0f}% | {100 * over:.0f}% | "
                    f"{100 * eth[3]:.0f}% | {100 * eth[4]:.0f}% | {100 * eth[5]:.0f}% |"
                )


if __name__ == "__main__":
    main()
