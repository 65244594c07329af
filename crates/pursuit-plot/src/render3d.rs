//! A 3-D game drawn for a person to read (SPEC section 10): a perspective view with depth cues
//! (a shaded floor grid, each path's shadow on the floor, vertical drop lines from the path to
//! the floor, start, end and capture marks sized by their distance from the eye) beside the
//! game's three orthographic projections x-y, x-z and y-z ([`crate::render::draw_plane`]).
//!
//! The projection is written here rather than taken from plotters' 3-D charts: those project
//! in parallel (no perspective) and draw every mark at one size, and the depth cues are the
//! point of the view. z is up, x to the right and y away from the eye, seen from the front
//! left and above.

use crate::colours::agent_colour;
use crate::render::{Plane, draw_plane, view_box};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos as Anchor, VPos};
use pursuit_env::{Boundary, Game, GameRecord, Pos};

/// The eye's turn around the vertical axis (radians): the x axis runs down to the right.
const YAW: f64 = -0.55;
/// The eye's height above the floor's centre, as the angle it looks down (radians).
const PITCH: f64 = 0.5;
/// The eye's distance from the view's centre, in view diagonals.
const DISTANCE: f64 = 2.4;
/// The width of the column of projections in a full-size figure.
const PROJECTIONS_WIDTH: u32 = 310;
/// The width of the legend's column in a full-size figure.
const LEGEND_WIDTH: u32 = 170;
/// The height of the figure's title.
const TITLE_HEIGHT: u32 = 44;

/// A perspective camera fitted to a box of cells and to a rectangle of pixels.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    centre: [f64; 3],
    distance: f64,
    scale: f64,
    origin: (f64, f64),
}

/// A point as the camera sees it: its pixel and its size factor (1 at the view's centre, more
/// nearer the eye).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seen {
    /// Pixel column.
    pub x: f64,
    /// Pixel row (down).
    pub y: f64,
    /// Size factor of a mark there: the centre's depth over this point's.
    pub size: f64,
    /// Distance from the eye along its view (larger is farther).
    pub depth: f64,
}

impl Camera {
    /// The camera that shows the box of cells `lo..=hi` (each cell a unit cube around its
    /// coordinates), and its floor grown by `pad` cells on every side, as large as fits in the
    /// pixels `(x0, y0)..(x1, y1)`.
    pub fn fit(lo: [i32; 3], hi: [i32; 3], pad: f64, (x0, y0, x1, y1): (f64, f64, f64, f64)) -> Self {
        let (a, b) = (lo.map(|v| f64::from(v) - 0.5), hi.map(|v| f64::from(v) + 0.5));
        let centre = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0];
        let diagonal = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let unit = Self { centre, distance: DISTANCE * diagonal, scale: 1.0, origin: (0.0, 0.0) };
        let (mut lx, mut ly, mut hx, mut hy) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        let floor = [[-pad, -pad], [pad, -pad], [pad, pad], [-pad, pad]].map(|[dx, dy]| {
            [if dx < 0.0 { a[0] } else { b[0] } + dx, if dy < 0.0 { a[1] } else { b[1] } + dy, a[2]]
        });
        for corner in
            (0..8).map(|k| [0, 1, 2].map(|i| if k >> i & 1 == 1 { b[i] } else { a[i] })).chain(floor)
        {
            let s = unit.see(corner);
            (lx, ly, hx, hy) = (lx.min(s.x), ly.min(s.y), hx.max(s.x), hy.max(s.y));
        }
        let scale = ((x1 - x0) / (hx - lx)).min((y1 - y0) / (hy - ly));
        let origin = ((x0 + x1) / 2.0 - scale * (lx + hx) / 2.0, (y0 + y1) / 2.0 - scale * (ly + hy) / 2.0);
        Self { scale, origin, ..unit }
    }

    /// Where the point `p` (cell coordinates) is drawn.
    pub fn see(&self, p: [f64; 3]) -> Seen {
        let q = [p[0] - self.centre[0], p[1] - self.centre[1], p[2] - self.centre[2]];
        let (sy, cy) = YAW.sin_cos();
        let (sp, cp) = PITCH.sin_cos();
        let (right, ahead) = (cy * q[0] - sy * q[1], sy * q[0] + cy * q[1]);
        let depth = self.distance + ahead * cp - q[2] * sp;
        let up = ahead * sp + q[2] * cp;
        Seen {
            x: self.origin.0 + self.scale * right / depth,
            y: self.origin.1 - self.scale * up / depth,
            size: self.distance / depth,
            depth,
        }
    }

    fn pixel(&self, p: [f64; 3]) -> (i32, i32) {
        let s = self.see(p);
        (s.x.round() as i32, s.y.round() as i32)
    }
}

