//! Figures of measured results.

use crate::figure::{Figure, RenderError, draw_err, save};
use plotters::prelude::*;
use std::path::Path;

/// Capture time of a pursuer team against its best-response evader versus the exact optimum
/// `V+` from the same start: one point per start (jittered so repeats show), the line `y = x`
/// (optimal play), and starts where the evader escaped drawn at `max_steps + 2`.
pub fn capture_vs_optimum(
    points: &[(u16, Option<u32>)],
    max_steps: u32,
    title: &str,
    value: &str,
    png: &Path,
    svg: &Path,
) -> Result<(), RenderError> {
    save(&CaptureVsOptimum { points, max_steps, title, value }, png, svg)
}

struct CaptureVsOptimum<'a> {
    points: &'a [(u16, Option<u32>)],
    max_steps: u32,
    title: &'a str,
    /// The value on the x axis: `V+` (a pursuer team measured) or `V-` (an evader).
    value: &'a str,
}

impl Figure for CaptureVsOptimum<'_> {
    fn size(&self) -> (u32, u32) {
        (720, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        draw_capture(root, self.points, self.max_steps, self.title, self.value)
    }
}

fn draw_capture<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    points: &[(u16, Option<u32>)],
    max_steps: u32,
    title: &str,
    value: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let top = f64::from(max_steps) + 3.0;
    let x_top = points.iter().map(|p| f64::from(p.0)).fold(1.0, f64::max) + 1.0;
    let mut chart = ChartBuilder::on(root)
        .margin(16)
        .caption(title, ("sans-serif", 20))
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..x_top, 0.0..top)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_desc(format!("{value} from the start (optimal capture time)"))
        .y_desc("capture time against the best response")
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, 0.0), (x_top.min(top), x_top.min(top))],
            BLACK.stroke_width(2),
        ))
        .map_err(e)?
        .label(format!("optimal (y = {value})"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    let jitter = |i: usize| ((i * 7919) % 11) as f64 / 11.0 * 0.5 - 0.25;
    let caught: Vec<(f64, f64)> = points
        .iter()
        .enumerate()
        .filter_map(|(i, &(v, c))| c.map(|c| (f64::from(v) + jitter(i), f64::from(c) + jitter(i + 3))))
        .collect();
    let escaped: Vec<(f64, f64)> = points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.1.is_none())
        .map(|(i, &(v, _))| (f64::from(v) + jitter(i), f64::from(max_steps) + 2.0))
        .collect();
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    chart
        .draw_series(caught.iter().map(|&p| Circle::new(p, 3, blue.mix(0.6).filled())))
        .map_err(e)?
        .label(format!("captured ({})", caught.len()))
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
    chart
        .draw_series(escaped.iter().map(|&p| Cross::new(p, 4, red.stroke_width(2))))
        .map_err(e)?
        .label(format!("escaped ({})", escaped.len()))
        .legend(move |(x, y)| Cross::new((x + 10, y), 4, red.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// A colour for cluster `c` (tab10).
pub fn cluster_colour(c: usize) -> RGBColor {
    const TAB10: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    TAB10[c % 10]
}

/// The 6 x 6 table of cooperative actions over captured games, each cell with its name and
/// count, shaded by frequency (the paper's Fig. 6).
pub struct CoopHeatmap<'a> {
    /// Symmetric counts in [`crate::taxonomy::Action::PURSUIT`] order.
    pub table: &'a [[u64; 6]; 6],
    /// Caption.
    pub title: &'a str,
}

impl Figure for CoopHeatmap<'_> {
    fn size(&self) -> (u32, u32) {
        (860, 800)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        use crate::taxonomy::{Action, COOP};
        let e = draw_err::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let max = self.table.iter().flatten().copied().max().unwrap_or(0).max(1) as f64;
        let total: u64 =
            (0..6).flat_map(|i| (i..6).map(move |j| (i, j))).map(|(i, j)| self.table[i][j]).sum();
        // Cells on 0..6 x 0..6; the margins to the left and below hold the action names.
        let mut chart = ChartBuilder::on(root)
            .margin(20)
            .caption(self.title, ("sans-serif", 22))
            .build_cartesian_2d(-1.3..6.0, -0.7..6.0)
            .map_err(e)?;
        let centred = |size: u32| {
            TextStyle::from(("sans-serif", size).into_font()).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ))
        };
        for (i, a) in Action::PURSUIT.iter().enumerate() {
            let row = (-0.65, 5.5 - i as f64);
            let col = (i as f64 + 0.5, -0.3);
            chart
                .draw_series(std::iter::once(Text::new(a.name().to_owned(), row, centred(16))))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(Text::new(a.name().to_owned(), col, centred(16))))
                .map_err(e)?;
        }
        for i in 0..6 {
            for j in 0..6 {
                let v = self.table[i][j] as f64 / max;
                let shade = RGBColor((255.0 - 200.0 * v) as u8, (255.0 - 120.0 * v) as u8, 255);
                let (x, y) = (j as f64, 5.0 - i as f64);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, y), (x + 1.0, y + 1.0)],
                        shade.filled(),
                    )))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, y), (x + 1.0, y + 1.0)],
                        WHITE.stroke_width(2),
                    )))
                    .map_err(e)?;
                let share = if total > 0 { 100.0 * self.table[i][j] as f64 / total as f64 } else { 0.0 };
                let style = centred(15);
                chart
                    .draw_series(std::iter::once(Text::new(
                        COOP[i][j].to_owned(),
                        (x + 0.5, y + 0.62),
                        style.clone(),
                    )))
                    .map_err(e)?;
                let count = format!("{} ({share:.1}%)", self.table[i][j]);
                chart
                    .draw_series(std::iter::once(Text::new(count, (x + 0.5, y + 0.36), style)))
                    .map_err(e)?;
            }
        }
        Ok(())
    }
}

