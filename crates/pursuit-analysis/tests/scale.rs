//! The analysis at a sweep's scale: 100,000 games. In its own test binary, so that the peak
//! memory it reads is this test's alone.

use pursuit_analysis::features::{FeatureSet, features};
use pursuit_analysis::labels::{LabelConfig, label_game};
use pursuit_analysis::tsne::{Params, embed};
use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::{GameConfig, simulate};
use rayon::prelude::*;

/// The process's peak resident memory (`VmHWM`), in bytes.
fn peak_memory() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux's /proc");
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).expect("a VmHWM line");
    let kb: u64 = line.split_whitespace().nth(1).and_then(|v| v.parse().ok()).expect("a number of kB");
    kb * 1024
}

/// t-SNE of the features of 100,000 greedy games, every game: the random-projection forest
/// finds the neighbours and the FFT grid the repulsion (both used from 50,000 points), and it
/// finishes with a finite embedding in less than 4 GB. The schedule is shortened to 40
/// iterations: what could fail at this size (the forest, the affinities, the grids as the
/// embedding spreads) runs in every iteration, and the full schedule is `pursuit bench analyze`'s
/// (see the README).
#[test]
fn tsne_of_100000_games_finishes_in_bounded_memory() {
    let game = GameConfig::default().validate().unwrap();
    let records = simulate(&game, &GreedyPursuers, &GreedyEvader, 100_000, 11, &|| {});
    let labels: Vec<_> = records.par_iter().map(|r| label_game(&game, r, &LabelConfig::default())).collect();
    let x = features(FeatureSet::Sequence, &game, &records, &labels);
    let params = Params { early_iterations: 20, iterations: 20, ..Params::default() };
    let e = embed(x.view(), &params);
    assert_eq!(e.points.dim(), (100_000, 2));
    assert!(e.points.iter().all(|v| v.is_finite()), "a coordinate is not finite");
    assert!(e.kl.is_finite() && e.kl > 0.0, "KL {}", e.kl);
    // The embedding has spread from its start (a standard deviation of 1e-4).
    let sd = (e.points.column(0).iter().map(|v| v * v).sum::<f64>() / 100_000.0).sqrt();
    assert!(sd > 0.1, "standard deviation {sd}");
    let peak = peak_memory();
    assert!(peak < 4 << 30, "peak memory {:.2} GB", peak as f64 / 1e9);
}
