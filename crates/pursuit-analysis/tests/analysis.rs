//! The labelling and the whole analysis on fixture games and on simulated sets.

use pursuit_analysis::analysis::{AnalysisConfig, analyze};
use pursuit_analysis::behaviours::Behaviour;
use pursuit_analysis::labels::{LabelConfig, label_game};
use pursuit_analysis::outputs::write_report;
use pursuit_analysis::taxonomy::Action::{self, *};
use pursuit_env::Valid;
use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::{Game, GameConfig, GameRecord, Move, Outcome, Pos, simulate};

/// A record from explicit paths (pursuers, then the evader), all of the same length; moves are
/// read off the displacements. The outcome is whatever the rules say of the last positions.
fn record(game: &Game, paths: &[&[(i32, i32)]]) -> GameRecord {
    let lifted: Vec<Vec<[i32; 3]>> =
        paths.iter().map(|p| p.iter().map(|&(x, y)| [x, y, 0]).collect()).collect();
    let lifted: Vec<&[[i32; 3]]> = lifted.iter().map(Vec::as_slice).collect();
    record3(game, &lifted)
}

fn game() -> Game {
    GameConfig::default().validate().unwrap()
}

fn actions(game: &Game, r: &GameRecord, k: usize) -> Vec<Action> {
    label_game(game, r, &LabelConfig::default()).actions.iter().map(|row| row[k]).collect()
}

#[test]
fn a_serpentine_pursuer_is_labelled_drive_intercept_alternating() {
    let g = game();
    // Evader climbs x = 5; pursuer_0 behind-left goes right, up, right, up; pursuer_1 waits.
    let p0: &[(i32, i32)] = &[(1, 0), (2, 0), (2, 1), (3, 1), (3, 2)];
    let p1: &[(i32, i32)] = &[(9, 0); 5];
    let e: &[(i32, i32)] = &[(5, 3), (5, 4), (5, 5), (5, 6), (5, 7)];
    let r = record(&g, &[p0, p1, e]);
    assert_eq!(actions(&g, &r, 0), vec![Drive, Intercept, Drive, Intercept]);
    assert_eq!(actions(&g, &r, 1), vec![Idle; 4]);
    let a = analyze(&g, std::slice::from_ref(&r), &Valid::new(AnalysisConfig::default()).unwrap());
    assert!(
        a.spans[0]
            .iter()
            .any(|s| s.behaviour == Behaviour::Serpentine && s.agent == 0 && (s.start, s.end) == (0, 4))
    );
}

#[test]
fn a_pursuer_pushing_into_a_wall_is_idle() {
    let g = game();
    // pursuer_0 on the left wall keeps trying to go left: it does not move, so idle.
    let p0: &[(i32, i32)] = &[(0, 5), (0, 5), (0, 5)];
    let p1: &[(i32, i32)] = &[(9, 0), (9, 1), (9, 2)];
    let e: &[(i32, i32)] = &[(5, 5), (5, 6), (5, 7)];
    let mut r = record(&g, &[p0, p1, e]);
    r.moves[0] = Move::Left;
    r.moves[3] = Move::Left;
    assert_eq!(actions(&g, &r, 0), vec![Idle, Idle]);
}

