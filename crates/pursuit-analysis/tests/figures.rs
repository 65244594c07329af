//! The analysis figures checked for what they show: the elements of their SVG (one mark per
//! point, the knee where the elbow bends, every count of the heatmap) and the size of their PNG.

use plotters::style::RGBColor;
use pursuit_analysis::analysis::{AnalysisConfig, analyze};
use pursuit_env::Valid;
use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::{GameConfig, simulate};
use pursuit_plot::inspect::{elements, number as get, png_size};

#[test]
fn the_analysis_figures_show_its_numbers() {
    let g =
        GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap();
    let set = simulate(&g, &GreedyPursuers, &GreedyEvader, 150, 8, &|| {});
    let config = Valid::new(AnalysisConfig { restarts: 3, ..AnalysisConfig::default() }).unwrap();
    let a = analyze(&g, &set, &config);
    let c = a.clustering.as_ref().expect("clustered");
    let dir = tempfile::tempdir().unwrap();
    pursuit_analysis::outputs::write_report(dir.path(), &g, &set, &a, &config, "test").unwrap();
    let figs = dir.path().join("figures");
    let svg = |name: &str| std::fs::read_to_string(figs.join(format!("{name}.svg"))).unwrap();
    for (name, size) in [("coop_heatmap", (860, 800)), ("elbow", (760, 560)), ("tsne", (820, 720))] {
        assert_eq!(png_size(&figs.join(format!("{name}.png"))), size, "{name}.png");
        let text = svg(name);
        assert!(text.contains(&format!("width=\"{}\" height=\"{}\"", size.0, size.1)), "{name}.svg size");
    }

    // The elbow: a disc per K, higher for a larger SSE, and the knee's ring on the chosen K.
    let text = svg("elbow");
    let RGBColor(r, gr, b) = pursuit_plot::colours::cluster_colour(0);
    let discs = elements(&text, "circle", "fill", &format!("#{r:02X}{gr:02X}{b:02X}"));
    let discs: Vec<(f64, f64)> =
        discs.iter().filter(|d| get(d, "r") == 4.0).map(|d| (get(d, "cx"), get(d, "cy"))).collect();
    assert_eq!(discs.len(), c.ks.len(), "a disc per K");
    for i in 0..discs.len() {
        assert!(i == 0 || discs[i].0 > discs[i - 1].0, "K from left to right");
        for j in 0..discs.len() {
            if c.sse[i] > c.sse[j] * 1.01 {
                assert!(discs[i].1 < discs[j].1, "SSE {} drawn below SSE {}", c.sse[i], c.sse[j]);
            }
        }
    }
    let ring = elements(&text, "circle", "r", "10");
    let knee = c.knee.expect("a knee");
    let at = c.ks.iter().position(|&k| k == knee).unwrap();
    assert_eq!(ring.len(), 1);
    assert!(
        (get(&ring[0], "cx") - discs[at].0).abs() < 1.0 && (get(&ring[0], "cy") - discs[at].1).abs() < 1.0
    );

    // t-SNE: a disc per embedded inlier, in its cluster's colour.
    let text = svg("tsne");
    for k in 0..c.k {
        let RGBColor(r, gr, b) = pursuit_plot::colours::cluster_colour(k);
        let drawn = elements(&text, "circle", "fill", &format!("#{r:02X}{gr:02X}{b:02X}"))
            .iter()
            .filter(|d| get(d, "r") == 3.0)
            .count();
        let want = (0..c.games.len())
            .filter(|&i| c.labels[i] == k && !c.outliers[i] && c.tsne[[i, 0]].is_finite())
            .count();
        assert_eq!(drawn, want, "cluster {k}");
    }

    // The cooperative heatmap: every cell's count and share, as text.
    let text = svg("coop_heatmap");
    let total: u64 =
        (0..6).flat_map(|i| (i..6).map(move |j| (i, j))).map(|(i, j)| a.coop[0].table[i][j]).sum();
    for i in 0..6 {
        for j in 0..6 {
            let n = a.coop[0].table[i][j];
            let cell = format!("{n} ({:.1}%)", 100.0 * n as f64 / total as f64);
            assert!(text.contains(&format!(">\n{cell}\n</text>")), "no cell '{cell}'");
        }
    }
}