/// Whether a figure of `size` pixels is drawn small: the perspective view alone.
fn small(size: (u32, u32)) -> bool {
    size.1 < 400
}

/// The pixels of the perspective view in a figure of `size` pixels.
fn perspective_area(size: (u32, u32)) -> (f64, f64, f64, f64) {
    let (w, h) = (f64::from(size.0), f64::from(size.1));
    if small(size) {
        (8.0, 24.0, w - 8.0, h - 8.0)
    } else {
        let left = f64::from(LEGEND_WIDTH);
        (left + 10.0, f64::from(TITLE_HEIGHT) + 20.0, w - f64::from(PROJECTIONS_WIDTH) - 10.0, h - 30.0)
    }
}

/// The camera of the perspective view of `record` in a figure of `size` pixels (the one
/// [`draw`] uses; public for the tests that check where things are drawn).
pub fn camera(game: &Game, record: &GameRecord, size: (u32, u32)) -> Camera {
    let (lo, hi) = view_box(game, record);
    // Room for the axis ticks and names beside the floor.
    let pad = if small(size) { 0.0 } else { 1.8 };
    Camera::fit(lo, hi, pad, perspective_area(size))
}

/// `colour` mixed with white: `amount` 0 is the colour, 1 is white.
fn lighter(RGBColor(r, g, b): RGBColor, amount: f64) -> RGBColor {
    let mix = |c: u8| (f64::from(c) + (255.0 - f64::from(c)) * amount).round() as u8;
    RGBColor(mix(r), mix(g), mix(b))
}

/// The offset of agent `agent`'s path from the cell centres (as in the 2-D drawing), so that
/// shared cells stay readable.
fn offset(game: &Game, agent: usize) -> f64 {
    let n = game.n_agents() as f64;
    (agent as f64 - (n - 1.0) / 2.0) * 0.08
}

/// Draws the 3-D game `record` into `root`: the title, the legend (with `legend`) and the
/// perspective view, and the three projections on the right; in a small area (under 400
/// pixels high) the perspective view alone.
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    game: &Game,
    record: &GameRecord,
    title: &str,
    legend: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let size = root.dim_in_pixel();
    let small = small(size);
    let font_size = if small { 13 } else { 20 };
    let centred = Anchor::new(HPos::Center, VPos::Top);
    let caption = TextStyle::from(("sans-serif", font_size).into_font()).pos(centred);
    let caption_x = size.0 / 2;
    root.draw(&Text::new(title.to_owned(), (caption_x as i32, if small { 4 } else { 12 }), caption))
        .map_err(e)?;
    perspective(root, game, record, camera(game, record, size), small)?;
    if small {
        return Ok(());
    }
    // Square panels, so that the projections' cells are square.
    let panel = (size.1 / 3).min(PROJECTIONS_WIDTH);
    let column = size.0 - panel;
    for (k, plane) in Plane::ALL.into_iter().enumerate() {
        let area = root.clone().shrink((column, panel * k as u32), (panel, panel));
        draw_plane(&area, game, record, plane.caption(), false, plane)?;
    }
    if legend {
        draw_legend(root, game, record)?;
    }
    Ok(())
}