#[test]
fn a_standing_evader_keeps_its_last_heading_and_first_uses_its_first_move() {
    let g = game();
    // The evader stands still at t = 0 and 1, moves right at t = 2, stands at t = 3.
    // pursuer_0 is at the evader's left moving right towards it:
    //   with heading +x (its first future move) the pursuer is behind: chase at t = 0, 1;
    //   at t = 3 the heading is still +x (its last move): chase again.
    let p0: &[(i32, i32)] = &[(0, 5), (1, 5), (2, 5), (3, 5), (4, 5)];
    let p1: &[(i32, i32)] = &[(9, 0); 5];
    let e: &[(i32, i32)] = &[(6, 5), (6, 5), (6, 5), (7, 5), (7, 5)];
    let r = record(&g, &[p0, p1, e]);
    assert_eq!(actions(&g, &r, 0), vec![Chase, Chase, Chase, Chase]);
    // With the default heading (+y) the same pursuer would be level, moving towards it: also
    // chase; so check a case that differs: pursuer above the evader moving down.
    let p0: &[(i32, i32)] = &[(6, 9), (6, 8), (6, 7)];
    let e_still: &[(i32, i32)] = &[(6, 4), (6, 4), (6, 4)];
    let p1: &[(i32, i32)] = &[(0, 0); 3];
    let r = record(&g, &[p0, p1, e_still]);
    // Never moves: heading +y, the pursuer is ahead coming straight at it: engage.
    assert_eq!(actions(&g, &r, 0), vec![Engage, Engage]);
    let e_left: &[(i32, i32)] = &[(6, 4), (6, 4), (5, 4)];
    let r = record(&g, &[p0, p1, e_left]);
    // Heading -x from its first move: the pursuer is to its right side, moving down
    // (perpendicular to the line of sight in that frame).
    let want = pursuit_analysis::taxonomy::classify(Pos::new(6, 9), (0, -1), Pos::new(6, 4), (-1, 0));
    assert_eq!(actions(&g, &r, 0)[0], want);
    assert_ne!(want, Engage);
}

#[test]
fn speed_two_moves_are_labelled() {
    let g = GameConfig { pursuer_speed: 2, ..GameConfig::default() }.validate().unwrap();
    let p0: &[(i32, i32)] = &[(5, 0), (5, 2)];
    let p1: &[(i32, i32)] = &[(0, 9), (0, 9)];
    let e: &[(i32, i32)] = &[(5, 6), (5, 7)];
    let r = record(&g, &[p0, p1, e]);
    assert_eq!(actions(&g, &r, 0), vec![Chase]);
}

#[test]
fn swapping_the_pursuers_changes_no_cooperative_action() {
    let g = game();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 30, 4, &|| {});
    for r in &set {
        let mut swapped = r.clone();
        for t in 0..=r.steps() {
            swapped.positions.swap(t * 3, t * 3 + 1);
        }
        let (a, b) =
            (label_game(&g, r, &LabelConfig::default()), label_game(&g, &swapped, &LabelConfig::default()));
        assert_eq!(a.coop, b.coop);
        for (x, y) in a.actions.iter().zip(&b.actions) {
            assert_eq!((x[0], x[1]), (y[1], y[0]));
        }
    }
}

#[test]
fn lazy_means_more_than_five_slack_steps() {
    let g = game();
    let stay = |n: usize| -> Vec<(i32, i32)> { vec![(0, 0); n] };
    let climb = |n: usize| -> Vec<(i32, i32)> { (0..n as i32).map(|i| (9, i)).collect() };
    let e = |n: usize| -> Vec<(i32, i32)> { vec![(5, 9); n] };
    for (steps, lazy) in [(5, false), (6, true)] {
        let r = record(&g, &[&stay(steps + 1), &climb(steps + 1), &e(steps + 1)]);
        let l = label_game(&g, &r, &LabelConfig::default());
        assert_eq!(l.slack_steps[0], steps);
        assert_eq!(l.lazy, vec![lazy, false], "{steps} steps");
    }
}

