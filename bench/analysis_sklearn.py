#!/usr/bin/env python3
"""scikit-learn reference for the clustering of `pursuit analyze`: the same exported feature
matrix, the same K range and restarts.

Runs, on DIR/analysis/features.csv (written by `pursuit analyze DIR`):
- KMeans for K = 1..10 with random initial centroids and 10 restarts (the elbow curve),
- KMeans at the chosen K with k-means++,
- TSNE to 2-D (perplexity 30, Barnes-Hut),
- GaussianMixture with the same K on 10 PCA components,
and prints the time of each and the total.

Usage: python3 bench/analysis_sklearn.py DIR/analysis [--k 4] [--restarts 10]
"""
import argparse
import time

import numpy as np
from sklearn.cluster import KMeans
from sklearn.decomposition import PCA
from sklearn.manifold import TSNE
from sklearn.mixture import GaussianMixture


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("analysis_dir")
    ap.add_argument("--k", type=int, default=4)
    ap.add_argument("--restarts", type=int, default=10)
    ap.add_argument("--k-max", type=int, default=10)
    args = ap.parse_args()
    data = np.loadtxt(f"{args.analysis_dir}/features.csv", delimiter=",", skiprows=1)
    x = data[:, 1:]
    print(f"features: {x.shape[0]} games x {x.shape[1]} dimensions")
    times = {}
    t0 = time.perf_counter()
    sse = []
    for k in range(1, args.k_max + 1):
        sse.append(KMeans(n_clusters=k, init="random", n_init=args.restarts, random_state=0).fit(x).inertia_)
    times["kmeans elbow (random init)"] = time.perf_counter() - t0
    t = time.perf_counter()
    KMeans(n_clusters=args.k, init="k-means++", n_init=args.restarts, random_state=0).fit(x)
    times["kmeans k-means++ at K"] = time.perf_counter() - t
    t = time.perf_counter()
    TSNE(n_components=2, perplexity=30.0, random_state=0).fit_transform(x)
    times["t-SNE"] = time.perf_counter() - t
    t = time.perf_counter()
    reduced = PCA(n_components=min(10, x.shape[1])).fit_transform(x)
    GaussianMixture(n_components=args.k, n_init=3, reg_covar=1e-3, random_state=0).fit(reduced)
    times["PCA + GMM"] = time.perf_counter() - t
    total = time.perf_counter() - t0
    for name, s in times.items():
        print(f"{name}: {s:.3f} s")
    print("elbow SSE:", " ".join(f"{v:.1f}" for v in sse))
    print(f"scikit-learn total: {total:.3f} s")


if __name__ == "__main__":
    main()
