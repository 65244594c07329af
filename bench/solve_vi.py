#!/usr/bin/env python3
"""Straightforward numpy value iteration for the grid pursuit game: the reference that
`pursuit bench solve` is measured against.

Two pursuers, one evader, bounded grid, no obstacles, speeds 1, capture radius 1 (the paper's
rules). Values are capture times in rounds: V+ (the pursuers commit first: min over joint
pursuer moves of max over evader moves) and V- (the evader commits first). Starting from
"infinity" off the captured states, each sweep applies the one-round Bellman operator to every
state at once with fancy indexing, until nothing changes.

Usage: python3 bench/solve_vi.py [--side 7] [--repeats 3] [--check values.bin]
--check compares the values with a `values.bin` written by `pursuit solve` for the same game.
"""
import argparse
import struct
import time

import numpy as np

INF = np.int32(1 << 20)


def tables(side, radius=1):
    cells = [(x, y) for y in range(side) for x in range(side)]
    index = {c: i for i, c in enumerate(cells)}
    deltas = [(0, 0), (0, 1), (0, -1), (-1, 0), (1, 0)]  # stay, up, down, left, right
    dest = np.zeros((len(cells), 5), dtype=np.int64)
    for i, (x, y) in enumerate(cells):
        for m, (dx, dy) in enumerate(deltas):
            nx, ny = x + dx, y + dy
            dest[i, m] = index[(nx, ny)] if 0 <= nx < side and 0 <= ny < side else i
    xy = np.array(cells)
    dist = np.abs(xy[:, None, :] - xy[None, :, :]).sum(-1)  # [F, F]
    near = dist <= radius
    captured = near[:, None, :] | near[None, :, :]  # [p1, p2, e]
    return dest, captured


def solve(side, upper):
    dest, captured = tables(side)
    f = dest.shape[0]
    v = np.where(captured, 0, INF).astype(np.int32)
    sweeps = 0
    while True:
        sweeps += 1
        if upper:
            best = np.full((f, f, f), INF, dtype=np.int32)
            for a1 in range(5):
                for a2 in range(5):
                    worst = np.zeros((f, f, f), dtype=np.int32)
                    for ae in range(5):
                        nxt = v[dest[:, a1][:, None, None], dest[:, a2][None, :, None], dest[:, ae][None, None, :]]
                        np.maximum(worst, nxt, out=worst)
                    np.minimum(best, worst, out=best)
        else:
            best = np.zeros((f, f, f), dtype=np.int32)
            for ae in range(5):
                least = np.full((f, f, f), INF, dtype=np.int32)
                for a1 in range(5):
                    for a2 in range(5):
                        nxt = v[dest[:, a1][:, None, None], dest[:, a2][None, :, None], dest[:, ae][None, None, :]]
                        np.minimum(least, nxt, out=least)
                np.maximum(best, least, out=best)
        new = np.where(captured, 0, np.minimum(best + 1, INF)).astype(np.int32)
        if np.array_equal(new, v):
            return v, sweeps
        v = new


def read_values_bin(path):
    data = open(path, "rb").read()
    assert data[:8] == b"PURSUITV"
    _version, w, h, n, f = struct.unpack("<5I", data[8:28])
    start = 28 + 4 * f
    states = f ** (n + 1)
    up = np.frombuffer(data[start:start + 2 * states], dtype="<u2").astype(np.int64)
    low = np.frombuffer(data[start + 2 * states:start + 4 * states], dtype="<u2").astype(np.int64)
    return w, h, up.reshape(f, f, f), low.reshape(f, f, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=7)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--check", help="a values.bin of the same game to compare with")
    args = ap.parse_args()
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        up, su = solve(args.side, True)
        low, sl = solve(args.side, False)
        times.append(time.perf_counter() - t0)
    times.sort()
    print(f"numpy value iteration {args.side} x {args.side}: {times[len(times) // 2]:.3f} s "
          f"({su} + {sl} sweeps, max V+ {up.max()}, median of {len(times)})")
    if args.check:
        w, h, rup, rlow = read_values_bin(args.check)
        assert (w, h) == (args.side, args.side), "values.bin is of another grid"
        unreach = lambda a: np.where(a >= INF, 65535, a)
        assert np.array_equal(unreach(up), rup), "V+ differs from values.bin"
        assert np.array_equal(unreach(low), rlow), "V- differs from values.bin"
        print(f"values agree with {args.check} on all {up.size} states")


if __name__ == "__main__":
    main()
