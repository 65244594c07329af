#!/usr/bin/env python3
"""Pure-Python reference of the pursuit grid game's step, for `pursuit bench env`.

The same game as crates/pursuit-env (rules version 1) and the same loop as
pursuit_env::bench::EnvBench: one game, moves read from a pre-drawn table of random moves, and
per round: step (moves with speeds, walls and obstacles), capture judged, rewards, every agent's
observation; a finished game is reset with a fresh random start. Written plainly, as a careful
Python programmer would (lists and tuples, no numpy: per-step numpy calls on 3 agents are slower
than plain Python).

Usage: python3 bench/env_step.py [--rounds N] [--repeats R]
Prints the median rate in agent-steps per second.
"""
import argparse
import random
import time

STAY, UP, DOWN, LEFT, RIGHT = range(5)
DELTA = [(0, 0), (0, 1), (0, -1), (-1, 0), (1, 0)]


class Game:
    def __init__(self, width=10, height=10, n_pursuers=2, pursuer_speed=1, evader_speed=1,
                 capture_radius=1, max_steps=50, rho=1.0, d_l=100.0, obstacles=()):
        self.w, self.h, self.n = width, height, n_pursuers
        self.speeds = [pursuer_speed] * n_pursuers + [evader_speed]
        self.r, self.max_steps, self.rho, self.d_l = capture_radius, max_steps, rho, d_l
        self.blocked = set()
        for (x, y, rw, rh) in obstacles:
            for yy in range(y, y + rh):
                for xx in range(x, x + rw):
                    self.blocked.add((xx, yy))
        self.free = [(x, y) for y in range(height) for x in range(width) if (x, y) not in self.blocked]
        cx, cy = (width - 1) // 2, (height - 1) // 2
        self.evader_starts = [(cx, cy), (cx + 1, cy), (cx, cy + 1), (cx + 1, cy + 1)]
        self.scale = 1.0 / (max(width, height) - 1)

    def is_free(self, x, y):
        return 0 <= x < self.w and 0 <= y < self.h and (x, y) not in self.blocked

    def reset(self, rng):
        n, r = self.n, self.r
        while True:
            e = self.evader_starts[rng.randrange(4)]
            ps = [self.free[rng.randrange(len(self.free))] for _ in range(n)]
            ok = all(p != e and abs(p[0] - e[0]) + abs(p[1] - e[1]) > r for p in ps)
            if ok and len(set(ps)) == n:
                self.pos = ps + [e]
                self.t = 0
                return

    def step(self, moves):
        pos = self.pos
        for i, m in enumerate(moves):
            if m == STAY:
                continue
            dx, dy = DELTA[m]
            x, y = pos[i]
            for _ in range(self.speeds[i]):
                nx, ny = x + dx, y + dy
                if not self.is_free(nx, ny):
                    break
                x, y = nx, ny
            pos[i] = (x, y)
        self.t += 1
        ex, ey = pos[self.n]
        best, capturer = None, None
        for i in range(self.n):
            px, py = pos[i]
            d = abs(px - ex) + abs(py - ey)
            if d <= self.r and (best is None or d < best):
                best, capturer = d, i
        done = capturer is not None or self.t >= self.max_steps
        # Rewards (Eqs. 12-15, shared mode).
        if not done:
            rewards = [-self.rho] * self.n + [self.rho]
        elif capturer is not None:
            rewards = [self.d_l] * self.n + [-self.d_l]
        else:
            rewards = [-self.d_l] * self.n + [self.d_l]
        # Observations: own cell, then offsets of the others, scaled.
        s = self.scale
        obs = []
        for i, (x, y) in enumerate(pos):
            o = [x * s, y * s]
            for j, (qx, qy) in enumerate(pos):
                if j != i:
                    o.append((qx - x) * s)
                    o.append((qy - y) * s)
            obs.append(o)
        return obs, rewards, done


def run(game, rng, table, rounds):
    n_agents = game.n + 1
    cursor, finished, checksum = 0, 0, 0.0
    for _ in range(rounds):
        moves = table[cursor]
        cursor = (cursor + 1) % len(table)
        obs, rewards, done = game.step(moves)
        checksum += obs[0][0] + rewards[0]
        if done:
            finished += 1
            game.reset(rng)
    return finished, checksum, n_agents


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=300_000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rng = random.Random(1)
    game = Game()
    table = [[rng.randrange(5) for _ in range(game.n + 1)] for _ in range(4096)]
    game.reset(rng)
    run(game, rng, table, args.rounds // 10)
    rates = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        _, _, n_agents = run(game, rng, table, args.rounds)
        rates.append(args.rounds * n_agents / (time.perf_counter() - t0))
    rates.sort()
    median = rates[len(rates) // 2]
    print(f"python reference, 1 thread: {median / 1e6:.3f} M agent-steps/s (median of {len(rates)})")


if __name__ == "__main__":
    main()
