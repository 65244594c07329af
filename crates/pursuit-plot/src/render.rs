//! One game drawn as the paper draws its trajectories (Figs. 9-17): the grid, its walls and
//! obstacles, each agent's path with a start mark (circle) and an end mark (square), a legend,
//! and the capture point (a ring on the evader's last cell). A 3-D game's perspective view is
//! [`crate::render3d`]'s; its three projections are drawn here, as the plane is.

use crate::colours::agent_colour;
use crate::figure::{Figure, RenderError, save};
use plotters::coord::Shift;
use plotters::prelude::*;
use pursuit_env::{Boundary, Game, GameRecord, Pos};
use std::path::Path;

/// Width and height of a rendering of a 2-D game in pixels.
pub const SIZE: (u32, u32) = (900, 720);

/// Width and height of a rendering of a 3-D game: its perspective view on the left, its three
/// projections stacked on the right.
pub const SIZE_3D: (u32, u32) = (1300, 900);

/// The size of the rendering of a game of `game`'s dimensions.
pub fn size(game: &Game) -> (u32, u32) {
    if game.dims() == 3 { SIZE_3D } else { SIZE }
}

/// The most cells drawn one by one; a larger view is drawn as the grid's outline and its
/// obstacles.
pub const MAX_CELLS: i64 = 40_000;

/// One game of a set, with its title, as a [`Figure`].
pub struct GameFigure<'a> {
    /// The rules.
    pub game: &'a Game,
    /// The game.
    pub record: &'a GameRecord,
    /// The caption.
    pub title: &'a str,
}

impl Figure for GameFigure<'_> {
    fn size(&self) -> (u32, u32) {
        size(self.game)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(root, self.game, self.record, self.title, true)
    }
}

/// Draws game `record` of `game` with `title` into `png` and `svg`.
pub fn render_game(
    game: &Game,
    record: &GameRecord,
    title: &str,
    png: &Path,
    svg: &Path,
) -> Result<(), RenderError> {
    save(&GameFigure { game, record, title }, png, svg)
}

/// Which two axes a drawing of the grid shows: the plane itself for a 2-D game, one of a 3-D
/// game's three orthographic projections (the third axis dropped) otherwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    /// x to the right, y up: a 2-D game, or a 3-D game seen from above.
    XY,
    /// x to the right, z up: seen from the front.
    XZ,
    /// y to the right, z up: seen from the side.
    YZ,
}

impl Plane {
    /// The three projections of a 3-D game, in the order they are drawn.
    pub const ALL: [Plane; 3] = [Plane::XY, Plane::XZ, Plane::YZ];

    /// The axes shown (0 = x, 1 = y, 2 = z): to the right, up, and the one dropped.
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            Plane::XY => (0, 1, 2),
            Plane::XZ => (0, 2, 1),
            Plane::YZ => (1, 2, 0),
        }
    }

    /// Its caption in a 3-D figure.
    pub fn caption(self) -> &'static str {
        match self {
            Plane::XY => "x-y, from above",
            Plane::XZ => "x-z, from the front",
            Plane::YZ => "y-z, from the side",
        }
    }
}

/// Coordinate `axis` (0 = x, 1 = y, 2 = z) of `p`.
pub fn coord(p: Pos, axis: usize) -> i32 {
    p.coords()[axis]
}

/// The position with coordinate `a` on axis `axes.0`, `b` on `axes.1`, `c` on `axes.2`.
fn unproject((i, j, k): (usize, usize, usize), a: i32, b: i32, c: i32) -> Pos {
    let mut v = [0; 3];
    (v[i], v[j], v[k]) = (a, b, c);
    Pos::new3(v[0], v[1], v[2])
}

/// The box of cells a drawing of `record` shows, lowest and highest cell per axis: the grid,
/// grown to show any agent that left it (semi and free boundaries). A 2-D game's z is 0.
pub(crate) fn view_box(game: &Game, record: &GameRecord) -> ([i32; 3], [i32; 3]) {
    let mut lo = [0, 0, 0];
    let mut hi = [game.width() - 1, game.height() - 1, game.depth() - 1];
    for p in &record.positions {
        for (i, v) in p.coords().into_iter().enumerate() {
            lo[i] = lo[i].min(v);
            hi[i] = hi[i].max(v);
        }
    }
    (lo, hi)
}