/// The elbow curve (SSE against K), the knee marked (Fig. 7).
pub struct Elbow<'a> {
    /// K values.
    pub ks: &'a [usize],
    /// SSE per K.
    pub sse: &'a [f64],
    /// What the curve is, for the legend (e.g. the initialisation).
    pub label: &'a str,
    /// The knee found.
    pub knee: Option<usize>,
    /// Caption.
    pub title: &'a str,
}

impl Figure for Elbow<'_> {
    fn size(&self) -> (u32, u32) {
        (760, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = draw_err::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let ymax = self.sse.iter().copied().fold(1e-9, f64::max) * 1.05;
        let kmax = *self.ks.last().unwrap_or(&1) as f64;
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(self.title, ("sans-serif", 20))
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.5..kmax + 0.5, 0.0..ymax)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_labels(self.ks.len())
            .x_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("K (number of clusters)")
            .y_desc("SSE (sum of squared distances)")
            .draw()
            .map_err(e)?;
        {
            let (colour, label) = (cluster_colour(0), self.label);
            let pts: Vec<(f64, f64)> = self.ks.iter().zip(self.sse).map(|(&k, &s)| (k as f64, s)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled()))).map_err(e)?;
        }
        if let Some(k) = self.knee
            && let Some(i) = self.ks.iter().position(|&x| x == k)
        {
            let p = (k as f64, self.sse[i]);
            chart
                .draw_series(std::iter::once(Circle::new(p, 10, BLACK.stroke_width(2))))
                .map_err(e)?
                .label(format!("knee (Kneedle): K = {k}"))
                .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        Ok(())
    }
}

/// The t-SNE embedding of the games, coloured by cluster, outliers as crosses (Fig. 8).
pub struct TsneScatter<'a> {
    /// `[games, 2]` coordinates, as rows `(x, y)`.
    pub points: &'a [(f64, f64)],
    /// Cluster of each game.
    pub labels: &'a [usize],
    /// Outlier flags.
    pub outliers: &'a [bool],
    /// Name of each cluster.
    pub names: &'a [String],
    /// Caption.
    pub title: &'a str,
}

