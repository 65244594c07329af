//! Naming clusters as strategies from measured traits, and the Table 4 equivalent.
//!
//! Each cluster's traits are measured over its games: capture location shares, the share of
//! games in which the pursuers started on the same side of the evader's heading, the share of
//! games showing each behaviour, the lazy rate. The paper's four strategies are matched where
//! the traits fit, each by a score in `[0, 1]`:
//!
//! | strategy (paper) | score |
//! |---|---|
//! | serpentine corner encirclement | corner share x mean(serpentine share, lazy rate) |
//! | stepwise corner approach | corner share x ladder-like share |
//! | same-side edge confinement | same-side share x (boundary + corner share) x (1 - lazy rate) |
//! | pincer flank attack | opposite-side share x boundary share x (1 - corner share) |
//!
//! Names are given greedily, best score first, one cluster per name, when the score is at least
//! `min_score`; other clusters get a descriptive name from their dominant traits, e.g.
//! "boundary capture, opposite-side start, parallel approach".
//!
//! In 3-D (SPEC section 10) a capture is in a corner (blocked along all three axes), on an edge
//! (two), on a face (one) or in the interior. The scores read `corner` as the corner share and
//! `boundary` as the partly blocked rest, edge and face together (in 2-D too `boundary` is the
//! share blocked along some axis but not all), and a descriptive name takes the dominant of
//! the four, e.g. "face capture, same-side start". The same and opposite sides are those of the
//! pursuers' lateral offsets from the evader's heading.

use crate::behaviours::Behaviour;
use pursuit_env::{CaptureLocation, Game, GameRecord, Pos};
use serde::Serialize;

/// Measured traits of one cluster (the Table 4 row).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Traits {
    /// Games in the cluster.
    pub games: usize,
    /// Share captured.
    pub success: f64,
    /// Share of captures in a corner.
    pub corner: f64,
    /// 3-D: share of captures on an edge (blocked along two axes); absent in 2-D.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edge: Option<f64>,
    /// 3-D: share of captures on a face (blocked along one axis); absent in 2-D.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub face: Option<f64>,
    /// Share of captures blocked along some axis but not all: at a boundary in 2-D, on an edge
    /// or a face in 3-D.
    pub boundary: f64,
    /// Share of captures in the interior.
    pub interior: f64,
    /// Share of games with a lazy pursuer.
    pub lazy: f64,
    /// Share of games whose pursuers started on the same side of the evader's heading.
    pub same_side: f64,
    /// Share of games showing each behaviour, in [`Behaviour::ALL`] order.
    pub behaviours: Vec<f64>,
    /// Mean rounds to capture over captured games.
    pub mean_steps: f64,
    /// The most common start layout of the pursuers relative to the evader.
    pub typical_start: String,
}

/// A named strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Strategy {
    /// Cluster index.
    pub cluster: usize,
    /// Name.
    pub name: String,
    /// Whether the name is one of the paper's four.
    pub paper_name: bool,
    /// The traits behind it.
    pub traits: Traits,
}

/// The paper's four strategy names.
pub const PAPER_STRATEGIES: [&str; 4] = [
    "serpentine corner encirclement",
    "stepwise corner approach",
    "same-side edge confinement",
    "pincer flank attack",
];

/// The lateral offset of `p` from the evader on `e` heading along `heading` (SPEC section 10):
/// `u_perp = -d - (-d.h) h` with `d = p - e` and `h` the heading's unit axis vector. Two
/// pursuers are on the same side of the heading when their offsets' dot product is positive
/// (in 2-D: on the same side of the line), on opposite sides when it is negative.
fn lateral(p: Pos, e: Pos, heading: [i32; 3]) -> [i64; 3] {
    let h = heading.map(|c| i64::from(c.signum()));
    let d = [p.x - e.x, p.y - e.y, p.z - e.z].map(i64::from);
    let along = d[0] * h[0] + d[1] * h[1] + d[2] * h[2];
    [0, 1, 2].map(|a| -(d[a] - along * h[a]))
}

/// Which of the evader's quadrants (3-D: octants) `a` is in: a bit per axis, set where `a` is
/// at or beyond the evader.
fn orthant(a: Pos, e: Pos, dims: usize) -> u8 {
    let (p, q) = (a.coords(), e.coords());
    (0..dims).fold(0, |m, i| m | u8::from(p[i] >= q[i]) << i)
}

/// The relation of two pursuers' quadrants around the evader at the start: `same quadrant`,
/// `adjacent quadrants` or `opposite quadrants`; in 3-D of their octants: `same octant`,
/// `adjacent octants` (across a face), `octants across an edge` or `opposite octants`.
fn layout(p: Pos, q: Pos, e: Pos, dims: usize) -> &'static str {
    let apart = (orthant(p, e, dims) ^ orthant(q, e, dims)).count_ones();
    match (dims, apart) {
        (3, 0) => "same octant",
        (3, 1) => "adjacent octants",
        (3, 2) => "octants across an edge",
        (3, _) => "opposite octants",
        (_, 0) => "same quadrant",
        (_, 1) => "adjacent quadrants",
        _ => "opposite quadrants",
    }
}

