//! One game drawn as the paper draws its trajectories (Figs. 9-17): the grid, its walls and
//! obstacles, each agent's path with a start mark (circle) and an end mark (square), a legend,
//! and the capture point (a ring on the evader's last cell).

use crate::colours::agent_colour;
use crate::figure::{Figure, RenderError, save};
use plotters::coord::Shift;
use plotters::prelude::*;
use pursuit_env::{Boundary, Game, GameRecord, Pos};
use std::path::Path;

/// Width and height of a rendering in pixels.
pub const SIZE: (u32, u32) = (900, 720);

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
        SIZE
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

/// Draws the game into any plotters drawing area: a square plot on the left and, with `legend`,
/// the legend in the space to its right.
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    game: &Game,
    record: &GameRecord,
    title: &str,
    legend: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (w, h) = root.dim_in_pixel();
    let (plot_area, legend_area) = root.split_horizontally(if legend { h.min(w) } else { w });
    let small = h < 400;

    // The view: the grid, grown to show any agent that left it (semi and free boundaries).
    let (mut x0, mut y0, mut x1, mut y1) = (0, 0, game.width() - 1, game.height() - 1);
    for p in &record.positions {
        x0 = x0.min(p.x);
        y0 = y0.min(p.y);
        x1 = x1.max(p.x);
        y1 = y1.max(p.y);
    }
    let span = (x1 - x0).max(y1 - y0);
    let (x1, y1) = (x0 + span, y0 + span);
    let xr = f64::from(x0) - 0.5..f64::from(x1) + 0.5;
    let yr = f64::from(y0) - 0.5..f64::from(y1) + 0.5;
    // A 3-D game is drawn from above (its x-y projection) until its own pictures exist: the
    // title says so, and a column blocked in some layers only is shaded lighter.
    let title = if game.dims() == 3 { format!("{title} (3-D, seen from above)") } else { title.to_owned() };
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(if small { 6 } else { 16 })
        .caption(&title, ("sans-serif", if small { 13 } else { 20 }))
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
        let grid = [(-0.5, -0.5), (f64::from(game.width()) - 0.5, f64::from(game.height()) - 0.5)];
        chart.draw_series(std::iter::once(Rectangle::new(grid, ShapeStyle::from(&line)))).map_err(e)?;
        for r in &game.config().obstacles {
            let (x, y) = (f64::from(r.x), f64::from(r.y));
            let rect = [(x - 0.5, y - 0.5), (x + f64::from(r.width) - 0.5, y + f64::from(r.height) - 0.5)];
            chart.draw_series(std::iter::once(Rectangle::new(rect, grey.filled()))).map_err(e)?;
        }
    }
    for y in y0..=y1 {
        if cells > MAX_CELLS {
            break;
        }
        for x in x0..=x1 {
            let p = Pos::new(x, y);
            let cell = [(f64::from(x) - 0.5, f64::from(y) - 0.5), (f64::from(x) + 0.5, f64::from(y) + 0.5)];
            let blocked = (0..game.depth()).filter(|&z| !game.is_free(Pos::new3(x, y, z))).count();
            let style = if blocked == 0 {
                ShapeStyle::from(&line)
            } else if !game.in_grid(p) {
                RGBColor(235, 235, 235).filled()
            } else if blocked < game.depth() as usize {
                RGBColor(205, 205, 205).filled()
            } else {
                grey.filled()
            };
            chart.draw_series(std::iter::once(Rectangle::new(cell, style))).map_err(e)?;
        }
    }
    // Walls as thick black lines.
    let (w, h) = (f64::from(game.width()) - 0.5, f64::from(game.height()) - 0.5);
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
            record.path(agent).map(|p| (f64::from(p.x) + off, f64::from(p.y) + off)).collect();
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
        let c = (f64::from(ev.x), f64::from(ev.y));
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