#[test]
fn the_whole_analysis_is_consistent_and_deterministic() {
    let g =
        GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 150, 8, &|| {});
    let config = Valid::new(AnalysisConfig { restarts: 3, ..AnalysisConfig::default() }).unwrap();
    let a = analyze(&g, &set, &config);
    // The coop table is symmetric, and its upper triangle plus the steps without a pair is every
    // step of every captured game.
    for i in 0..6 {
        for j in 0..6 {
            assert_eq!(a.coop[0].table[i][j], a.coop[0].table[j][i]);
        }
    }
    let upper: u64 =
        (0..6).flat_map(|i| (i..6).map(move |j| (i, j))).map(|(i, j)| a.coop[0].table[i][j]).sum();
    let steps: u64 = set.iter().filter(|r| r.outcome.captured).map(|r| r.steps() as u64).sum();
    assert_eq!(upper + a.coop[0].no_coop_steps, steps);
    let c = a.clustering.as_ref().expect("enough games to cluster");
    assert!(c.k >= 1 && c.k <= 10);
    assert_eq!(c.strategies.len(), c.k);
    assert_eq!(c.labels.len(), c.games.len());
    // Same seed, same everything, down to the bytes of every file written.
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    let mut outputs = Vec::new();
    for dir in &dirs {
        let a = analyze(&g, &set, &config);
        write_report(dir.path(), &g, &set, &a, &config, "test").unwrap();
        let mut files = Vec::new();
        for sub in ["", "figures"] {
            let mut names: Vec<_> = std::fs::read_dir(dir.path().join(sub))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.is_file())
                .collect();
            names.sort();
            for p in names {
                files.push((p.file_name().unwrap().to_owned(), std::fs::read(&p).unwrap()));
            }
        }
        outputs.push(files);
    }
    assert_eq!(outputs[0].len(), outputs[1].len());
    for (x, y) in outputs[0].iter().zip(&outputs[1]) {
        assert!(x == y, "{:?} differs between two runs with the same seed", x.0);
    }
    // analysis.md links every figure, and every linked figure exists.
    let md = std::fs::read_to_string(dirs[0].path().join("analysis.md")).unwrap();
    for (name, _) in outputs[0].iter().filter(|(n, _)| n.to_string_lossy().ends_with(".png")) {
        let link = format!("figures/{}", name.to_string_lossy());
        assert!(md.contains(&link), "analysis.md does not link {link}");
    }
    for fig in ["coop_heatmap", "elbow", "tsne", "panels", "strategy-1"] {
        assert!(dirs[0].path().join(format!("figures/{fig}.png")).is_file());
        assert!(dirs[0].path().join(format!("figures/{fig}.svg")).is_file());
    }
}

#[test]
fn too_few_games_skip_the_clustering_with_a_reason() {
    let g = game();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 5, 1, &|| {});
    let a = analyze(&g, &set, &Valid::new(AnalysisConfig::default()).unwrap());
    assert!(a.clustering.is_none());
    assert!(a.clustering_skipped.unwrap().contains("at least"));
}

/// Regression: bhtsne's Barnes-Hut t-SNE recursed without end (a stack overflow, aborting the
/// process) on the features of these 150 games; the t-SNE of `pursuit_analysis::tsne` (an
/// iterative, depth-capped quadtree) embeds them.
#[test]
fn tsne_of_150_greedy_games_does_not_overflow_the_stack() {
    let g = game();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 150, 8, &|| {});
    let a =
        analyze(&g, &set, &Valid::new(AnalysisConfig { restarts: 2, ..AnalysisConfig::default() }).unwrap());
    let c = a.clustering.expect("clustered");
    assert!(c.tsne.iter().all(|v| v.is_finite()));
}

#[test]
fn each_single_action_in_a_one_step_game() {
    let g = game();
    // The evader steps up from (5, 5); pursuer_0 starts at `from` and steps by `v`.
    type Case = ((i32, i32), (i32, i32), Action);
    let cases: [Case; 8] = [
        ((5, 2), (0, 1), Chase),
        ((3, 3), (1, 0), Drive),
        ((3, 3), (0, 1), Intercept),
        ((5, 8), (0, -1), Engage),
        ((3, 7), (0, -1), Flank),
        ((3, 7), (1, 0), Ambush),
        ((2, 5), (-1, 0), Invalid),
        ((2, 5), (0, 0), Idle),
    ];
    for (from, v, want) in cases {
        let p0: &[(i32, i32)] = &[from, (from.0 + v.0, from.1 + v.1)];
        let p1: &[(i32, i32)] = &[(9, 0), (9, 0)];
        let e: &[(i32, i32)] = &[(5, 5), (5, 6)];
        let r = record(&g, &[p0, p1, e]);
        assert_eq!(actions(&g, &r, 0), vec![want], "from {from:?} by {v:?}");
    }
}

