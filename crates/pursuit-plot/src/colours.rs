//! The colours every figure shares: agents (the report's replay uses the same) and series.

use plotters::style::RGBColor;
use pursuit_env::Game;

/// Pursuer colours in agent order (then repeating); the evader is green.
pub const PURSUER_COLOURS: [RGBColor; 6] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];
/// The evader's colour.
pub const EVADER_COLOUR: RGBColor = RGBColor(44, 160, 44);

/// The colour of agent `agent` in `game`.
pub fn agent_colour(game: &Game, agent: usize) -> RGBColor {
    if agent == game.evader() { EVADER_COLOUR } else { PURSUER_COLOURS[agent % PURSUER_COLOURS.len()] }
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
