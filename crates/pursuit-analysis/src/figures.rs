//! Figures of measured results.

use crate::figure::{Figure, RenderError, save};
use plotters::prelude::*;
use std::path::Path;

/// Capture time of a pursuer team against its best-response evader versus the exact optimum
/// `V+` from the same start: one point per start (jittered so repeats show), the line `y = x`
/// (optimal play), and starts where the evader escaped drawn at `max_steps + 2`.
pub fn capture_vs_optimum(
    points: &[(u16, Option<u32>)],
    max_steps: u32,
    title: &str,
    png: &Path,
    svg: &Path,
) -> Result<(), RenderError> {
    save(&CaptureVsOptimum { points, max_steps, title }, png, svg)
}

struct CaptureVsOptimum<'a> {
    points: &'a [(u16, Option<u32>)],
    max_steps: u32,
    title: &'a str,
}

impl Figure for CaptureVsOptimum<'_> {
    fn size(&self) -> (u32, u32) {
        (720, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        draw_capture(root, self.points, self.max_steps, self.title)
    }
}

fn draw_capture<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    points: &[(u16, Option<u32>)],
    max_steps: u32,
    title: &str,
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
        .x_desc("V+ from the start (optimal capture time)")
        .y_desc("capture time against the best response")
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, 0.0), (x_top.min(top), x_top.min(top))],
            BLACK.stroke_width(2),
        ))
        .map_err(e)?
        .label("optimal (y = V+)")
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_both_files_with_counts_in_the_legend() {
        let dir = tempfile::tempdir().unwrap();
        let (png, svg) = (dir.path().join("c.png"), dir.path().join("c.svg"));
        capture_vs_optimum(&[(3, Some(4)), (5, None), (2, Some(2))], 50, "t", &png, &svg).unwrap();
        assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("captured (2)") && text.contains("escaped (1)"), "{text}");
    }
}