#[test]
fn the_evader_shuttling_along_a_wall_and_wandering_in_a_corner() {
    let g = game();
    // Along the bottom wall: right, right, left, left, right: three reversals? two.
    let e: &[(i32, i32)] = &[(4, 0), (5, 0), (6, 0), (5, 0), (4, 0), (5, 0)];
    let far: &[(i32, i32)] = &[(0, 9); 6];
    let far2: &[(i32, i32)] = &[(9, 9); 6];
    let r = record(&g, &[far, far2, e]);
    let spans = pursuit_analysis::behaviours::evader_behaviours(&g, &r, &Default::default());
    assert!(spans.iter().any(|s| s.behaviour == Behaviour::BoundaryShuttling && s.agent == 2), "{spans:?}");
    // Into the corner (0, 0), then moving among three cells for five steps.
    let e: &[(i32, i32)] = &[(1, 1), (0, 1), (0, 0), (1, 0), (0, 0), (0, 1), (0, 0), (1, 0)];
    let far: &[(i32, i32)] = &[(9, 9); 8];
    let far2: &[(i32, i32)] = &[(9, 5); 8];
    let r = record(&g, &[far, far2, e]);
    let spans = pursuit_analysis::behaviours::evader_behaviours(&g, &r, &Default::default());
    assert!(
        spans.iter().any(|s| s.behaviour == Behaviour::ConfinedWandering && (s.start, s.end) == (2, 7)),
        "{spans:?}"
    );
    // An evader crossing the open grid shows neither.
    let e: &[(i32, i32)] = &[(2, 2), (3, 2), (4, 2), (5, 2), (6, 2)];
    let far: &[(i32, i32)] = &[(9, 9); 5];
    let far2: &[(i32, i32)] = &[(0, 9); 5];
    let r = record(&g, &[far, far2, e]);
    assert!(pursuit_analysis::behaviours::evader_behaviours(&g, &r, &Default::default()).is_empty());
}

/// Three planted strategies, built by hand on the paper's grid, each from five rows and five
/// variants (the evader pushing into its wall at none or one of its first steps):
/// - one pursuer runs at an evader on the right wall while the other stands (5 steps);
/// - both run right, the capturer on the evader's row and the other five rows above (8 steps);
/// - the capturer runs right while the other runs left, away from the evader (8 steps).
///
/// With the other pursuer above the evader in some games and below it in others, the labels
/// tell those apart: they are two strategies, not one.
fn planted() -> (Game, Vec<GameRecord>, Vec<usize>) {
    let g = game();
    let line =
        |x0: i32, dx: i32, y: i32, steps: i32| (0..=steps).map(|t| [x0 + dx * t, y, 0]).collect::<Vec<_>>();
    let (records, truth) = plant(&g, |strategy, y| {
        let other_row = y + 5;
        let (capturer, other) = match strategy {
            0 => (line(3, 1, y, 5), line(0, 0, other_row, 5)),
            1 => (line(0, 1, y, 8), line(1, 1, other_row, 8)),
            _ => (line(0, 1, y, 8), line(9, -1, other_row, 8)),
        };
        (capturer, other, [9, y, 0])
    });
    (g, records, truth)
}

/// The games of three planted strategies, 25 each: for every strategy and row `y` in 0..5,
/// `paths(strategy, y)` gives the capturer's path (pursuer_0, who must capture), the other
/// pursuer's of the same length and the evader's cell, where it waits; each in five variants,
/// the evader pushing into its wall at none or one of its first four steps. Returns the games
/// and each one's strategy.
fn plant(
    g: &Game,
    paths: impl Fn(usize, i32) -> (Vec<[i32; 3]>, Vec<[i32; 3]>, [i32; 3]),
) -> (Vec<GameRecord>, Vec<usize>) {
    let (mut records, mut truth) = (Vec::new(), Vec::new());
    for strategy in 0..3 {
        for y in 0..5 {
            for push in [None, Some(0), Some(1), Some(2), Some(3)] {
                let (capturer, other, evader) = paths(strategy, y);
                let evader = vec![evader; capturer.len()];
                let mut r = record3(g, &[&capturer, &other, &evader]);
                assert!(
                    r.outcome.captured && r.outcome.capturer == Some(0),
                    "{strategy} {y}: {:?}",
                    r.outcome
                );
                if let Some(t) = push {
                    r.moves[t * 3 + 2] = Move::Right; // into the wall: the evader stays
                }
                records.push(r);
                truth.push(strategy);
            }
        }
    }
    (records, truth)
}