impl Figure for TsneScatter<'_> {
    fn size(&self) -> (u32, u32) {
        (820, 720)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = draw_err::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in self.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let pad = |a: f64, b: f64| ((b - a) * 0.05).max(1e-6);
        let (px, py) = (pad(x0, x1), pad(y0, y1));
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(self.title, ("sans-serif", 20))
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(x0 - px..x1 + px, y0 - py..y1 + py * 6.0)
            .map_err(e)?;
        chart.configure_mesh().x_desc("t-SNE 1").y_desc("t-SNE 2").draw().map_err(e)?;
        for (c, name) in self.names.iter().enumerate() {
            let colour = cluster_colour(c);
            let pts: Vec<(f64, f64)> = (0..self.points.len())
                .filter(|&i| self.labels[i] == c && !self.outliers[i] && self.points[i].0.is_finite())
                .map(|i| self.points[i])
                .collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.mix(0.7).filled())))
                .map_err(e)?
                .label(format!("{}: {name} ({})", c + 1, pts.len()))
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
        let outs: Vec<(f64, f64)> = (0..self.points.len())
            .filter(|&i| self.outliers[i] && self.points[i].0.is_finite())
            .map(|i| self.points[i])
            .collect();
        chart
            .draw_series(outs.iter().map(|&p| Cross::new(p, 4, BLACK.stroke_width(1))))
            .map_err(e)?
            .label(format!("outliers ({})", outs.len()))
            .legend(|(x, y)| Cross::new((x + 10, y), 4, BLACK.stroke_width(1)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        Ok(())
    }
}

/// A grid of small game drawings: one row per cluster (Fig. 9).
pub struct ClusterPanels<'a> {
    /// The rules.
    pub game: &'a pursuit_env::Game,
    /// Per row: the row's title and its games with their captions.
    pub rows: Vec<(String, Vec<(&'a pursuit_env::GameRecord, String)>)>,
}

impl Figure for ClusterPanels<'_> {
    fn size(&self) -> (u32, u32) {
        let cols = self.rows.iter().map(|r| r.1.len()).max().unwrap_or(1).max(1) as u32;
        (cols * 260, self.rows.len().max(1) as u32 * 300)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = draw_err::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let rows = root.split_evenly((self.rows.len().max(1), 1));
        for ((title, games), area) in self.rows.iter().zip(rows) {
            let (head, body) = area.split_vertically(28);
            head.draw(&Text::new(title.clone(), (8, 6), ("sans-serif", 16).into_font())).map_err(e)?;
            let cols = self.rows.iter().map(|r| r.1.len()).max().unwrap_or(1).max(1);
            for ((record, caption), cell) in games.iter().zip(body.split_evenly((1, cols))) {
                crate::render::draw(&cell, self.game, record, caption, false)?;
            }
        }
        Ok(())
    }
}

/// One game with its action sequence written under it (Figs. 10-13).
pub struct AnnotatedGame<'a> {
    /// The rules.
    pub game: &'a pursuit_env::Game,
    /// The game.
    pub record: &'a pursuit_env::GameRecord,
    /// The labels of the game.
    pub labels: &'a crate::labels::GameLabels,
    /// Caption.
    pub title: &'a str,
}

impl Figure for AnnotatedGame<'_> {
    fn size(&self) -> (u32, u32) {
        let lines = self.text().len() as u32;
        (900, 720 + 24 * lines + 20)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = draw_err::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let (top, bottom) = root.split_vertically(720);
        crate::render::draw(&top, self.game, self.record, self.title, true)?;
        for (i, line) in self.text().into_iter().enumerate() {
            bottom
                .draw(&Text::new(line, (16, 8 + 24 * i as i32), ("sans-serif", 15).into_font()))
                .map_err(e)?;
        }
        Ok(())
    }
}

