//! One game's rendering checked for what it shows: every agent's path through its recorded
//! cells under one map from cells to pixels, its marks, the capture ring and the obstacles.

use plotters::style::RGBColor;
use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::{GameConfig, Pos, play};
use pursuit_plot::colours::agent_colour;
use pursuit_plot::inspect::{elements, number as get, png_size};
use pursuit_plot::render::{SIZE, render_game};

/// A vertex of a drawn path: (cell x + shift, cell y + shift, pixel x, pixel y).
type Drawn = (f64, f64, f64, f64);

#[test]
fn draws_every_agent_where_its_record_puts_it() {
    let game =
        GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap();
    let record = play(&game, &mut GreedyPursuers, &mut GreedyEvader, 3);
    assert!(record.outcome.captured && record.steps() > 3);
    let dir = tempfile::tempdir().unwrap();
    let (png, svg) = (dir.path().join("g.png"), dir.path().join("g.svg"));
    render_game(&game, &record, "game 0", &png, &svg).unwrap();
    assert_eq!(png_size(&png), SIZE);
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