/// The perspective view seen by `cam`.
fn perspective<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    game: &Game,
    record: &GameRecord,
    cam: Camera,
    small: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (lo, hi) = view_box(game, record);
    let (a, b) = (lo.map(|v| f64::from(v) - 0.5), hi.map(|v| f64::from(v) + 0.5));
    let floor = a[2];
    let px = |p: [f64; 3]| cam.pixel(p);

    // The floor, shaded, with a line between every two cells (every k-th on a large view).
    let corners = [[a[0], a[1]], [b[0], a[1]], [b[0], b[1]], [a[0], b[1]]];
    root.draw(&Polygon::new(
        corners.map(|[x, y]| px([x, y, floor])).to_vec(),
        RGBColor(236, 236, 236).filled(),
    ))
    .map_err(e)?;
    let line = RGBColor(208, 208, 208);
    let every = |n: i32| (n / 40 + 1) as usize;
    for x in (lo[0]..=hi[0] + 1).step_by(every(hi[0] - lo[0])) {
        let x = f64::from(x) - 0.5;
        root.draw(&PathElement::new(vec![px([x, a[1], floor]), px([x, b[1], floor])], line)).map_err(e)?;
    }
    for y in (lo[1]..=hi[1] + 1).step_by(every(hi[1] - lo[1])) {
        let y = f64::from(y) - 0.5;
        root.draw(&PathElement::new(vec![px([a[0], y, floor]), px([b[0], y, floor])], line)).map_err(e)?;
    }

    // The grid's box: solid edges where a wall stops the agents, dashed where it does not.
    let g = [
        [-0.5, -0.5, -0.5],
        [f64::from(game.width()) - 0.5, f64::from(game.height()) - 0.5, f64::from(game.depth()) - 0.5],
    ];
    let edge_colour = RGBColor(110, 110, 110);
    for k in 0..8usize {
        for axis in 0..3 {
            if k >> axis & 1 == 1 {
                continue;
            }
            let from = [0, 1, 2].map(|i| g[k >> i & 1][i]);
            let mut to = from;
            to[axis] = g[1][axis];
            // A semi boundary stops the agents on the low sides only (as in 2-D): an edge is
            // a wall's where it lies on a low face.
            let walled = match game.config().boundary {
                Boundary::Bounded => true,
                Boundary::Semi => (0..3).any(|i| i != axis && k >> i & 1 == 0),
                Boundary::Free => false,
            };
            let points = vec![px(from), px(to)];
            if walled {
                root.draw(&PathElement::new(points, edge_colour.stroke_width(2))).map_err(e)?;
            } else {
                root.draw(&DashedPathElement::new(points, 6, 5, edge_colour.stroke_width(1))).map_err(e)?;
            }
        }
    }

    // Obstacles: the faces of every box, farthest first, half transparent.
    let mut faces: Vec<(f64, Vec<(i32, i32)>)> = Vec::new();
    for r in &game.config().obstacles {
        let lo = [f64::from(r.x) - 0.5, f64::from(r.y) - 0.5, f64::from(r.z) - 0.5];
        let hi = [lo[0] + f64::from(r.width), lo[1] + f64::from(r.height), lo[2] + f64::from(r.depth)];
        let bx = [lo, hi];
        for axis in 0..3 {
            for side in 0..2 {
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                let corner = |u: usize, v: usize| {
                    let mut c = [0.0; 3];
                    (c[axis], c[i], c[j]) = (bx[side][axis], bx[u][i], bx[v][j]);
                    c
                };
                let quad = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                let depth = quad.iter().map(|&c| cam.see(c).depth).sum::<f64>() / 4.0;
                faces.push((depth, quad.iter().map(|&c| px(c)).collect()));
            }
        }
    }
    faces.sort_by(|x, y| y.0.total_cmp(&x.0));
    for (_, quad) in faces {
        root.draw(&Polygon::new(quad.clone(), RGBAColor(140, 140, 140, 0.45).filled())).map_err(e)?;
        let mut outline = quad.clone();
        outline.push(quad[0]);
        root.draw(&PathElement::new(outline, RGBColor(100, 100, 100))).map_err(e)?;
    }

    // Axis ticks along the floor's front edges and the vertical edge between them.
    if !small {
        let font =
            TextStyle::from(("sans-serif", 14).into_font()).pos(Anchor::new(HPos::Center, VPos::Center));
        let ticks = |n: i32| (n / 10 + 1) as usize;
        for x in (lo[0]..=hi[0]).step_by(ticks(hi[0] - lo[0])) {
            let p = px([f64::from(x), a[1] - 0.7, floor]);
            root.draw(&Text::new(x.to_string(), p, font.clone())).map_err(e)?;
        }
        for y in (lo[1]..=hi[1]).step_by(ticks(hi[1] - lo[1])) {
            let p = px([b[0] + 0.7, f64::from(y), floor]);
            root.draw(&Text::new(y.to_string(), p, font.clone())).map_err(e)?;
        }
        for z in (lo[2]..=hi[2]).step_by(ticks(hi[2] - lo[2])) {
            let p = px([a[0] - 0.6, a[1] - 0.6, f64::from(z)]);
            root.draw(&Text::new(z.to_string(), p, font.clone())).map_err(e)?;
        }
        let bold =
            TextStyle::from(("sans-serif", 18).into_font()).pos(Anchor::new(HPos::Center, VPos::Center));
        for (name, at) in [
            ("x", [(a[0] + b[0]) / 2.0, a[1] - 1.6, floor]),
            ("y", [b[0] + 1.6, (a[1] + b[1]) / 2.0, floor]),
            ("z", [a[0] - 1.2, a[1] - 1.2, (a[2] + b[2]) / 2.0]),
        ] {
            root.draw(&Text::new(name, px(at), bold.clone())).map_err(e)?;
        }
    }

    // Paths: the shadow on the floor and a drop line from every cell first, then the path.
    let width = if small { 2 } else { 3 };
    let point = |p: Pos, off: f64| [f64::from(p.x) + off, f64::from(p.y) + off, f64::from(p.z)];
    for agent in 0..game.n_agents() {
        let colour = agent_colour(game, agent);
        let off = offset(game, agent);
        let path: Vec<[f64; 3]> = record.path(agent).map(|p| point(p, off)).collect();
        let shadow: Vec<(i32, i32)> = path.iter().map(|&[x, y, _]| px([x, y, floor])).collect();
        root.draw(&PathElement::new(shadow, lighter(colour, 0.6).stroke_width(2))).map_err(e)?;
        for &q in &path {
            let drop = vec![px(q), px([q[0], q[1], floor])];
            root.draw(&PathElement::new(drop, lighter(colour, 0.78))).map_err(e)?;
        }
        for q in [path[0], path[path.len() - 1]] {
            let drop = vec![px(q), px([q[0], q[1], floor])];
            root.draw(&DashedPathElement::new(drop, 5, 4, colour.stroke_width(1))).map_err(e)?;
        }
        let line: Vec<(i32, i32)> = path.iter().map(|&q| px(q)).collect();
        root.draw(&PathElement::new(line, colour.stroke_width(width))).map_err(e)?;
    }

    // The marks, farthest first, each sized by its distance from the eye.
    enum Mark {
        Start(RGBColor),
        End(RGBColor),
        Capture,
    }
    let mut marks: Vec<(Seen, Mark)> = Vec::new();
    for agent in 0..game.n_agents() {
        let colour = agent_colour(game, agent);
        let off = offset(game, agent);
        let path: Vec<Pos> = record.path(agent).collect();
        marks.push((cam.see(point(path[0], off)), Mark::Start(colour)));
        marks.push((cam.see(point(path[path.len() - 1], off)), Mark::End(colour)));
    }
    if record.outcome.captured {
        let ev = record.positions_at(record.steps())[game.evader()];
        marks.push((cam.see(point(ev, 0.0)), Mark::Capture));
    }
    marks.sort_by(|x, y| y.0.depth.total_cmp(&x.0.depth));
    let unit = if small { 0.55 } else { 1.0 };
    for (seen, mark) in marks {
        let k = unit * seen.size.clamp(0.5, 2.0);
        let at = (seen.x.round() as i32, seen.y.round() as i32);
        match mark {
            Mark::Start(c) => {
                root.draw(&Circle::new(at, (7.0 * k).round() as i32, c.filled())).map_err(e)?;
            }
            Mark::End(c) => {
                let s = (6.0 * k).round() as i32;
                let square = [(at.0 - s, at.1 - s), (at.0 + s, at.1 + s)];
                root.draw(&Rectangle::new(square, ShapeStyle::from(&c).stroke_width(width))).map_err(e)?;
            }
            Mark::Capture => {
                root.draw(&Circle::new(at, (16.0 * k).round() as i32, BLACK.stroke_width(width)))
                    .map_err(e)?;
            }
        }
    }
    Ok(())
}