#[test]
fn the_pipeline_finds_the_planted_strategies() {
    let (g, records, truth) = planted();
    // Within a strategy the pursuers' labels are the same in every game (the variants change
    // only the evader's recorded moves), and they differ between strategies.
    let pursuers = |r: &GameRecord| label_game(&g, r, &LabelConfig::default()).actions;
    for (r, &s) in records.iter().zip(&truth) {
        assert_eq!(pursuers(r), pursuers(&records[25 * s]), "a game of strategy {s}");
    }
    let a = analyze(&g, &records, &Valid::new(AnalysisConfig::default()).unwrap());
    let c = a.clustering.as_ref().expect("90 captured games are clustered");
    eprintln!("elbow {:?}, knee {:?}, K {}", c.sse, c.knee, c.k);
    assert_eq!(c.k, 3, "the elbow's K; SSE {:?}", c.sse);
    let found: Vec<usize> = c.games.iter().map(|&i| truth[i]).collect();
    let ari = pursuit_analysis::cluster::adjusted_rand(&c.labels, &found);
    assert!(ari > 0.99, "the clusters are the planted strategies: ARI {ari}");
}

/// Points drawn around `k` centres in `dims` dimensions, spread `spread`, and their blob.
fn blobs(k: usize, per: usize, dims: usize, spread: f64, seed: u64) -> (ndarray::Array2<f64>, Vec<usize>) {
    // SplitMix64: uniform numbers in [-1, 1) without another dependency.
    let mut state = seed;
    let mut uniform = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / 2f64.powi(63) - 1.0
    };
    let centres: Vec<Vec<f64>> = (0..k).map(|_| (0..dims).map(|_| 10.0 * uniform()).collect()).collect();
    let mut x = ndarray::Array2::zeros((k * per, dims));
    let mut truth = Vec::new();
    for i in 0..k * per {
        for d in 0..dims {
            // A sum of uniforms: near-Gaussian noise.
            let noise: f64 = (0..4).map(|_| uniform()).sum::<f64>() * spread;
            x[[i, d]] = centres[i % k][d] + noise;
        }
        truth.push(i % k);
    }
    (x, truth)
}

#[test]
fn tsne_keeps_known_blobs_apart() {
    // Five blobs in 20 dimensions: in the 2-D embedding a point's 5 nearest neighbours are of
    // its own blob (leave-one-out accuracy above 0.95).
    let (x, truth) = blobs(5, 60, 20, 1.0, 3);
    let y = pursuit_analysis::cluster::tsne(x.view(), 30.0, 1).unwrap();
    let n = truth.len();
    let mut right = 0;
    for i in 0..n {
        let mut d: Vec<(f64, usize)> = (0..n)
            .filter(|&j| j != i)
            .map(|j| ((y[[i, 0]] - y[[j, 0]]).powi(2) + (y[[i, 1]] - y[[j, 1]]).powi(2), j))
            .collect();
        d.sort_by(|a, b| a.0.total_cmp(&b.0));
        let votes = d[..5].iter().filter(|(_, j)| truth[*j] == truth[i]).count();
        right += usize::from(votes >= 3);
    }
    let accuracy = right as f64 / n as f64;
    eprintln!("t-SNE 5-NN accuracy on five blobs: {accuracy:.3}");
    assert!(accuracy > 0.95, "{accuracy}");
}

