#!/usr/bin/env python3
"""The uncertified Example 1 solve of stride against toppra 0.6.10, interleaved in one run.

stride's example `uncertified` (crates/stride-biped/examples/uncertified.rs) writes the
Example 1 admissible regions at the N + 1 points of linspace(0, 1, N + 1) as half-planes
a u + b x + c <= 0 (u = sddot, x = sdot^2), with stride's step time and end speeds. They become
one canonical linear constraint of toppra (a u + b x + c = v, v <= 0), built before any timing:
only toppra's `compute_parameterization` (controllable sets and the forward pass, seidel
solver) is timed. Each round times one toppra solve and then `uncertified time K` (the median
of K in-process solves of `stride_biped::solve_uncertified`: the NI solver, the trajectory and
its exact check, computing its own regions), alternating which goes first, so both see the
same load; the ratio is the median of the per-round ratios.

With --stride STRIDE_BINARY, each round also times the whole certified command
`stride solve --no-figures` of Example 1 (a process: reading the files, the certified solve,
the export with its independent check, the cross-check, the forward simulation, writing the
folder), so the command's figure stands next to toppra's and the solve's from the same run.

With --baseline OTHER_BINARY (the same example built from another commit), each round also
times that binary, so a before/after ratio comes from the same run; --stride-baseline
OTHER_STRIDE does the same for the whole command.

Usage: toppra_example1.py UNCERTIFIED_BINARY [--stride STRIDE_BINARY] [--baseline BINARY]
       [--stride-baseline STRIDE_BINARY] [--rounds R] [--inner K] [--n N]
Exits with status 2 and a message when toppra cannot be imported.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

try:
    import numpy as np
    import toppra
    import toppra.algorithm
    import toppra.constraint
except ImportError as err:  # toppra is optional
    print(f"toppra comparison skipped: cannot import toppra ({err}); "
          "pip install toppra==0.6.10 to enable it", file=sys.stderr)
    sys.exit(2)


class Polygons(toppra.constraint.LinearConstraint):
    """The precomputed half-planes of each grid point as one canonical linear constraint."""

    def __init__(self, a, b, c):
        super().__init__()
        self.a, self.b, self.c = a, b, c
        self.identical = True
        m = a.shape[1]
        self.F, self.g = np.eye(m), np.zeros(m)

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        n = len(gridpoints)
        assert n == self.a.shape[0]
        bounds = np.tile([-np.inf, np.inf], (n, 1))
        return self.a, self.b, self.c, self.F, self.g, bounds, bounds


def read_polygons(path):
    """Stride's answer (T, sdot(0), sdot(1)) and the arrays a, b, c padded with 0 u + 0 x - 1."""
    with open(path) as f:
        t, sd0, sd1 = (float(x) for x in f.readline().lstrip("# ").split())
        rows = np.loadtxt(f, delimiter=",", ndmin=2)
    idx = rows[:, 0].astype(int)
    n = idx.max() + 1
    m = np.bincount(idx, minlength=n).max()
    a, b, c = np.zeros((n, m)), np.zeros((n, m)), -np.ones((n, m))
    fill = np.zeros(n, dtype=int)
    for i, _, ai, bi, ci in rows:
        i = int(i)
        a[i, fill[i]], b[i, fill[i]], c[i, fill[i]] = ai, bi, ci
        fill[i] += 1
    return (t, sd0, sd1), a, b, c


def step_time(gridpoints, sd):
    """T = sum 2 ds / (sd_k + sd_k+1), the time of constant sddot on each interval."""
    return float(np.sum(2.0 * np.diff(gridpoints) / (sd[:-1] + sd[1:])))


def stride_time(binary, inner):
    out = subprocess.run([binary, "time", str(inner)], check=True, capture_output=True, text=True)
    return float(out.stdout.split()[0])


