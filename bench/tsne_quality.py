#!/usr/bin/env python3
"""openTSNE against the t-SNE of `pursuit analyze`, on the same features: time, the
Kullback-Leibler divergence and the trustworthiness of both embeddings.

Reads DIR/features.csv and DIR/clusters.csv (written by `pursuit analyze` or
`pursuit bench analyze --out DIR`): the clustered games' features and our embedding of them
(`tsne_x`, `tsne_y`). Embeds the same games with openTSNE (its defaults: perplexity 30,
exaggeration 12 for 250 iterations then 500, PCA start; Barnes-Hut below 10,000 points and FFT
above) on `--threads` threads, and scores both embeddings the same way:
- KL(P || Q), P the perplexity-30 affinities of openTSNE's nearest neighbours (one P for
  both: exact neighbours up to 20,000 games, Annoy's above, where the exact ones would take
  O(n^2) distances), Q the exact Student-t affinities of the embedding (the normalisation
  summed over every pair, by blocks);
- trustworthiness (scikit-learn, 10 neighbours), on at most `--trust-sample` games.

With `--ours-only`, openTSNE is not run and only our embedding is scored (the same P: openTSNE's
neighbours are seeded), to score a new embedding beside an earlier run's openTSNE figures.

Usage: python3 bench/tsne_quality.py DIR [--threads 2] [--ours-seconds S] [--ours-only] [--json FILE]
"""
import argparse
import json
import os
import time

import numpy as np


def load(folder):
    feats = np.loadtxt(f"{folder}/features.csv", delimiter=",", skiprows=1, ndmin=2)
    games = feats[:, 0].astype(np.int64)
    x = feats[:, 1:]
    with open(f"{folder}/clusters.csv") as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    g = header.index("game")
    tx, ty = header.index("tsne_x"), header.index("tsne_y")
    # Games that were not embedded (above `tsne_max_games`) have empty coordinates.
    ours = {int(r[g]): (float(r[tx]), float(r[ty])) for r in rows if r[tx] and r[ty]}
    keep = [i for i, game in enumerate(games) if game in ours and np.isfinite(ours[game][0])]
    x = x[keep]
    y = np.array([ours[games[i]] for i in keep])
    x = x[:, x.std(axis=0) > 0]
    return x, y


def normalisation(y, threads, block=512):
    """Z = sum over pairs i != j of 1 / (1 + |y_i - y_j|^2), exactly, by blocks (with PyTorch's
    threads when it is installed: at 100,000 points that is 10^10 pairs)."""
    n = y.shape[0]
    try:
        import torch
    except ImportError:
        torch = None
    z = 0.0
    if torch is not None:
        torch.set_num_threads(threads)
        t = torch.from_numpy(np.ascontiguousarray(y, dtype=np.float64))
        for lo in range(0, n, block):
            d2 = torch.cdist(t[lo:lo + block], t).square_()
            z += float(d2.add_(1.0).reciprocal_().sum()) - min(block, n - lo)
        return z
    for lo in range(0, n, block):
        d2 = ((y[lo:lo + block, None, :] - y[None, :, :]) ** 2).sum(-1)
        z += (1.0 / (1.0 + d2)).sum() - min(block, n - lo)  # without the diagonal
    return z


def kl_divergence(p, y, threads):
    """KL(P || Q) for a sparse symmetric P summing to 1 and the embedding y."""
    z = normalisation(y, threads)
    p = p.tocoo()
    d2 = ((y[p.row] - y[p.col]) ** 2).sum(-1)
    q = 1.0 / (1.0 + d2) / z
    mask = p.data > 0
    return float((p.data[mask] * np.log(p.data[mask] / q[mask])).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--trust-sample", type=int, default=5000)
    ap.add_argument("--ours-seconds", type=float, help="our t-SNE time, printed beside openTSNE's")
    ap.add_argument("--ours-only", action="store_true", help="score our embedding only")
    ap.add_argument("--json", help="write the figures to this new file")
    args = ap.parse_args()
    if args.json and os.path.exists(args.json):
        raise SystemExit(f"{args.json}: exists; give a new file")
    from openTSNE import TSNE, affinity
    from sklearn.manifold import trustworthiness

    x, ours = load(args.folder)
    n = x.shape[0]
    print(f"features: {n} games x {x.shape[1]} varying dimensions")
    embeddings = [("pursuit", ours)]
    t_open = None
    if not args.ours_only:
        t0 = time.perf_counter()
        theirs = np.asarray(TSNE(perplexity=30, n_jobs=args.threads, random_state=0).fit(x))
        t_open = time.perf_counter() - t0
        embeddings.append(("opentsne", theirs))
    method = "exact" if n <= 20000 else "annoy"
    p = affinity.PerplexityBasedNN(x, perplexity=30, method=method, n_jobs=args.threads, random_state=0).P
    rng = np.random.default_rng(0)
    sample = rng.choice(n, size=min(n, args.trust_sample), replace=False)
    figures = {"games": n, "opentsne_s": t_open, "p_neighbours": method}
    for name, y in embeddings:
        figures[f"{name}_kl"] = kl_divergence(p, y, args.threads)
        figures[f"{name}_trustworthiness"] = float(trustworthiness(x[sample], y[sample], n_neighbors=10))
    if args.ours_seconds is not None:
        figures["pursuit_s"] = args.ours_seconds
    if t_open is not None:
        print(f"openTSNE ({args.threads} threads): {t_open:.2f} s"
              + (f"; pursuit: {args.ours_seconds:.2f} s" if args.ours_seconds is not None else ""))
    for name, _ in embeddings:
        print(f"{name}: KL {figures[name + '_kl']:.4f}, trustworthiness {figures[name + '_trustworthiness']:.4f}")
    if args.json:
        with open(args.json, "x") as f:
            json.dump(figures, f, indent=2)


if __name__ == "__main__":
    main()