/// The legend, in the figure's left column.
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    game: &Game,
    record: &GameRecord,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = ("sans-serif", 16).into_font();
    let mut y = 90;
    let x = 14;
    let grey = RGBColor(90, 90, 90);
    let text =
        |t: &str, y: i32| root.draw(&Text::new(t.to_owned(), (x + 40, y - 8), font.clone())).map_err(e);
    for agent in 0..game.n_agents() {
        let c = agent_colour(game, agent);
        root.draw(&PathElement::new(vec![(x, y), (x + 30, y)], c.stroke_width(3))).map_err(e)?;
        text(&game.agent_id(agent), y)?;
        y += 30;
    }
    root.draw(&Circle::new((x + 15, y), 7, grey.filled())).map_err(e)?;
    text("start", y)?;
    y += 30;
    root.draw(&Rectangle::new([(x + 9, y - 6), (x + 21, y + 6)], ShapeStyle::from(&grey).stroke_width(3)))
        .map_err(e)?;
    text("end", y)?;
    y += 30;
    if record.outcome.captured {
        root.draw(&Circle::new((x + 15, y), 10, BLACK.stroke_width(3))).map_err(e)?;
        text("capture", y)?;
        y += 30;
    }
    root.draw(&PathElement::new(vec![(x, y), (x + 30, y)], lighter(grey, 0.6).stroke_width(2))).map_err(e)?;
    text("shadow", y)?;
    y += 30;
    root.draw(&DashedPathElement::new(vec![(x + 15, y - 10), (x + 15, y + 10)], 5, 4, grey)).map_err(e)?;
    text("drop to floor", y)?;
    y += 30;
    if !game.config().obstacles.is_empty() {
        root.draw(&Rectangle::new(
            [(x + 7, y - 8), (x + 23, y + 8)],
            RGBAColor(140, 140, 140, 0.45).filled(),
        ))
        .map_err(e)?;
        text("obstacle", y)?;
        y += 30;
    }
    let note = ("sans-serif", 13).into_font();
    for (k, line) in ["marks are larger", "nearer the eye"].iter().enumerate() {
        root.draw(&Text::new((*line).to_owned(), (x, y + 10 + 18 * k as i32), note.clone())).map_err(e)?;
    }
    Ok(())
}