/// The start layout of three or more pursuers: how many of the evader's quadrants (3-D:
/// octants) they are in.
fn quadrants(pursuers: &[Pos], e: Pos, dims: usize) -> &'static str {
    let used = pursuers.iter().fold(0u8, |m, &p| m | 1 << orthant(p, e, dims)).count_ones() as usize;
    const QUADRANTS: [&str; 4] = ["same quadrant", "two quadrants", "three quadrants", "four quadrants"];
    const OCTANTS: [&str; 8] = [
        "same octant",
        "two octants",
        "three octants",
        "four octants",
        "five octants",
        "six octants",
        "seven octants",
        "eight octants",
    ];
    if dims == 3 { OCTANTS[used - 1] } else { QUADRANTS[used - 1] }
}

/// Per-game facts the traits are computed from.
#[derive(Clone, Debug)]
pub struct GameFacts {
    /// Capture location, if captured.
    pub location: Option<CaptureLocation>,
    /// Rounds played.
    pub steps: usize,
    /// Some pursuer was lazy.
    pub lazy: bool,
    /// The pursuers started on the same side of the evader's first heading (none strictly on
    /// the other side of another).
    pub same_side: bool,
    /// Start layout.
    pub layout: &'static str,
    /// Which behaviours the game shows.
    pub behaviours: Vec<bool>,
}