#[test]
fn the_tables_read_back_what_the_analysis_wrote() {
    use pursuit_analysis::outputs::Headline;
    use pursuit_analysis::tables::{read_clusters, read_lazy, read_strategies};
    let g = game();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 150, 8, &|| {});
    let config = Valid::new(AnalysisConfig { restarts: 3, ..AnalysisConfig::default() }).unwrap();
    let a = analyze(&g, &set, &config);
    let dir = tempfile::tempdir().unwrap();
    let head = write_report(dir.path(), &g, &set, &a, &config, "test").unwrap();
    assert_eq!(Headline::read(dir.path()).unwrap(), head);
    let c = a.clustering.as_ref().unwrap();
    let strategies = read_strategies(dir.path()).unwrap();
    assert_eq!(strategies.len(), c.strategies.len());
    for (read, s) in strategies.iter().zip(&c.strategies) {
        assert_eq!((read.cluster, &read.name, read.paper_name), (s.cluster, &s.name, s.paper_name));
        assert_eq!(read.traits.games, s.traits.games);
        assert!((read.traits.success - s.traits.success).abs() <= 5e-5);
        assert_eq!(read.traits.behaviours.len(), s.traits.behaviours.len());
    }
    let clusters = read_clusters(dir.path()).unwrap();
    assert_eq!(clusters.iter().map(|r| r.game).collect::<Vec<_>>(), c.games);
    assert_eq!(clusters.iter().map(|r| r.cluster).collect::<Vec<_>>(), c.labels);
    assert_eq!(clusters.iter().map(|r| r.gmm).collect::<Vec<_>>(), c.gmm_labels);
    let lazy = read_lazy(dir.path()).unwrap();
    assert_eq!(lazy.len(), 2 * set.len());
    let lazy_games = (0..set.len()).filter(|&g| lazy.iter().any(|r| r.game == g && r.lazy)).count();
    assert_eq!(lazy_games, a.lazy_games);
    // A damaged table is an error naming the file and the line.
    let path = dir.path().join("strategies.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replacen(",false,", ",perhaps,", 1).replacen(",true,", ",perhaps,", 1))
        .unwrap();
    let err = read_strategies(dir.path()).unwrap_err().to_string();
    assert!(err.contains("strategies.csv line 2"), "{err}");
    std::fs::write(dir.path().join("lazy.csv"), "game,pursuer,slack,lazy\n").unwrap();
    let err = read_lazy(dir.path()).unwrap_err().to_string();
    assert!(err.contains("lazy.csv line 1") && err.contains("header"), "{err}");
    std::fs::write(dir.path().join("analysis.json"), "{\"games\": 1}").unwrap();
    assert!(Headline::read(dir.path()).unwrap_err().to_string().contains("analysis.json"));
}