impl AnnotatedGame<'_> {
    /// The action sequence as lines of text: per pursuer, then the cooperative actions.
    pub fn text(&self) -> Vec<String> {
        let wrap = |head: String, items: Vec<String>| {
            let mut lines = vec![head];
            for item in items {
                let last = lines.last_mut().expect("non-empty");
                if last.len() + item.len() + 1 > 110 {
                    lines.push(format!("    {item}"));
                } else {
                    last.push(' ');
                    last.push_str(&item);
                }
            }
            lines
        };
        let mut out = Vec::new();
        for k in 0..self.game.n_pursuers() {
            let seq = self.labels.actions.iter().map(|row| row[k].name().to_owned()).collect();
            out.extend(wrap(format!("{}:", self.game.agent_id(k)), seq));
        }
        if self.game.n_pursuers() == 2 {
            let coop = self.labels.coop.iter().map(|c| c.unwrap_or("-").replace(' ', "_")).collect();
            out.extend(wrap("cooperative:".to_owned(), coop));
        }
        out
    }
}

/// Learning curves of a training run: rolling success rate, episode length, each agent's
/// return, and each agent's critic loss, one panel each.
pub struct LearningCurves<'a> {
    /// Caption.
    pub title: &'a str,
    /// Agent ids, for the legends.
    pub agents: &'a [String],
    /// Per episode drawn: its number, captured, steps, returns per agent (in league training
    /// only the games between the two learners, so the numbers have gaps).
    pub episodes: &'a [(u64, bool, u32, Vec<f32>)],
    /// Per logged update: update index and each agent's critic and actor losses.
    pub losses: &'a [(u64, Vec<[f32; 2]>)],
    /// Rolling window in episodes.
    pub window: usize,
    /// Exploitability measurements, if any (drawn as a sixth panel).
    pub exploit: Option<ExploitSeries<'a>>,
}

/// Series measured now and then in training: their names, then per measurement the episode
/// and one value per series.
pub type ExploitSeries<'a> = (&'a [&'a str], &'a [(u64, Vec<f64>)]);

/// The rolling mean of `values` over `window` points, at the x of each point's last value.
fn rolling(xs: &[f64], values: &[f64], window: usize) -> Vec<(f64, f64)> {
    let w = window.max(1);
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (i, &v) in values.iter().enumerate() {
        sum += v;
        if i >= w {
            sum -= values[i - w];
        }
        if i + 1 >= w.min(values.len()) {
            out.push((xs[i], sum / (i + 1).min(w) as f64));
        }
    }
    // Thin to at most 2000 points per curve.
    let step = out.len().div_ceil(2000).max(1);
    out.into_iter().step_by(step).collect()
}

