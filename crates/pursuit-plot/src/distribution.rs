//! How a whole-number quantity is distributed in several sets, as grouped bars: one group per
//! value, one bar per set, each bar the share of its set's items with that value (so sets of
//! different sizes compare). The report draws the exact capture time V+ of a 3-D game's test
//! starts beside the 2-D game's with it.

use crate::colours::cluster_colour;
use crate::figure::{Figure, RenderError, save};
use plotters::prelude::*;
use std::path::Path;

/// Grouped bars of shares.
pub struct Distributions<'a> {
    /// The caption.
    pub title: &'a str,
    /// The x axis: what the values are.
    pub x_label: &'a str,
    /// Each set: its name and its items' values.
    pub sets: &'a [(String, Vec<u32>)],
}

impl Distributions<'_> {
    /// Writes the figure to `png` and `svg`.
    pub fn save(&self, png: &Path, svg: &Path) -> Result<(), RenderError> {
        save(self, png, svg)
    }

    /// Per set, the share of its items with each value `0..=max` (empty sets give zeros).
    pub fn shares(&self) -> (u32, Vec<Vec<f64>>) {
        let max = self.sets.iter().flat_map(|(_, v)| v.iter().copied()).max().unwrap_or(0);
        let shares = self
            .sets
            .iter()
            .map(|(_, values)| {
                let mut counts = vec![0usize; max as usize + 1];
                for &v in values {
                    counts[v as usize] += 1;
                }
                let n = values.len().max(1) as f64;
                counts.into_iter().map(|c| c as f64 / n).collect()
            })
            .collect();
        (max, shares)
    }
}

impl Figure for Distributions<'_> {
    fn size(&self) -> (u32, u32) {
        (960, 520)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (max, shares) = self.shares();
        let top = shares.iter().flatten().copied().fold(0.0f64, f64::max).max(0.01) * 1.4;
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(self.title, ("sans-serif", 20))
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(-0.5..f64::from(max) + 0.5, 0.0..top)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .x_labels((max as usize + 1).min(40))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{:.0}%", 100.0 * v))
            .x_desc(self.x_label)
            .y_desc("share")
            .draw()
            .map_err(e)?;
        let n = self.sets.len().max(1) as f64;
        let width = 0.8 / n;
        for (s, ((name, _), share)) in self.sets.iter().zip(&shares).enumerate() {
            let colour = cluster_colour(s);
            let left = -0.4 + width * s as f64;
            chart
                .draw_series(share.iter().enumerate().filter(|(_, v)| **v > 0.0).map(|(v, &h)| {
                    let x = v as f64 + left;
                    Rectangle::new([(x, 0.0), (x + width * 0.92, h)], colour.filled())
                }))
                .map_err(e)?
                .label(name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(e)?;
        Ok(())
    }
}