#[test]
fn three_and_four_pursuers_get_every_pair_analysed() {
    use pursuit_analysis::labels::pursuer_pairs;
    use pursuit_analysis::outputs::pair_suffix;
    for n in [3u32, 4] {
        let g = GameConfig { n_pursuers: n, ..GameConfig::default() }.validate().unwrap();
        let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 120, 3, &|| {});
        let config = Valid::new(AnalysisConfig {
            restarts: 2,
            features: pursuit_analysis::features::FeatureSet::Histogram,
            ..AnalysisConfig::default()
        })
        .unwrap();
        let a = analyze(&g, &set, &config);
        let pairs = pursuer_pairs(n as usize);
        assert_eq!(pairs.len(), (n * (n - 1) / 2) as usize);
        assert_eq!(a.coop.iter().map(|p| p.pair).collect::<Vec<_>>(), pairs);
        // Every pair's table: symmetric, and with the steps without a cooperative action it
        // counts every step of every captured game; the greedy pursuers pursue, so no table is
        // all zeros.
        let steps: u64 = set.iter().filter(|r| r.outcome.captured).map(|r| r.steps() as u64).sum();
        for p in &a.coop {
            let upper: u64 =
                (0..6).flat_map(|i| (i..6).map(move |j| (i, j))).map(|(i, j)| p.table[i][j]).sum();
            assert_eq!(upper + p.no_coop_steps, steps, "pair {:?}", p.pair);
            assert!(upper > 0, "pair {:?}: an empty table", p.pair);
            for i in 0..6 {
                for j in 0..6 {
                    assert_eq!(p.table[i][j], p.table[j][i]);
                }
            }
        }
        // The labels agree with the tables: pair p's cooperative action at a step is the name
        // of its two pursuers' actions.
        for l in &a.labels {
            for (t, row) in l.actions.iter().enumerate() {
                for (k, &(x, y)) in pairs.iter().enumerate() {
                    assert_eq!(l.coop[t][k], pursuit_analysis::taxonomy::coop_name(row[x], row[y]));
                }
            }
        }
        let c = a.clustering.as_ref().expect("clustered");
        assert_eq!(
            c.features.ncols(),
            8 * n as usize + 5 + 21 * pairs.len() + 1 + 4,
            "histogram features per pair"
        );
        // Files and figures per pair, linked from analysis.md.
        let dir = tempfile::tempdir().unwrap();
        write_report(dir.path(), &g, &set, &a, &config, "test").unwrap();
        let md = std::fs::read_to_string(dir.path().join("analysis.md")).unwrap();
        for p in &a.coop {
            let suffix = pair_suffix(&g, p.pair);
            assert!(suffix.starts_with("-pursuer_"), "{suffix}");
            for f in [
                format!("coop{suffix}.csv"),
                format!("coop_table{suffix}.csv"),
                format!("coop_pairs{suffix}.csv"),
            ] {
                assert!(dir.path().join(&f).is_file(), "{f} missing");
            }
            let svg = std::fs::read_to_string(dir.path().join(format!("figures/coop_heatmap{suffix}.svg")))
                .unwrap();
            assert!(svg.contains(&format!("{} and {}", g.agent_id(p.pair.0), g.agent_id(p.pair.1))));
            assert!(md.contains(&format!("figures/coop_heatmap{suffix}.png")));
        }
        assert!(!dir.path().join("coop_table.csv").exists(), "no file for a pair that is not one");
    }
}

/// Forty copies of one game: the Gaussian mixture has no two distinct games to fit two
/// components to (linfa's initialisation panicked on them, ending the whole analysis). A side
/// comparison that fails is reported and leaves the paper's result, K-means, K and the
/// strategies, in place (issue 25, item 7: any failure of PCA, the mixture or t-SNE skipped the
/// whole clustering).
#[test]
fn a_failed_side_comparison_keeps_the_clustering() {
    let g = game();
    let r = record(&g, &[&[(0, 0), (1, 0), (2, 0)], &[(9, 9), (8, 9), (7, 9)], &[(4, 0), (3, 0), (3, 0)]]);
    let records = vec![r; 40];
    let config = AnalysisConfig::default();
    let a = analyze(&g, &records, &Valid::new(config.clone()).unwrap());
    assert_eq!(a.clustering_skipped, None);
    let c = a.clustering.as_ref().expect("K-means clusters the games");
    assert!(
        c.mixture_skipped.as_deref().is_some_and(|w| w.contains("distinct games")),
        "{:?}",
        c.mixture_skipped
    );
    assert!(c.gmm_scores.is_none() && c.ari_kmeans_gmm.is_none() && c.gmm_labels.iter().all(Option::is_none));
    assert_eq!(c.strategies.len(), c.k);
    assert!(c.labels.len() == 40 && c.labels.iter().all(|&l| l < c.k));
    let dir = tempfile::tempdir().unwrap();
    let head = write_report(dir.path(), &g, &records, &a, &config, "forty copies").unwrap();
    assert_eq!(head.k, Some(c.k));
    assert_eq!(head.clustering_skipped, None);
    let md = std::fs::read_to_string(dir.path().join("analysis.md")).unwrap();
    assert!(
        md.contains("The mixture was skipped") && md.contains("| Gaussian mixture (PCA 10) | - | - | - |"),
        "{md}"
    );
}

