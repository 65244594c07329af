//! A game drawn into pixels for `render_mode="rgb_array"`: the figure `pursuit render` writes
//! (`pursuit_plot::render::GameFigure`), drawn into an RGB buffer instead of a file.

use pursuit_env::{Game, GameRecord};
use pursuit_plot::figure::Figure;
use pursuit_plot::render::GameFigure;

/// `record` of `game` drawn with `title`: `(height, width)` and the row-major RGB pixels.
pub fn rgb(game: &Game, record: &GameRecord, title: &str) -> Result<((usize, usize), Vec<u8>), String> {
    let figure = GameFigure { game, record, title };
    let (w, h) = figure.size();
    Ok(((h as usize, w as usize), pursuit_plot::figure::pixels(&figure)?))
}
