//! Learning curves of a training run.

use crate::colours::cluster_colour;
use crate::figure::{Figure, draw_err};
use plotters::prelude::*;

/// Learning curves of a training run: rolling success rate, episode length, each agent's
/// return, and each agent's critic loss, one panel each.
pub struct LearningCurves<'a> {
    /// Caption.
    pub title: &'a str,
    /// Agent ids, for the legends.
    pub agents: &'a [String],
    /// The episodes drawn (in league training only the games between the two learners, so
    /// the numbers have gaps).
    pub episodes: &'a [EpisodePoint],
    /// Per logged update, each agent's losses.
    pub losses: &'a [LossPoint],
    /// Rolling window in episodes.
    pub window: usize,
    /// Exploitability measurements, if any (drawn as a sixth panel).
    pub exploit: Option<Measured<'a>>,
}

/// One episode of the curves.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodePoint {
    /// Its number.
    pub episode: u64,
    /// Whether the evader was caught.
    pub captured: bool,
    /// Rounds played.
    pub steps: u32,
    /// Each agent's return.
    pub returns: Vec<f32>,
}

/// The losses of every agent at one logged update.
#[derive(Clone, Debug, PartialEq)]
pub struct LossPoint {
    /// The update.
    pub update: u64,
    /// Per agent, in agent order: critic loss, actor loss.
    pub critic_actor: Vec<[f32; 2]>,
}

/// Series measured now and then in training.
#[derive(Clone, Copy, Debug)]
pub struct Measured<'a> {
    /// The series' names.
    pub names: &'a [&'a str],
    /// Per measurement, the episode and one value per series.
    pub rows: &'a [(u64, Vec<f64>)],
}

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
        let xs: Vec<f64> = self.episodes.iter().map(|e| e.episode as f64).collect();
        let success: Vec<f64> = self.episodes.iter().map(|e| f64::from(u8::from(e.captured))).collect();
        let steps: Vec<f64> = self.episodes.iter().map(|e| f64::from(e.steps)).collect();
        let returns: Vec<Vec<(f64, f64)>> = (0..self.agents.len())
            .map(|a| {
                let r: Vec<f64> = self.episodes.iter().map(|e| f64::from(e.returns[a])).collect();
                rolling(&xs, &r, self.window)
            })
            .collect();
        let losses = |k: usize| -> Vec<Vec<(f64, f64)>> {
            (0..self.agents.len())
                .map(|a| {
                    self.losses
                        .iter()
                        .filter_map(|p| p.critic_actor.get(a).map(|l| (p.update as f64, f64::from(l[k]))))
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
        if let Some(Measured { names, rows }) = self.exploit {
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
            let league = self.episodes.last().is_some_and(|e| e.episode > self.episodes.len() as u64);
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
}
