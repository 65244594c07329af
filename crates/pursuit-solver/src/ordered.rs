//! Ordered states as numbers: the one encoding of a state `(p_0, ..., p_{n-1}, e)` (every agent
//! on a free cell, the pursuers told apart) that every table over ordered states uses (the
//! best responses here, the teacher and the capacity check of `pursuit-marl`).
//!
//! With the `F` free cells of the game indexed in row-major order ([`Game::free_cells`]), a
//! state's code is its agents' cell indices as digits in base `F`, agent 0 the most significant
//! and the evader the least: `code = (((c_0 F + c_1) F + ...) F + c_e`. So `code % F` is the
//! evader's cell, and `code / F` the pursuers' part, their *pursuer code*.

use pursuit_env::{Extent, Game, Pos};

/// The ordered states of one bounded game and their codes.
#[derive(Clone, Debug)]
pub struct OrderedStates {
    /// The free cells, by index.
    cells: Vec<Pos>,
    /// `index[(z * height + y) * width + x]`: the index of a free cell, `u32::MAX` for a blocked
    /// one.
    index: Vec<u32>,
    /// The box, whose cell indices `index` is over.
    extent: Extent,
    agents: usize,
    /// `F^agents`, the number of codes.
    states: usize,
}

impl OrderedStates {
    /// The ordered states of `game`, if their number `F^(n + 1)` fits a `usize`.
    pub fn new(game: &Game) -> Option<Self> {
        let cells = game.free_cells().to_vec();
        let mut index = vec![u32::MAX; game.n_cells()];
        for (i, &p) in cells.iter().enumerate() {
            index[game.cell_index(p)?] = u32::try_from(i).ok()?;
        }
        let agents = game.n_agents();
        let states = cells.len().checked_pow(agents as u32)?;
        Some(Self { cells, index, extent: game.extent(), agents, states })
    }

    /// Free cells `F`.
    pub fn n_cells(&self) -> usize {
        self.cells.len()
    }

    /// The number of codes, `F^(n + 1)`.
    pub fn states(&self) -> usize {
        self.states
    }

    /// The free cell with index `i`.
    pub fn cell_at(&self, i: usize) -> Pos {
        self.cells[i]
    }

    /// The index of the free cell `p`, if it is one.
    pub fn cell(&self, p: Pos) -> Option<usize> {
        let i = *self.index.get(self.extent.index(p)?)?;
        (i != u32::MAX).then_some(i as usize)
    }

    /// The code of `positions` (every agent, pursuers first), if each is on a free cell.
    pub fn code(&self, positions: &[Pos]) -> Option<usize> {
        if positions.len() != self.agents {
            return None;
        }
        positions.iter().try_fold(0usize, |code, &p| Some(code * self.cells.len() + self.cell(p)?))
    }

    /// The pursuer code of `pursuers` (the first `n` digits of a state's code).
    pub fn pursuer_code(&self, pursuers: &[Pos]) -> Option<usize> {
        pursuers.iter().try_fold(0usize, |code, &p| Some(code * self.cells.len() + self.cell(p)?))
    }

    /// The positions of state `code` (pursuers, then the evader) into `out`.
    pub fn decode_into(&self, mut code: usize, out: &mut Vec<Pos>) {
        let f = self.cells.len();
        out.clear();
        out.resize(self.agents, Pos::default());
        for k in (0..self.agents).rev() {
            out[k] = self.cells[code % f];
            code /= f;
        }
    }

    /// The positions of state `code`.
    pub fn decode(&self, code: usize) -> Vec<Pos> {
        let mut out = Vec::with_capacity(self.agents);
        self.decode_into(code, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_env::{GameConfig, Rect};

    #[test]
    fn codes_and_positions_round_trip_with_agent_0_most_significant() {
        let game = GameConfig {
            width: 4,
            height: 3,
            obstacles: vec![Rect::new(0, 1, 1, 1)],
            ..GameConfig::default()
        }
        .validate()
        .unwrap();
        let o = OrderedStates::new(&game).unwrap();
        assert_eq!(o.n_cells(), 11);
        assert_eq!(o.states(), 11usize.pow(3));
        for code in 0..o.states() {
            let p = o.decode(code);
            assert_eq!(o.code(&p), Some(code));
        }
        let (a, b, e) = (Pos::new(0, 0), Pos::new(1, 0), Pos::new(3, 2));
        assert_eq!(o.code(&[a, b, e]), Some(11 + 10), "(0 F + 1) F + 10");
        assert_eq!(o.pursuer_code(&[a, b]), Some(1));
        assert_eq!(o.code(&[a, Pos::new(0, 1), e]), None, "a blocked cell");
        assert_eq!(o.code(&[a, Pos::new(4, 0), e]), None, "off the grid");
        assert_eq!(o.code(&[a, b]), None, "too few agents");
    }
}
