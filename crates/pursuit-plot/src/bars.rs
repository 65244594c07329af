//! Numbers over seeds as bars with their confidence intervals: one group per category (an
//! experiment), one bar per series (a quantity), the interval as a whisker, each seed's value
//! as a dot, and the paper's value, where it gives one, as a black tick.

use crate::colours::cluster_colour;
use crate::figure::{Figure, RenderError, save};
use plotters::prelude::*;
use std::path::Path;

/// One bar: the point estimate, its interval, the per-seed values, and a reference value.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bar {
    /// The estimate (the mean over seeds, say).
    pub point: f64,
    /// The interval's ends.
    pub low: f64,
    /// The interval's upper end.
    pub high: f64,
    /// Each seed's value.
    pub seeds: Vec<f64>,
    /// The paper's value, if it gives one.
    pub paper: Option<f64>,
}

/// Bars with intervals, grouped by category.
pub struct IntervalBars<'a> {
    /// The caption.
    pub title: &'a str,
    /// The y axis.
    pub y_label: &'a str,
    /// The groups' names (experiments).
    pub categories: &'a [String],
    /// The series' names (quantities), one bar per series in each group.
    pub series: &'a [String],
    /// `bars[c][s]`: category `c`, series `s`; `None` where not measured.
    pub bars: &'a [Vec<Option<Bar>>],
}

impl IntervalBars<'_> {
    /// Writes the figure to `png` and `svg`.
    pub fn save(&self, png: &Path, svg: &Path) -> Result<(), RenderError> {
        save(self, png, svg)
    }
}

impl Figure for IntervalBars<'_> {
    fn size(&self) -> (u32, u32) {
        (960, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let all = self.bars.iter().flatten().flatten();
        let top = all
            .clone()
            .flat_map(|b| [b.high, b.point].into_iter().chain(b.seeds.iter().copied()).chain(b.paper))
            .fold(0.0f64, f64::max);
        let bottom =
            all.flat_map(|b| [b.low].into_iter().chain(b.seeds.iter().copied())).fold(0.0f64, f64::min);
        let top = if top > bottom { top * 1.08 } else { bottom + 1.0 };
        let n = self.categories.len().max(1) as f64;
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(self.title, ("sans-serif", 20))
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n, bottom..top)
            .map_err(e)?;
        let names = self.categories.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(self.categories.len() * 2 + 1)
            .x_label_formatter(&|v| {
                let i = v.floor() as usize;
                if (v - v.floor() - 0.5).abs() < 1e-6 {
                    names.get(i).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc(self.y_label)
            .draw()
            .map_err(e)?;
        let k = self.series.len().max(1) as f64;
        let width = 0.8 / k;
        for (s, name) in self.series.iter().enumerate() {
            let colour = cluster_colour(s);
            let mut first = true;
            for (c, row) in self.bars.iter().enumerate() {
                let Some(bar) = row.get(s).and_then(Option::as_ref) else { continue };
                let x0 = c as f64 + 0.1 + s as f64 * width;
                let mid = x0 + width / 2.0;
                let rect = Rectangle::new(
                    [(x0 + width * 0.1, 0.0), (x0 + width * 0.9, bar.point)],
                    colour.mix(0.55).filled(),
                );
                let drawn = chart.draw_series(std::iter::once(rect)).map_err(e)?;
                if first {
                    drawn.label(name.clone()).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.mix(0.55).filled())
                    });
                    first = false;
                }
                let whisker = vec![(mid, bar.low), (mid, bar.high)];
                chart
                    .draw_series(std::iter::once(PathElement::new(whisker, BLACK.stroke_width(2))))
                    .map_err(e)?;
                for y in [bar.low, bar.high] {
                    let cap = vec![(mid - width * 0.15, y), (mid + width * 0.15, y)];
                    chart
                        .draw_series(std::iter::once(PathElement::new(cap, BLACK.stroke_width(2))))
                        .map_err(e)?;
                }
                chart
                    .draw_series(bar.seeds.iter().map(|&v| Circle::new((mid, v), 3, colour.filled())))
                    .map_err(e)?;
                if let Some(p) = bar.paper {
                    let tick = vec![(x0, p), (x0 + width, p)];
                    chart
                        .draw_series(std::iter::once(PathElement::new(tick, BLACK.stroke_width(4))))
                        .map_err(e)?;
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_whisker_per_bar_and_names_the_series() {
        let dir = tempfile::tempdir().unwrap();
        let bar = |p: f64| {
            Some(Bar {
                point: p,
                low: p - 0.1,
                high: p + 0.1,
                seeds: vec![p - 0.05, p + 0.05],
                paper: Some(0.9),
            })
        };
        let categories = vec!["E1".to_owned(), "E2".to_owned()];
        let series = vec!["vs co-trained".to_owned(), "vs greedy".to_owned()];
        let bars = vec![vec![bar(0.9), bar(0.5)], vec![bar(0.95), None]];
        let fig = IntervalBars {
            title: "t",
            y_label: "success",
            categories: &categories,
            series: &series,
            bars: &bars,
        };
        let (png, svg) = (dir.path().join("b.png"), dir.path().join("b.svg"));
        fig.save(&png, &svg).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.contains("vs co-trained") && text.contains("vs greedy") && text.contains("E2"),
            "{text}"
        );
        // Three bars drawn (one is not measured): two seed dots each.
        assert_eq!(text.matches("<circle").count(), 6);
    }
}