impl Figure for LearningCurves<'_> {
    fn size(&self) -> (u32, u32) {
        (1300, 820)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = draw_err::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let (head, body) = root.split_vertically(36);
        head.draw(&Text::new(self.title.to_owned(), (16, 8), ("sans-serif", 20).into_font())).map_err(e)?;
        let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
        let mut panels = top.split_evenly((1, 3));
        panels.extend(bottom.split_evenly((1, if self.exploit.is_some() { 3 } else { 2 })));
        let xs: Vec<f64> = self.episodes.iter().map(|e| e.0 as f64).collect();
        let success: Vec<f64> = self.episodes.iter().map(|e| f64::from(u8::from(e.1))).collect();
        let steps: Vec<f64> = self.episodes.iter().map(|e| f64::from(e.2)).collect();
        let returns: Vec<Vec<(f64, f64)>> = (0..self.agents.len())
            .map(|a| {
                let r: Vec<f64> = self.episodes.iter().map(|e| f64::from(e.3[a])).collect();
                rolling(&xs, &r, self.window)
            })
            .collect();
        let losses = |k: usize| -> Vec<Vec<(f64, f64)>> {
            (0..self.agents.len())
                .map(|a| {
                    self.losses
                        .iter()
                        .filter_map(|(u, l)| l.get(a).map(|l| (*u as f64, f64::from(l[k]))))
                        .filter(|p| p.1.is_finite())
                        .collect()
                })
                .collect()
        };
        /// A panel: name, x axis, one line per series, the series' names (empty: one line).
        type Panel<'n> = (&'n str, &'n str, Vec<Vec<(f64, f64)>>, Vec<String>);
        let agents: Vec<String> = self.agents.to_vec();
        let mut series: Vec<Panel<'_>> = vec![
            ("success rate", "episode", vec![rolling(&xs, &success, self.window)], Vec::new()),
            ("episode length (steps)", "episode", vec![rolling(&xs, &steps, self.window)], Vec::new()),
            ("return", "episode", returns, agents.clone()),
            ("critic loss", "update", losses(0), agents.clone()),
            ("actor loss", "update", losses(1), agents),
        ];
        if let Some((names, rows)) = self.exploit {
            let lines = (0..names.len())
                .map(|k| {
                    rows.iter()
                        .filter_map(|(ep, v)| v.get(k).map(|&y| (*ep as f64, y)))
                        .filter(|p| p.1.is_finite())
                        .collect()
                })
                .collect();
            series.push((
                "exploitability",
                "measured",
                lines,
                names.iter().map(|n| (*n).to_owned()).collect(),
            ));
        }
        for ((name, x_desc, lines, labels), area) in series.iter().zip(panels.iter()) {
            let per_agent = !labels.is_empty();
            // In league training the episode curves follow the games between the learners.
            let league = self.episodes.last().is_some_and(|e| e.0 > self.episodes.len() as u64);
            let pts = lines.iter().flatten();
            let (mut x1, mut y0, mut y1) = (1.0f64, f64::INFINITY, f64::NEG_INFINITY);
            for &(x, y) in pts {
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            if !y0.is_finite() {
                (y0, y1) = (0.0, 1.0);
            }
            let pad = ((y1 - y0) * 0.05).max(1e-6);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .caption(
                    match *x_desc {
                        "update" => format!("{name} (every 10th update)"),
                        "measured" => format!("{name} on fixed starts (1 is optimal)"),
                        _ if league => format!("{name} (mean of {} learner games)", self.window),
                        _ => format!("{name} (rolling mean of {} episodes)", self.window),
                    },
                    ("sans-serif", 16),
                )
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..x1, y0 - pad..y1 + pad)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(if *x_desc == "measured" { "episode" } else { *x_desc })
                .x_labels(6)
                .x_label_formatter(&|v| format!("{v:.0}"))
                .draw()
                .map_err(e)?;
            for (a, line) in lines.iter().enumerate() {
                let colour = cluster_colour(a);
                let s =
                    chart.draw_series(LineSeries::new(line.clone(), colour.stroke_width(2))).map_err(e)?;
                if per_agent {
                    s.label(labels[a].clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
            }
            if per_agent {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.9))
                    .border_style(BLACK)
                    .draw()
                    .map_err(e)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rolling_means_stand_at_the_episodes_they_end() {
        // Every third episode (a league's games between the learners): the curve reaches the
        // last episode, not the count of games drawn.
        let xs: Vec<f64> = (1..=9).map(|k| f64::from(3 * k)).collect();
        let v: Vec<f64> = (1..=9).map(f64::from).collect();
        let r = rolling(&xs, &v, 3);
        assert_eq!(r.first(), Some(&(9.0, 2.0)));
        assert_eq!(r.last(), Some(&(27.0, 8.0)));
        assert_eq!(r.len(), 7);
    }

    #[test]
    fn draws_both_files_with_counts_in_the_legend() {
        let dir = tempfile::tempdir().unwrap();
        let (png, svg) = (dir.path().join("c.png"), dir.path().join("c.svg"));
        capture_vs_optimum(&[(3, Some(4)), (5, None), (2, Some(2))], 50, "t", "V+", &png, &svg).unwrap();
        assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("captured (2)") && text.contains("escaped (1)"), "{text}");
    }
}