/// A game record from hand-built paths of `(x, y, z)` cells, each move the one between two
/// consecutive cells (a 2-D game's [`record`] lifts its paths to `z = 0`).
fn record3(game: &Game, paths: &[&[[i32; 3]]]) -> GameRecord {
    let steps = paths[0].len() - 1;
    let mut positions = Vec::new();
    let mut moves = Vec::new();
    for t in 0..=steps {
        positions.extend(paths.iter().map(|p| Pos::new3(p[t][0], p[t][1], p[t][2])));
        if t < steps {
            for p in paths {
                let d = [0, 1, 2].map(|i| (p[t + 1][i] - p[t][i]).signum());
                moves.push(Move::SPACE.into_iter().find(|m| m.delta3() == d).unwrap_or(Move::Stay));
            }
        }
    }
    let mut r = GameRecord {
        seed: 0,
        n_agents: paths.len(),
        positions,
        moves,
        outcome: Outcome { steps: steps as u32, captured: false, capturer: None, capture_location: None },
    };
    let last = r.state_at(game, steps);
    r.outcome = Outcome::of(game, &last);
    r
}

/// Three planted strategies in a 10 x 10 x 6 box, built as the 2-D ones are and using the
/// third axis, each from five rows and five variants (the evader pushing into its wall at none
/// or one of its first steps):
/// - the capturer drops from above onto an evader on the right wall while the other stands
///   (5 steps);
/// - both run right, the capturer on the evader's row and layer, the other five layers above
///   it (8 steps);
/// - the capturer runs right while the other climbs, away from the evader (8 steps).
fn planted_3d() -> (Game, Vec<GameRecord>, Vec<usize>) {
    let g = GameConfig { depth: 6, ..GameConfig::default() }.validate().unwrap();
    let path = |from: [i32; 3], step: [i32; 3], steps: i32| {
        (0..=steps).map(|t| [0, 1, 2].map(|i| from[i] + step[i] * t)).collect::<Vec<_>>()
    };
    let (records, truth) = plant(&g, |strategy, y| {
        let (steps, capturer, other) = match strategy {
            0 => (5, path([9, y, 5], [0, 0, -1], 5), path([0, y + 5, 0], [0; 3], 5)),
            1 => (8, path([0, y, 0], [1, 0, 0], 8), path([1, y, 5], [1, 0, 0], 8)),
            _ => (8, path([0, y, 0], [1, 0, 0], 8), path([5, y + 5, 0], [0, 0, 1], 5)),
        };
        // The climber stops at the ceiling (z = 5) after five steps.
        let other = (0..=steps as usize).map(|t| other[t.min(other.len() - 1)]).collect();
        (capturer, other, [9, y, 0])
    });
    (g, records, truth)
}

#[test]
fn the_pipeline_finds_the_planted_strategies_in_3d() {
    let (g, records, truth) = planted_3d();
    let pursuers = |r: &GameRecord| label_game(&g, r, &LabelConfig::default()).actions;
    for (r, &s) in records.iter().zip(&truth) {
        assert_eq!(pursuers(r), pursuers(&records[25 * s]), "a game of strategy {s}");
    }
    // The three strategies' pursuers act differently, the third axis included.
    assert!(
        pursuers(&records[0]) != pursuers(&records[25]) && pursuers(&records[25]) != pursuers(&records[50])
    );
    let a = analyze(&g, &records, &Valid::new(AnalysisConfig::default()).unwrap());
    let c = a.clustering.as_ref().expect("75 captured games are clustered");
    eprintln!("elbow {:?}, knee {:?}, K {}", c.sse, c.knee, c.k);
    assert_eq!(c.k, 3, "the elbow's K; SSE {:?}", c.sse);
    let found: Vec<usize> = c.games.iter().map(|&i| truth[i]).collect();
    let ari = pursuit_analysis::cluster::adjusted_rand(&c.labels, &found);
    assert!(ari > 0.99, "the clusters are the planted strategies: ARI {ari}");
    // Every strategy's traits are the cube's: the evader waits on the floor at the right wall,
    // on an edge of the box (in a corner on row 0), so four fifths of the captures are on an
    // edge and a fifth in a corner, none on a face.
    for s in &c.strategies {
        assert_eq!((s.traits.edge, s.traits.face), (Some(0.8), Some(0.0)), "{}: 3-D traits", s.name);
        assert!((s.traits.corner - 0.2).abs() < 1e-12, "{}", s.name);
    }
}
