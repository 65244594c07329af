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
    let mut vertices: Vec<Drawn> = Vec::new();
    let mut marks = Vec::new();
    for agent in 0..n {
        let RGBColor(r, g, b) = agent_colour(&game, agent);
        let colour = format!("#{r:02X}{g:02X}{b:02X}");
        let lines = elements(&text, "polyline", "stroke", &colour);
        let path = lines.iter().find(|l| get(l, "stroke-width") == 3.0).expect("the path");
        let pixels = points(path);
        assert_eq!(pixels.len(), record.steps() + 1, "agent {agent}: a vertex per step");
        let off = (agent as f64 - (n as f64 - 1.0) / 2.0) * 0.08;
        for (p, px) in record.path(agent).zip(&pixels) {
            vertices.push((f64::from(p.x) + off, f64::from(p.y) + off, px.0, px.1));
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
        let lo = vertices.iter().map(c).min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        let hi = vertices.iter().map(c).max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        let scale = (hi.1 - lo.1) / (hi.0 - lo.0);
        (scale, lo.1 - scale * lo.0)
    };
    let (sx, ax) = fit(|p| (p.0, p.2));
    let (sy, ay) = fit(|p| (p.1, p.3));
    assert!(sx > 20.0 && sy < -20.0, "x to the right, y up: {sx} {sy}");
    // Nearly square cells (the caption takes some of the height).
    assert!((sx + sy).abs() < 0.1 * sx, "cells of {sx} x {sy} pixels");
    for &(x, y, px, py) in &vertices {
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

/// The points of a polyline element, in pixels.
fn points(line: &[(&str, &str)]) -> Vec<(f64, f64)> {
    line.iter()
        .find(|(k, _)| *k == "points")
        .unwrap()
        .1
        .split_whitespace()
        .map(|xy| {
            let (x, y) = xy.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

#[test]
fn draws_a_3d_game_in_perspective_and_in_its_three_projections() {
    use pursuit_env::Rect;
    use pursuit_plot::render::{Plane, SIZE_3D, coord};
    use pursuit_plot::render3d::camera;
    let game = GameConfig {
        depth: 6,
        width: 6,
        height: 6,
        obstacles: vec![Rect { x: 0, y: 3, z: 0, width: 2, height: 2, depth: 4 }],
        ..GameConfig::default()
    }
    .validate()
    .unwrap();
    let record = (0..50)
        .map(|seed| play(&game, &mut GreedyPursuers, &mut GreedyEvader, seed))
        .find(|r| r.outcome.captured && r.steps() > 3 && r.positions.iter().any(|p| p.z > 0))
        .expect("a captured game of a few steps off the floor");
    let dir = tempfile::tempdir().unwrap();
    let (png, svg) = (dir.path().join("g.png"), dir.path().join("g.svg"));
    render_game(&game, &record, "game 3", &png, &svg).unwrap();
    assert_eq!(png_size(&png), SIZE_3D);
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in ["pursuer_0", "evader", "start", "end", "obstacle", "drop to floor", "game 3"] {
        assert!(text.contains(label), "legend lacks {label}");
    }
    for plane in Plane::ALL {
        assert!(text.contains(plane.caption()), "no panel {}", plane.caption());
    }
    let cam = camera(&game, &record, SIZE_3D);
    let n = game.n_agents();
    for agent in 0..n {
        let RGBColor(r, g, b) = agent_colour(&game, agent);
        let colour = format!("#{r:02X}{g:02X}{b:02X}");
        let lines = elements(&text, "polyline", "stroke", &colour);
        let off = (agent as f64 - (n as f64 - 1.0) / 2.0) * 0.08;
        let cell = |p: Pos| [f64::from(p.x) + off, f64::from(p.y) + off, f64::from(p.z)];
        // The perspective path: every recorded cell where the camera sees it (the legend's
        // line is in the left column).
        let wide: Vec<_> =
            lines.iter().filter(|l| get(l, "stroke-width") == 3.0 && points(l)[0].0 > 100.0).collect();
        assert_eq!(wide.len(), 1, "agent {agent}: one path in perspective");
        let drawn = points(wide[0]);
        assert_eq!(drawn.len(), record.steps() + 1, "agent {agent}: a vertex per step");
        for (p, px) in record.path(agent).zip(&drawn) {
            let s = cam.see(cell(p));
            assert!((s.x - px.0).abs() <= 1.0 && (s.y - px.1).abs() <= 1.0, "agent {agent}: {p:?} at {px:?}");
        }
        // Its start disc, sized by its distance from the eye.
        let start = cam.see(cell(record.path(agent).next().unwrap()));
        let discs = elements(&text, "circle", "fill", &colour);
        let disc = discs
            .iter()
            .find(|d| (get(d, "cx") - start.x).abs() <= 1.0 && (get(d, "cy") - start.y).abs() <= 1.0)
            .unwrap_or_else(|| panic!("agent {agent}: no start disc at {start:?}"));
        assert_eq!(get(disc, "r"), (7.0 * start.size.clamp(0.5, 2.0)).round(), "agent {agent}");
        // A dashed drop line from the start down to the floor below it.
        let first = cell(record.path(agent).next().unwrap());
        let floor = cam.see([first[0], first[1], -0.5]);
        let dashes: Vec<Vec<(f64, f64)>> =
            lines.iter().filter(|l| get(l, "stroke-width") == 1.0).map(|l| points(l)).collect();
        let on_drop = |q: &(f64, f64)| {
            let t = (q.1 - start.y) / (floor.y - start.y);
            (-0.01..=1.01).contains(&t) && (start.x + t * (floor.x - start.x) - q.0).abs() <= 1.5
        };
        let drop: Vec<&Vec<(f64, f64)>> = dashes.iter().filter(|d| d.iter().all(on_drop)).collect();
        let lowest = drop.iter().flat_map(|d| d.iter().map(|q| q.1)).fold(f64::MIN, f64::max);
        assert!(
            floor.y - start.y < 2.0 || (drop.len() >= 2 && floor.y - lowest <= 10.0),
            "agent {agent}: a drop line from {start:?} to {floor:?}: {} dashes down to {lowest}",
            drop.len()
        );
        // The three projections: each a path through the recorded cells' two coordinates under
        // one map from cells to pixels per panel, x to the right and the second axis up.
        let thin: Vec<_> = lines.iter().filter(|l| get(l, "stroke-width") == 2.0).collect();
        assert_eq!(thin.len(), 3, "agent {agent}: a path in each projection");
        for (plane, line) in Plane::ALL.into_iter().zip(thin) {
            let (u, v, _) = plane.axes();
            let drawn = points(line);
            let cells: Vec<(f64, f64)> = record
                .path(agent)
                .map(|p| (f64::from(coord(p, u)) + off, f64::from(coord(p, v)) + off))
                .collect();
            assert_eq!(drawn.len(), cells.len(), "{plane:?}");
            let span = |f: fn(&(f64, f64)) -> f64| {
                let (lo, hi) = (
                    cells.iter().zip(&drawn).min_by(|a, b| f(a.0).total_cmp(&f(b.0))).unwrap(),
                    cells.iter().zip(&drawn).max_by(|a, b| f(a.0).total_cmp(&f(b.0))).unwrap(),
                );
                (lo, hi)
            };
            for (axis, f) in
                [(0, (|c: &(f64, f64)| c.0) as fn(&(f64, f64)) -> f64), (1, |c: &(f64, f64)| c.1)]
            {
                let (lo, hi) = span(f);
                if f(hi.0) == f(lo.0) {
                    continue;
                }
                let pick = |d: &(f64, f64)| if axis == 0 { d.0 } else { d.1 };
                let scale = (pick(hi.1) - pick(lo.1)) / (f(hi.0) - f(lo.0));
                assert!(
                    if axis == 0 { scale > 20.0 } else { scale < -20.0 },
                    "{plane:?}: axis {axis}: {scale}"
                );
                for (c, d) in cells.iter().zip(&drawn) {
                    let want = pick(lo.1) + scale * (f(c) - f(lo.0));
                    assert!((want - pick(d)).abs() <= 1.5, "{plane:?}: cell {c:?} drawn at {d:?}");
                }
            }
        }
    }
    // Perspective: the near front edge of the floor is wider on screen than the far one, and a
    // mark on it larger.
    let (near, far) = (cam.see([2.5, -0.5, -0.5]), cam.see([2.5, 5.5, -0.5]));
    assert!(near.size > 1.0 && far.size < 1.0 && near.y > far.y, "{near:?} {far:?}");
    let width = |y: f64| (cam.see([-0.5, y, -0.5]).x - cam.see([5.5, y, -0.5]).x).abs();
    assert!(width(-0.5) > 1.1 * width(5.5));
    // The capture ring on the evader's last cell.
    let ev = record.positions_at(record.steps())[game.evader()];
    let at = cam.see([f64::from(ev.x), f64::from(ev.y), f64::from(ev.z)]);
    let rings: Vec<_> = elements(&text, "circle", "stroke", "#000000")
        .into_iter()
        .filter(|c| (get(c, "cx") - at.x).abs() <= 1.0 && (get(c, "cy") - at.y).abs() <= 1.0)
        .collect();
    assert_eq!(rings.len(), 1, "the capture ring at {at:?}");
}