impl GameFacts {
    /// The facts of one game.
    pub fn of(
        game: &Game,
        record: &GameRecord,
        heading: [i32; 3],
        lazy: bool,
        behaviours: Vec<bool>,
    ) -> Self {
        let start = record.positions_at(0);
        let e = start[game.evader()];
        let pursuers = &start[..game.n_pursuers()];
        // On the same side: no two pursuers strictly on opposite sides of the heading (a
        // negative dot product of their lateral offsets; one on the line opposes nobody).
        let offsets: Vec<[i64; 3]> = pursuers.iter().map(|&p| lateral(p, e, heading)).collect();
        let dot = |a: &[i64; 3], b: &[i64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let same_side = offsets.iter().enumerate().all(|(i, a)| offsets[..i].iter().all(|b| dot(a, b) >= 0));
        let layout = match pursuers {
            [_] => "single pursuer",
            [p, q] => layout(*p, *q, e, game.dims()),
            more => quadrants(more, e, game.dims()),
        };
        Self {
            location: record.outcome.capture_location,
            steps: record.steps(),
            lazy,
            same_side,
            layout,
            behaviours,
        }
    }
}

/// The traits of a set of games of a game in `dims` (2 or 3) dimensions.
pub fn traits(facts: &[&GameFacts], dims: usize) -> Traits {
    let n = facts.len().max(1) as f64;
    let caught: Vec<&&GameFacts> = facts.iter().filter(|f| f.location.is_some()).collect();
    let c = caught.len().max(1) as f64;
    let share = |loc: CaptureLocation| caught.iter().filter(|f| f.location == Some(loc)).count() as f64 / c;
    let mut layouts: Vec<(&str, usize)> = Vec::new();
    for f in facts {
        match layouts.iter_mut().find(|(l, _)| *l == f.layout) {
            Some((_, k)) => *k += 1,
            None => layouts.push((f.layout, 1)),
        }
    }
    layouts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    let (edge, face) =
        (dims == 3).then(|| (share(CaptureLocation::Edge), share(CaptureLocation::Face))).unzip();
    Traits {
        games: facts.len(),
        success: caught.len() as f64 / n,
        corner: share(CaptureLocation::Corner),
        edge,
        face,
        boundary: match (edge, face) {
            (Some(e), Some(f)) => e + f,
            _ => share(CaptureLocation::Boundary),
        },
        interior: share(CaptureLocation::Interior),
        lazy: facts.iter().filter(|f| f.lazy).count() as f64 / n,
        same_side: facts.iter().filter(|f| f.same_side).count() as f64 / n,
        behaviours: (0..Behaviour::ALL.len())
            .map(|b| facts.iter().filter(|f| f.behaviours[b]).count() as f64 / n)
            .collect(),
        mean_steps: caught.iter().map(|f| f.steps as f64).sum::<f64>() / c,
        typical_start: layouts.first().map_or("-".to_owned(), |l| l.0.to_owned()),
    }
}

fn behaviour_share(t: &Traits, b: Behaviour) -> f64 {
    t.behaviours[Behaviour::ALL.iter().position(|&x| x == b).expect("listed")]
}

/// The scores of the paper's four strategies for a cluster with traits `t`.
pub fn paper_scores(t: &Traits) -> [f64; 4] {
    [
        t.corner * (behaviour_share(t, Behaviour::Serpentine) + t.lazy) / 2.0,
        t.corner * behaviour_share(t, Behaviour::LadderLike),
        t.same_side * (t.boundary + t.corner) * (1.0 - t.lazy),
        (1.0 - t.same_side) * t.boundary * (1.0 - t.corner),
    ]
}

fn descriptive(t: &Traits) -> String {
    let classes = match (t.edge, t.face) {
        (Some(e), Some(f)) => vec![(t.corner, "corner"), (e, "edge"), (f, "face"), (t.interior, "interior")],
        _ => vec![(t.corner, "corner"), (t.boundary, "boundary"), (t.interior, "interior")],
    };
    let loc = classes.into_iter().max_by(|a, b| a.0.total_cmp(&b.0)).map_or("no", |x| x.1);
    let sides = if t.same_side >= 0.5 { "same-side" } else { "opposite-side" };
    // The most common pursuit behaviour (the first on ties), if any game shows one.
    let mut best: Option<(f64, Behaviour)> = None;
    for b in [
        Behaviour::Serpentine,
        Behaviour::ParallelApproach,
        Behaviour::VerticalApproach,
        Behaviour::LadderLike,
    ] {
        let share = behaviour_share(t, b);
        if share > 0.0 && best.is_none_or(|(s, _)| share > s) {
            best = Some((share, b));
        }
    }
    match best {
        Some((_, b)) => format!("{loc} capture, {sides} start, {}", b.name()),
        None => format!("{loc} capture, {sides} start"),
    }
}

/// Names every cluster (`traits[c]` for cluster `c`).
pub fn name_clusters(traits: Vec<Traits>, min_score: f64) -> Vec<Strategy> {
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for (c, t) in traits.iter().enumerate() {
        for (s, score) in paper_scores(t).into_iter().enumerate() {
            candidates.push((score, c, s));
        }
    }
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut names: Vec<Option<usize>> = vec![None; traits.len()];
    let mut taken = [false; 4];
    for (score, c, s) in candidates {
        if score >= min_score && names[c].is_none() && !taken[s] {
            names[c] = Some(s);
            taken[s] = true;
        }
    }
    let mut out: Vec<Strategy> = traits
        .into_iter()
        .enumerate()
        .map(|(cluster, t)| match names[cluster] {
            Some(s) => {
                Strategy { cluster, name: PAPER_STRATEGIES[s].to_owned(), paper_name: true, traits: t }
            }
            None => Strategy { cluster, name: descriptive(&t), paper_name: false, traits: t },
        })
        .collect();
    // Two clusters can share a descriptive name: number the repeats so each name is unique.
    for i in 1..out.len() {
        let base = out[i].name.clone();
        let repeats =
            out[..i].iter().filter(|s| s.name == base || s.name.starts_with(&format!("{base} ("))).count();
        if repeats > 0 {
            out[i].name = format!("{base} ({})", repeats + 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(corner: f64, boundary: f64, same_side: f64, lazy: f64, serp: f64, ladder: f64) -> Traits {
        let mut behaviours = vec![0.0; Behaviour::ALL.len()];
        behaviours[0] = serp;
        behaviours[3] = ladder;
        Traits {
            games: 10,
            success: 1.0,
            corner,
            edge: None,
            face: None,
            boundary,
            interior: 1.0 - corner - boundary,
            lazy,
            same_side,
            behaviours,
            mean_steps: 10.0,
            typical_start: "adjacent quadrants".into(),
        }
    }

    #[test]
    fn clusters_with_the_papers_traits_get_the_papers_names() {
        let named = name_clusters(
            vec![
                t(0.8, 0.2, 0.5, 0.6, 0.7, 0.1), // corners, serpentine, lazy
                t(0.7, 0.3, 0.5, 0.1, 0.1, 0.8), // corners, ladders
                t(0.3, 0.7, 0.9, 0.0, 0.1, 0.1), // same side, edges
                t(0.0, 1.0, 0.1, 0.1, 0.1, 0.1), // opposite sides, boundary only
            ],
            0.1,
        );
        let names: Vec<&str> = named.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, PAPER_STRATEGIES.to_vec());
        assert!(named.iter().all(|s| s.paper_name));
    }

    #[test]
    fn a_cluster_that_fits_none_gets_a_descriptive_name() {
        let named =
            name_clusters(vec![t(0.0, 0.0, 0.9, 0.9, 0.0, 0.0), t(0.0, 0.1, 0.2, 0.0, 0.05, 0.0)], 0.1);
        assert!(!named[0].paper_name);
        assert_eq!(named[0].name, "interior capture, same-side start");
        assert_eq!(named[1].name, "interior capture, opposite-side start, serpentine movement");
        let twins =
            name_clusters(vec![t(0.0, 0.0, 0.9, 0.9, 0.0, 0.0), t(0.0, 0.0, 0.9, 0.9, 0.0, 0.0)], 0.1);
        assert_eq!(twins[0].name, "interior capture, same-side start");
        assert_eq!(twins[1].name, "interior capture, same-side start (2)");
    }

    #[test]
    fn layouts_and_sides() {
        let e = Pos::new(5, 5);
        assert_eq!(layout(Pos::new(1, 1), Pos::new(2, 2), e, 2), "same quadrant");
        assert_eq!(layout(Pos::new(1, 1), Pos::new(8, 2), e, 2), "adjacent quadrants");
        assert_eq!(layout(Pos::new(1, 1), Pos::new(8, 8), e, 2), "opposite quadrants");
        assert_eq!(quadrants(&[Pos::new(1, 1), Pos::new(8, 2), Pos::new(2, 2)], e, 2), "two quadrants");
        // In 3-D, octants: across a face, an edge, or opposite.
        let c = Pos::new3(5, 5, 5);
        assert_eq!(layout(Pos::new3(1, 1, 1), Pos::new3(2, 2, 2), c, 3), "same octant");
        assert_eq!(layout(Pos::new3(1, 1, 1), Pos::new3(2, 2, 8), c, 3), "adjacent octants");
        assert_eq!(layout(Pos::new3(1, 1, 1), Pos::new3(8, 2, 8), c, 3), "octants across an edge");
        assert_eq!(layout(Pos::new3(1, 1, 1), Pos::new3(8, 8, 8), c, 3), "opposite octants");
        let three = [Pos::new3(1, 1, 1), Pos::new3(1, 1, 8), Pos::new3(8, 8, 8)];
        assert_eq!(quadrants(&three, c, 3), "three octants");
        // Heading +y: the lateral offset is the x gap, pointing back at the evader.
        assert_eq!(lateral(Pos::new(2, 7), e, [0, 1, 0]), [3, 0, 0]);
        assert_eq!(lateral(Pos::new(8, 1), e, [0, 1, 0]), [-3, 0, 0]);
        // Heading +z in 3-D: the offset lies in the x-y plane.
        let e3 = Pos::new3(5, 5, 5);
        assert_eq!(lateral(Pos::new3(2, 7, 9), e3, [0, 0, 1]), [3, -2, 0]);
    }

    #[test]
    fn same_side_is_the_sign_of_the_lateral_offsets_dot_product_in_2d_and_3d() {
        let facts = |game: &Game, start: Vec<Pos>, heading| {
            let record = GameRecord {
                seed: 0,
                n_agents: start.len(),
                positions: start,
                moves: Vec::new(),
                outcome: pursuit_env::Outcome {
                    steps: 0,
                    captured: false,
                    capturer: None,
                    capture_location: None,
                },
            };
            GameFacts::of(game, &record, heading, false, Vec::new()).same_side
        };
        let flat = pursuit_env::GameConfig::default().validate().unwrap();
        let e = Pos::new(5, 5);
        assert!(facts(&flat, vec![Pos::new(1, 1), Pos::new(2, 8), e], [0, 1, 0]), "both left of +y");
        assert!(!facts(&flat, vec![Pos::new(1, 1), Pos::new(8, 8), e], [0, 1, 0]), "left and right");
        assert!(
            facts(&flat, vec![Pos::new(5, 1), Pos::new(8, 8), e], [0, 1, 0]),
            "one on the line opposes nobody"
        );
        let cube = pursuit_env::GameConfig { depth: 10, ..Default::default() }.validate().unwrap();
        let e = Pos::new3(5, 5, 5);
        // Heading +z: offsets (4, 0, 0) and (0, -3, 0) are perpendicular (dot 0): not opposite.
        assert!(facts(&cube, vec![Pos::new3(1, 5, 0), Pos::new3(5, 8, 9), e], [0, 0, 1]));
        // Offsets (4, 1, 0) and (-3, 2, 0): dot -10, opposite sides.
        assert!(!facts(&cube, vec![Pos::new3(1, 4, 0), Pos::new3(8, 3, 2), e], [0, 0, 1]));
        // Heading +x: both below the evader in y and above it in z, whatever their x: same
        // side; one of them above it in y instead, opposite (offsets (0, 4, -3), (0, -4, -2)).
        assert!(facts(&cube, vec![Pos::new3(0, 1, 8), Pos::new3(9, 1, 7), e], [1, 0, 0]));
        assert!(!facts(&cube, vec![Pos::new3(0, 1, 8), Pos::new3(9, 9, 7), e], [1, 0, 0]));
    }
}
