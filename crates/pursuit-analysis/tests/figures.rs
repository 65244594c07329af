//! Figures checked for what they show: the elements of their SVG (paths through the recorded
//! cells, one mark per point, the knee where the elbow bends) and the size of their PNG.

use plotters::style::RGBColor;
use pursuit_analysis::analysis::{AnalysisConfig, analyze};
use pursuit_analysis::render::{SIZE, agent_colour, render_game};
use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::{GameConfig, Pos, play, simulate};

/// The attributes of every `<tag ...>` element of `svg` that has `attr="value"`.
fn elements<'a>(svg: &'a str, tag: &str, attr: &str, value: &str) -> Vec<Vec<(&'a str, &'a str)>> {
    let want = format!("{attr}=\"{value}\"");
    svg.split(&format!("<{tag} "))
        .skip(1)
        .map(|e| e.split('>').next().unwrap())
        .filter(|e| e.contains(&want))
        .map(|e| {
            e.split("\" ")
                .filter_map(|kv| kv.split_once("=\""))
                .map(|(k, v)| (k.trim(), v.trim_end_matches(['"', '/'])))
                .collect()
        })
        .collect()
}

fn get(e: &[(&str, &str)], key: &str) -> f64 {
    e.iter().find(|(k, _)| *k == key).and_then(|(_, v)| v.parse().ok()).unwrap()
}

