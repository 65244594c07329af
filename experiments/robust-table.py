#!/usr/bin/env python3
"""The per-seed table of the robust experiments (experiments/robust-seeds.sh), as Markdown.

    python3 experiments/robust-table.py [results/robust] > results/robust/README.md

Reads each run's summary.json (training time and where it went), test/ and test-greedy/
summary.json (success, capture locations) and exploit/exploit.json (both sides against their
exact best responses and the optimum), and checks the targets of issue 11 (quality) and
issue 29 (training in 10 minutes). Each run's configuration is its own config.json: its name
and update rate are in the table.
"""
import json
import sys
from pathlib import Path

TARGETS = [
    ("pursuers vs best response >= 95%", lambda r: r["br"] >= 0.95),
    ("vs greedy and co-trained >= 99.9%", lambda r: r["greedy"] >= 0.999 and r["co"] >= 0.999),
    ("time / V+ vs best response <= 1.1", lambda r: r["br_time"] <= 1.1),
    ("evader vs optimal: time / V+ >= 0.95", lambda r: r["ev_opt"] >= 0.95),
    ("evader vs best response: time / V- >= 0.9", lambda r: r["ev_br"] >= 0.9),
    ("training <= 10 min", lambda r: r["seconds"] <= 600),
]


def load(path):
    with open(path) as f:
        return json.load(f)


def row(run):
    train, test = load(run / "summary.json"), load(run / "test/summary.json")
    greedy, exploit = load(run / "test-greedy/summary.json"), load(run / "exploit/exploit.json")
    p, e = exploit["pursuers"], exploit["evader"]
    config = load(run / "config.json")
    return {
        "run": run.name,
        "config": config["name"],
        "update_every": config["train"]["update_every"],
        "seconds": train["seconds"],
        "timing": train["timing"],
        "co": test["success_rate"],
        "co_steps": test["mean_capture_steps"],
        "greedy": greedy["success_rate"],
        "greedy_steps": greedy["mean_capture_steps"],
        "br": p["success_rate"],
        "br_time": p["ratio_to_v_upper"]["mean"],
        "br_worst": p["ratio_to_v_upper"]["worst"],
        "ev_br": e["ratio_to_v_lower"]["mean"],
        "ev_opt": e["ratio_to_v_upper"]["mean"],
        "loc": test["capture_locations"],
        "loc_greedy": greedy["capture_locations"],
        "analysis": load(run / "test/analysis/analysis.json") if (run / "test/analysis/analysis.json").is_file() else None,
    }


def main():
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "results/robust")
    runs = [row(d) for d in sorted(root.iterdir()) if (d / "summary.json").is_file() and (d / "exploit/exploit.json").is_file()]
    pct = lambda x: f"{100 * x:.1f}%"
    locs = lambda l: f"{l['boundary']} / {l['corner']} / {l['interior']}"
    print("# The robust experiments over training seeds\n")
    print("Made by `experiments/robust-seeds.sh` (each run: `pursuit train --config configs/CONFIG.toml")
    print("--seed SEED`, then `eval`, `eval --evader greedy` and `exploit` on the same 1000 test starts,")
    print("seed 20250101); this table by `python3 experiments/robust-table.py > results/robust/README.md`.\n")
    print("| run | config (update_every) | training | vs co-trained | vs greedy | vs best response | time / V+ vs best response (worst) "
          "| evader vs best response: time / V- | evader vs optimal: time / V+ | targets |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        met = [name for name, ok in TARGETS if not ok(r)]
        print(f"| {r['run']} | {r['config']} ({r['update_every']}) | {r['seconds'] / 60:.1f} min | {pct(r['co'])} ({r['co_steps']:.2f} steps) "
              f"| {pct(r['greedy'])} ({r['greedy_steps']:.2f}) | {pct(r['br'])} | {r['br_time']:.3f} ({r['br_worst']:.2f}) "
              f"| {r['ev_br']:.3f} | {r['ev_opt']:.3f} | {'all met' if not met else 'missed: ' + '; '.join(met)} |")
    if any(r["config"] == "r1-robust-fast" for r in runs):
        print("\n`r1-robust-fast` is the working name under which `configs/r1-robust.toml` as of 2026-12-23 (one update per")
        print("50 environment steps, exploitability every 10,000 episodes) was tried and run on three seeds,")
        print("before it replaced the file's earlier settings (one update per 25 steps, exploitability every 5,000),")
        print("which trained in 17-34 minutes. The name labels the run; it changes nothing in training.")
    print("\nWhere the training time went (seconds of wall time; the teacher's term is part of the updates):\n")
    print("| run | total | games | updates | league (snapshots, best-response tables) | exploitability |")
    print("|---|---|---|---|---|---|")
    for r in runs:
        t = r["timing"]
        print(f"| {r['run']} | {r['seconds']:.0f} | {t['games']:.0f} | {t['updates']:.0f} | {t['league']:.0f} "
              f"| {t['exploitability']:.0f} |")
    print("\nCapture locations (boundary / corner / interior of 1000 games; the paper's E1: 675 / 100 / 224):\n")
    print("| run | vs co-trained evader | vs greedy evader |")
    print("|---|---|---|")
    for r in runs:
        print(f"| {r['run']} | {locs(r['loc'])} | {locs(r['loc_greedy'])} |")


    print("\nThe behaviour analysis of the co-trained test games (`pursuit analyze`):\n")
    print("| run | K (knee) | strategies | games with a lazy pursuer |")
    print("|---|---|---|---|")
    for r in runs:
        a = r["analysis"]
        if a:
            print(f"| {r['run']} | {a['k']} ({a['knee']}) | {'; '.join(a['strategies'])} | {a['lazy_games']} of {a['games']} |")
    cap = root / "capacity-r1/exploit/exploit.json"
    if cap.is_file():
        c = load(cap)
        p, e = c["pursuers"], c["evader"]
        print("\nThe capacity check (`pursuit imitate --config configs/r1-robust.toml --epochs 40 --boost 40`,")
        print("actors of the paper's 6 -> 128 -> 128 -> 5 shape imitating the exact optimal players on every")
        print("state, then `pursuit exploit` on the same 1000 test starts):\n")
        print("| actors | vs best response | time / V+ (worst) | evader vs best response: time / V- | evader vs optimal: time / V+ |")
        print("|---|---|---|---|---|")
        print(f"| imitating the exact optimum | {pct(p['success_rate'])} | {p['ratio_to_v_upper']['mean']:.3f} "
              f"({p['ratio_to_v_upper']['worst']:.2f}) | {e['ratio_to_v_lower']['mean']:.3f} | {e['ratio_to_v_upper']['mean']:.3f} |")


if __name__ == "__main__":
    main()