/// Draws the game into any plotters drawing area: a 2-D game as a square plot on the left
/// and, with `legend`, the legend in the space to its right; a 3-D game as its perspective
/// view beside its three orthographic projections ([`crate::render3d`]).
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    game: &Game,
    record: &GameRecord,
    title: &str,
    legend: bool,
) -> Result<(), String> {
    if game.dims() == 3 {
        return crate::render3d::draw(root, game, record, title, legend);
    }
    draw_plane(root, game, record, title, legend, Plane::XY)
}

/// Draws the game's projection on `plane` into `root`: for a 2-D game on [`Plane::XY`], the
/// game itself. A cell of the projection is grey where every cell behind it is blocked and
/// lighter grey where some are.
pub fn draw_plane<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    game: &Game,
    record: &GameRecord,
    title: &str,
    legend: bool,
    plane: Plane,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (w, h) = root.dim_in_pixel();
    let (plot_area, legend_area) = root.split_horizontally(if legend { h.min(w) } else { w });
    let small = h < 400;
    let axes = plane.axes();
    let (u, v) = (|p: Pos| coord(p, axes.0), |p: Pos| coord(p, axes.1));
    let sizes = [game.width(), game.height(), game.depth()];
    let (width, height, across) = (sizes[axes.0], sizes[axes.1], sizes[axes.2]);

    // The view: the grid, grown to show any agent that left it, on the two axes shown.
    let (lo, hi) = view_box(game, record);
    let (x0, y0, x1, y1) = (lo[axes.0], lo[axes.1], hi[axes.0], hi[axes.1]);
    let span = (x1 - x0).max(y1 - y0);
    let (x1, y1) = (x0 + span, y0 + span);
    let xr = f64::from(x0) - 0.5..f64::from(x1) + 0.5;
    let yr = f64::from(y0) - 0.5..f64::from(y1) + 0.5;
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(if small { 6 } else { 16 })
        .caption(title, ("sans-serif", if small { 13 } else { 20 }))
        .x_label_area_size(if small { 18 } else { 30 })
        .y_label_area_size(if small { 18 } else { 30 })
        .build_cartesian_2d(xr, yr)
        .map_err(e)?;
    let labels = (span + 1).min(20) as usize;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(labels)
        .y_labels(labels)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(e)?;

    // Cells, obstacles and grid lines. A view of more than MAX_CELLS cells (a large grid, or
    // agents far out on an open boundary) is drawn without per-cell lines, so the drawing
    // stays bounded whatever the game.
    let grey = RGBColor(160, 160, 160);
    let line = RGBColor(215, 215, 215);
    let cells = (i64::from(span) + 1).pow(2);
    if cells > MAX_CELLS {
        let grid = [(-0.5, -0.5), (f64::from(width) - 0.5, f64::from(height) - 0.5)];
        chart.draw_series(std::iter::once(Rectangle::new(grid, ShapeStyle::from(&line)))).map_err(e)?;
        for r in &game.config().obstacles {
            let (lo, len) = ([r.x, r.y, r.z], [r.width, r.height, r.depth]);
            let (x, y) = (f64::from(lo[axes.0]), f64::from(lo[axes.1]));
            let (dx, dy) = (f64::from(len[axes.0]), f64::from(len[axes.1]));
            let rect = [(x - 0.5, y - 0.5), (x + dx - 0.5, y + dy - 0.5)];
            chart.draw_series(std::iter::once(Rectangle::new(rect, grey.filled()))).map_err(e)?;
        }
    }
    for y in y0..=y1 {
        if cells > MAX_CELLS {
            break;
        }
        for x in x0..=x1 {
            let p = unproject(axes, x, y, 0);
            let cell = [(f64::from(x) - 0.5, f64::from(y) - 0.5), (f64::from(x) + 0.5, f64::from(y) + 0.5)];
            let blocked = (0..across).filter(|&c| !game.is_free(unproject(axes, x, y, c))).count();
            let style = if blocked == 0 {
                ShapeStyle::from(&line)
            } else if !game.in_grid(p) {
                RGBColor(235, 235, 235).filled()
            } else if blocked < across as usize {
                RGBColor(205, 205, 205).filled()
            } else {
                grey.filled()
            };
            chart.draw_series(std::iter::once(Rectangle::new(cell, style))).map_err(e)?;
        }
    }
    // Walls as thick black lines.
    let (w, h) = (f64::from(width) - 0.5, f64::from(height) - 0.5);
    let wall = BLACK.stroke_width(4);
    let mut walls = vec![vec![(-0.5, -0.5), (w, -0.5)], vec![(-0.5, -0.5), (-0.5, h)]];
    if game.config().boundary == Boundary::Bounded {
        walls.push(vec![(w, -0.5), (w, h)]);
        walls.push(vec![(-0.5, h), (w, h)]);
    }
    if game.config().boundary != Boundary::Free {
        for wl in walls {
            chart.draw_series(std::iter::once(PathElement::new(wl, wall))).map_err(e)?;
        }
    }

    // Paths, each agent slightly offset so that shared cells stay readable.
    let n = game.n_agents();
    let width = if small { 2 } else { 3 };
    for agent in 0..n {
        let colour = agent_colour(game, agent);
        let off = (agent as f64 - (n as f64 - 1.0) / 2.0) * 0.08;
        let pts: Vec<(f64, f64)> =
            record.path(agent).map(|p| (f64::from(u(p)) + off, f64::from(v(p)) + off)).collect();
        chart.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(width))).map_err(e)?;
        let (start, end) = (pts[0], pts[pts.len() - 1]);
        chart
            .draw_series(std::iter::once(Circle::new(start, if small { 4 } else { 7 }, colour.filled())))
            .map_err(e)?;
        let s = 0.16;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(end.0 - s, end.1 - s), (end.0 + s, end.1 + s)],
                ShapeStyle::from(&colour).stroke_width(width),
            )))
            .map_err(e)?;
    }
    if record.outcome.captured {
        let ev = record.positions_at(record.steps())[game.evader()];
        let c = (f64::from(u(ev)), f64::from(v(ev)));
        let r = if small { 9 } else { 18 };
        chart.draw_series(std::iter::once(Circle::new(c, r, BLACK.stroke_width(width)))).map_err(e)?;
    }
    if !legend {
        return Ok(());
    }

    // Legend panel.
    let font = ("sans-serif", 16).into_font();
    let mut y = 60;
    let mut entry = |text: &str, colour: RGBColor, shape: u8| -> Result<(), String> {
        let x = 20;
        match shape {
            0 => {
                legend_area
                    .draw(&PathElement::new(vec![(x, y), (x + 30, y)], colour.stroke_width(3)))
                    .map_err(e)?;
            }
            1 => legend_area.draw(&Circle::new((x + 15, y), 7, colour.filled())).map_err(e)?,
            2 => legend_area
                .draw(&Rectangle::new(
                    [(x + 9, y - 6), (x + 21, y + 6)],
                    ShapeStyle::from(&colour).stroke_width(3),
                ))
                .map_err(e)?,
            _ => legend_area.draw(&Circle::new((x + 15, y), 10, colour.stroke_width(3))).map_err(e)?,
        }
        legend_area.draw(&Text::new(text.to_owned(), (x + 40, y - 8), font.clone())).map_err(e)?;
        y += 30;
        Ok(())
    };
    for agent in 0..n {
        entry(&game.agent_id(agent), agent_colour(game, agent), 0)?;
    }
    entry("start", RGBColor(90, 90, 90), 1)?;
    entry("end", RGBColor(90, 90, 90), 2)?;
    if record.outcome.captured {
        entry("capture", BLACK, 3)?;
    }
    if !game.config().obstacles.is_empty() {
        legend_area.draw(&Rectangle::new([(29, y - 8), (45, y + 8)], grey.filled())).map_err(e)?;
        legend_area.draw(&Text::new("obstacle".to_owned(), (60, y - 8), font.clone())).map_err(e)?;
    }
    Ok(())
}