#[test]
fn draws_every_agent_where_its_record_puts_it() {
    let game =
        GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap();
    let record = play(&game, &mut GreedyPursuers, &mut GreedyEvader, 3);
    assert!(record.outcome.captured && record.steps() > 3);
    let dir = tempfile::tempdir().unwrap();
    let (png, svg) = (dir.path().join("g.png"), dir.path().join("g.svg"));
    render_game(&game, &record, "game 0", &png, &svg).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // The PNG's header gives its size (width and height at bytes 16..24).
    let dim = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((dim(16), dim(20)), SIZE);
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in ["pursuer_0", "pursuer_1", "evader", "start", "end", "obstacle", "game 0"] {
        assert!(text.contains(label), "legend lacks {label}");
    }
    // Each agent's path is a polyline of its colour through every recorded cell (offset by
    // its small shift), its start a disc on the first cell and its end a square on the last,
    // all under one map from cells to pixels.
    let n = game.n_agents();
    let mut points: Vec<Drawn> = Vec::new();
    let mut marks = Vec::new();
    for agent in 0..n {
        let RGBColor(r, g, b) = agent_colour(&game, agent);
        let colour = format!("#{r:02X}{g:02X}{b:02X}");
        let lines = elements(&text, "polyline", "stroke", &colour);
        let path = lines.iter().find(|l| get(l, "stroke-width") == 3.0).expect("the path");
        let pixels: Vec<(f64, f64)> = path
            .iter()
            .find(|(k, _)| *k == "points")
            .unwrap()
            .1
            .split_whitespace()
            .map(|xy| {
                let (x, y) = xy.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        assert_eq!(pixels.len(), record.steps() + 1, "agent {agent}: a vertex per step");
        let off = (agent as f64 - (n as f64 - 1.0) / 2.0) * 0.08;
        for (p, px) in record.path(agent).zip(&pixels) {
            points.push((f64::from(p.x) + off, f64::from(p.y) + off, px.0, px.1));
        }
        let start = elements(&text, "circle", "fill", &colour);
        assert_eq!(start.len(), 1, "agent {agent}: one start disc");
        let end = elements(&text, "rect", "stroke", &colour);
        let end = end.iter().find(|e| get(e, "width") < 30.0).expect("the end square");
        let end_centre = (get(end, "x") + get(end, "width") / 2.0, get(end, "y") + get(end, "height") / 2.0);
        marks.push((
            (get(&start[0], "cx"), get(&start[0], "cy")),
            pixels[0],
            end_centre,
            pixels[pixels.len() - 1],
        ));
    }
    // The map from the two extreme cells, then every vertex checked against it.
    let fit = |c: fn(&Drawn) -> (f64, f64)| {
        let lo = points.iter().map(c).min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        let hi = points.iter().map(c).max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        let scale = (hi.1 - lo.1) / (hi.0 - lo.0);
        (scale, lo.1 - scale * lo.0)
    };
    let (sx, ax) = fit(|p| (p.0, p.2));
    let (sy, ay) = fit(|p| (p.1, p.3));
    assert!(sx > 20.0 && sy < -20.0, "x to the right, y up: {sx} {sy}");
    // Nearly square cells (the caption takes some of the height).
    assert!((sx + sy).abs() < 0.1 * sx, "cells of {sx} x {sy} pixels");
    for &(x, y, px, py) in &points {
        assert!(
            (ax + sx * x - px).abs() <= 1.5 && (ay + sy * y - py).abs() <= 1.5,
            "cell ({x}, {y}) drawn at ({px}, {py})"
        );
    }
    for (agent, (disc, first, square, last)) in marks.iter().enumerate() {
        assert!(
            (disc.0 - first.0).abs() <= 1.0 && (disc.1 - first.1).abs() <= 1.0,
            "agent {agent}: start {disc:?} {first:?}"
        );
        assert!(
            (square.0 - last.0).abs() <= 1.5 && (square.1 - last.1).abs() <= 1.5,
            "agent {agent}: end {square:?} {last:?}"
        );
    }
    // The capture ring on the evader's last cell (no shift for the ring).
    let ring = elements(&text, "circle", "r", "18");
    assert_eq!(ring.len(), 1, "one capture ring");
    let e = record.positions_at(record.steps())[game.evader()];
    let (cx, cy) = (ax + sx * f64::from(e.x), ay + sy * f64::from(e.y));
    assert!((get(&ring[0], "cx") - cx).abs() <= 1.5 && (get(&ring[0], "cy") - cy).abs() <= 1.5, "the ring");
    // One grey cell per obstacle cell, and the legend's swatch.
    let blocked =
        (0..10).flat_map(|y| (0..10).map(move |x| Pos::new(x, y))).filter(|&p| !game.is_free(p)).count();
    assert_eq!(elements(&text, "rect", "fill", "#A0A0A0").len(), blocked + 1);
    assert!(blocked > 0);
}

/// A vertex of a drawn path: (cell x + shift, cell y + shift, pixel x, pixel y).
type Drawn = (f64, f64, f64, f64);

/// The width and height in a PNG's header.
fn png_size(file: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(file).unwrap();
    assert_eq!(&bytes[1..4], b"PNG", "{}", file.display());
    let dim = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (dim(16), dim(20))
}

#[test]
fn the_analysis_figures_show_its_numbers() {
    let g =
        GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 150, 8, &|| {});
    let config = AnalysisConfig { restarts: 3, ..AnalysisConfig::default() };
    let a = analyze(&g, &set, &config);
    let c = a.clustering.as_ref().expect("clustered");
    let dir = tempfile::tempdir().unwrap();
    pursuit_analysis::report::write_report(dir.path(), &g, &set, &a, &config, "test").unwrap();
    let figs = dir.path().join("figures");
    let svg = |name: &str| std::fs::read_to_string(figs.join(format!("{name}.svg"))).unwrap();
    for (name, size) in [("coop_heatmap", (860, 800)), ("elbow", (760, 560)), ("tsne", (820, 720))] {
        assert_eq!(png_size(&figs.join(format!("{name}.png"))), size, "{name}.png");
        let text = svg(name);
        assert!(text.contains(&format!("width=\"{}\" height=\"{}\"", size.0, size.1)), "{name}.svg size");
    }

    // The elbow: a disc per K, higher for a larger SSE, and the knee's ring on the chosen K.
    let text = svg("elbow");
    let RGBColor(r, gr, b) = pursuit_analysis::figures::cluster_colour(0);
    let discs = elements(&text, "circle", "fill", &format!("#{r:02X}{gr:02X}{b:02X}"));
    let discs: Vec<(f64, f64)> =
        discs.iter().filter(|d| get(d, "r") == 4.0).map(|d| (get(d, "cx"), get(d, "cy"))).collect();
    assert_eq!(discs.len(), c.ks.len(), "a disc per K");
    for i in 0..discs.len() {
        assert!(i == 0 || discs[i].0 > discs[i - 1].0, "K from left to right");
        for j in 0..discs.len() {
            if c.sse[i] > c.sse[j] * 1.01 {
                assert!(discs[i].1 < discs[j].1, "SSE {} drawn below SSE {}", c.sse[i], c.sse[j]);
            }
        }
    }
    let ring = elements(&text, "circle", "r", "10");
    let knee = c.knee.expect("a knee");
    let at = c.ks.iter().position(|&k| k == knee).unwrap();
    assert_eq!(ring.len(), 1);
    assert!(
        (get(&ring[0], "cx") - discs[at].0).abs() < 1.0 && (get(&ring[0], "cy") - discs[at].1).abs() < 1.0
    );

    // t-SNE: a disc per embedded inlier, in its cluster's colour.
    let text = svg("tsne");
    for k in 0..c.k {
        let RGBColor(r, gr, b) = pursuit_analysis::figures::cluster_colour(k);
        let drawn = elements(&text, "circle", "fill", &format!("#{r:02X}{gr:02X}{b:02X}"))
            .iter()
            .filter(|d| get(d, "r") == 3.0)
            .count();
        let want = (0..c.games.len())
            .filter(|&i| c.labels[i] == k && !c.outliers[i] && c.tsne[[i, 0]].is_finite())
            .count();
        assert_eq!(drawn, want, "cluster {k}");
    }

    // The cooperative heatmap: every cell's count and share, as text.
    let text = svg("coop_heatmap");
    let total: u64 = (0..6).flat_map(|i| (i..6).map(move |j| (i, j))).map(|(i, j)| a.coop_table[i][j]).sum();
    for i in 0..6 {
        for j in 0..6 {
            let n = a.coop_table[i][j];
            let cell = format!("{n} ({:.1}%)", 100.0 * n as f64 / total as f64);
            assert!(text.contains(&format!(">\n{cell}\n</text>")), "no cell '{cell}'");
        }
    }
}