def command_time(binary, out):
    """The wall time of one whole `stride solve --no-figures` of Example 1 into `out`."""
    args = [binary, "solve", "--robot", "data/robots/table2.json",
            "--gait", "data/gaits/example1.json", "--out", out, "--no-figures"]
    start = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True)
    return time.perf_counter() - start


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("binary", help="stride-biped's `uncertified` example binary")
    p.add_argument("--rounds", type=int, default=15)
    p.add_argument("--inner", type=int, default=20, help="stride solves per round")
    p.add_argument("--n", type=int, default=1000, help="toppra's number of grid intervals")
    p.add_argument("--baseline", help="the same example of another commit, timed alongside")
    p.add_argument("--stride", help="the `stride` binary: also time the whole certified command")
    p.add_argument("--stride-baseline",
                   help="the `stride` binary of another commit, its command timed alongside")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, "polygons.csv")
        subprocess.run([args.binary, "polygons", csv, str(args.n)], check=True)
        (t_stride, sd0, sd1), a, b, c = read_polygons(csv)
    grid = np.linspace(0.0, 1.0, args.n + 1)
    path = toppra.SplineInterpolator(grid, np.zeros((len(grid), 1)))
    algo = toppra.algorithm.TOPPRA([Polygons(a, b, c)], path, gridpoints=grid,
                                   solver_wrapper="seidel")
    # The periodic speed of stride, within toppra's controllable set of its own grid.
    k = algo.compute_controllable_sets(0.0, 1e12)
    v = min(sd0, sd1, np.sqrt(k[0, 1]), np.sqrt(algo.compute_controllable_sets(0.0, sd1 ** 2)[-1, 1]))
    sdd, sd, _ = algo.compute_parameterization(v, v)
    if sd is None:
        sys.exit(f"toppra found no parameterization at sdot = {v}")
    t_toppra = step_time(grid, sd)
    binaries = {"stride": args.binary}
    if args.baseline:
        binaries["baseline"] = args.baseline
    for binary in binaries.values():
        stride_time(binary, 2)  # warm-up
    commands = {}
    if args.stride:
        commands["command"] = args.stride
    if args.stride_baseline:
        commands["baseline command"] = args.stride_baseline
    names = ["toppra"] + list(binaries) + list(commands)
    times = {who: [] for who in names}
    ratios = []
    scratch = tempfile.TemporaryDirectory(prefix="stride-bench-")
    out = scratch.name
    for r in range(args.rounds):
        # Rotate which goes first, so that no one always runs after the same neighbour.
        order = names[r % len(names):] + names[:r % len(names)]
        got = {}
        for who in order:
            if who == "toppra":
                start = time.perf_counter()
                algo.compute_parameterization(v, v)
                got[who] = time.perf_counter() - start
            elif who in commands:
                got[who] = command_time(commands[who], os.path.join(out, "run"))
            else:
                got[who] = stride_time(binaries[who], args.inner)
            times[who].append(got[who])
        ratios.append({who: got["toppra"] / got[who] for who in names[1:]})
    scratch.cleanup()
    tops, strides = times["toppra"], times["stride"]
    print(f"Example 1, {args.rounds} interleaved rounds (toppra {args.n} intervals, seidel; "
          f"stride median of {args.inner} solves per round)")
    print(f"  toppra compute_parameterization: median {1e3 * statistics.median(tops):.2f} ms, "
          f"T = {t_toppra:.6f} s at sdot(0) = sdot(1) = {v:.6f}")
    print(f"  stride solve_uncertified:        median {1e3 * statistics.median(strides):.3f} ms, "
          f"T = {t_stride:.6f} s (relative difference {abs(t_toppra / t_stride - 1):.2e})")
    if args.baseline:
        print(f"  baseline solve_uncertified:      median "
              f"{1e3 * statistics.median(times['baseline']):.3f} ms ({args.baseline})")
    if args.stride:
        print(f"  stride solve --no-figures:       median "
              f"{1e3 * statistics.median(times['command']):.1f} ms (the whole certified command)")
    for who in names[1:]:
        rs = [r[who] for r in ratios]
        print(f"  toppra / {who}: median of the per-round ratios {statistics.median(rs):.1f}x "
              f"(min {min(rs):.1f}x, max {max(rs):.1f}x)")
    if args.stride_baseline:
        print(f"  baseline command:                median "
              f"{1e3 * statistics.median(times['baseline command']):.1f} ms "
              f"({args.stride_baseline})")
    if args.baseline:
        rs = [r["stride"] / r["baseline"] for r in ratios]
        print(f"  baseline / stride: median of the per-round ratios {statistics.median(rs):.2f}x")
    if args.stride and args.stride_baseline:
        rs = [r["command"] / r["baseline command"] for r in ratios]
        print(f"  baseline command / command: median of the per-round ratios "
              f"{statistics.median(rs):.2f}x")
    if args.stride:
        rs = [r["stride"] / r["command"] for r in ratios]
        print(f"  command / solve_uncertified: median of the per-round ratios "
              f"{statistics.median(rs):.1f}x")


if __name__ == "__main__":
    main()
