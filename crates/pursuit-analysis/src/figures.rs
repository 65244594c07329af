//! The analysis figures: the cooperative heatmap (Fig. 6), the elbow (Fig. 7), the t-SNE
//! scatter (Fig. 8), the strategies' panels (Fig. 9) and annotated games (Figs. 10-13).

use plotters::prelude::*;
use pursuit_plot::colours::cluster_colour;
use pursuit_plot::figure::{Figure, draw_err};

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
                pursuit_plot::render::draw(&cell, self.game, record, caption, false)?;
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
        pursuit_plot::render::draw(&top, self.game, self.record, self.title, true)?;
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
        let pairs = crate::labels::pursuer_pairs(self.game.n_pursuers());
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let coop = self.labels.coop.iter().map(|c| c[p].unwrap_or("-").replace(' ', "_")).collect();
            let head = if pairs.len() == 1 {
                "cooperative:".to_owned()
            } else {
                format!("cooperative, {} and {}:", self.game.agent_id(a), self.game.agent_id(b))
            };
            out.extend(wrap(head, coop));
        }
        out
    }
}
