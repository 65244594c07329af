//! Bit sets over the evader's cells, one *row* per pursuer placement or code: what the solver's
//! and the best responses' sweeps work on.
//!
//! A row's bits are the cells of the game's box in row-major order (bottom layer first), not
//! its free cells, so that a move is a shift of the whole row: `+1` bit for a step right,
//! `+width` for a step up, `+width * height` for a step out of the plane, `0` where a wall or an
//! obstacle stops the agent. Blocked cells' bits are never set. "Every evader move from `e`
//! lands in the row" is then a few shifted word operations per row
//! ([`Rows::all_moves_in`]) instead of a lookup per cell and move: measured on the 32 x 32
//! board's `V+`, that is what most of a sweep's time went to.

use pursuit_env::{Game, Pos};

/// The layout of the rows of one game.
#[derive(Clone, Debug)]
pub struct Rows {
    /// `u64` words per row.
    pub words: usize,
    /// `bit_of[i]`: the bit of free cell `i` (its index in the box).
    pub bit_of: Vec<u32>,
    /// `free_of[b]`: the free cell whose bit is `b`, `u32::MAX` for a blocked cell.
    pub free_of: Vec<u32>,
    /// The free cells as a row.
    pub free: Vec<u64>,
    /// Per evader move, the cells grouped by how far along the row the move takes them:
    /// `(d, mask)`, every cell in `mask` going `d` bits (a wall's stop included, `d = 0`).
    shifts: Vec<Vec<(isize, Vec<u64>)>>,
}

#[inline]
fn set(row: &mut [u64], b: usize) {
    row[b / 64] |= 1 << (b % 64);
}

/// Whether bit `b` of `row` is set.
#[inline]
pub fn bit(row: &[u64], b: usize) -> bool {
    row[b / 64] >> (b % 64) & 1 == 1
}

/// The 64 bits of `row` from bit `start` on (bits outside the row read as 0).
#[inline]
fn bits_from(row: &[u64], start: isize) -> u64 {
    let word = |w: isize| if (0..row.len() as isize).contains(&w) { row[w as usize] } else { 0 };
    let (w, off) = (start.div_euclid(64), start.rem_euclid(64) as u32);
    if off == 0 { word(w) } else { word(w) >> off | word(w + 1) << (64 - off) }
}

impl Rows {
    /// The rows of `game`, whose free cells are `cells` (in the game's order), with
    /// `evader_dest(i, m)` the free cell the evader's move `m` takes it to from free cell `i`.
    pub fn new(game: &Game, cells: &[Pos], evader_dest: impl Fn(usize, usize) -> usize) -> Self {
        let words = game.n_cells().div_ceil(64);
        let bit_of: Vec<u32> =
            cells.iter().map(|&p| game.cell_index(p).expect("a free cell is in the box") as u32).collect();
        let mut free_of = vec![u32::MAX; game.n_cells()];
        let mut free = vec![0u64; words];
        for (i, &b) in bit_of.iter().enumerate() {
            free_of[b as usize] = i as u32;
            set(&mut free, b as usize);
        }
        let shifts = (0..game.n_moves())
            .map(|m| {
                let mut groups: Vec<(isize, Vec<u64>)> = Vec::new();
                for (i, &b) in bit_of.iter().enumerate() {
                    let d = bit_of[evader_dest(i, m)] as isize - b as isize;
                    let at = groups.iter().position(|g| g.0 == d).unwrap_or_else(|| {
                        groups.push((d, vec![0u64; words]));
                        groups.len() - 1
                    });
                    set(&mut groups[at].1, b as usize);
                }
                groups
            })
            .collect();
        Self { words, bit_of, free_of, free, shifts }
    }

    /// Whether free cell `i` is in `row`.
    #[inline]
    pub fn has(&self, row: &[u64], i: usize) -> bool {
        bit(row, self.bit_of[i] as usize)
    }

    /// Puts free cell `i` in `row`.
    #[inline]
    pub fn put(&self, row: &mut [u64], i: usize) {
        set(row, self.bit_of[i] as usize);
    }

    /// `out` = the free cells every evader move from which lands in `row`.
    pub fn all_moves_in(&self, row: &[u64], out: &mut [u64]) {
        out.copy_from_slice(&self.free);
        for groups in &self.shifts {
            for (j, o) in out.iter_mut().enumerate() {
                let mut any = 0u64;
                for (d, mask) in groups {
                    any |= bits_from(row, (j * 64) as isize + d) & mask[j];
                }
                *o &= any;
            }
        }
    }

    /// Calls `f(i)` for every free cell `i` in `row`, in order.
    #[inline]
    pub fn for_each(&self, row: &[u64], mut f: impl FnMut(usize)) {
        for (j, &w) in row.iter().enumerate() {
            let mut w = w;
            while w != 0 {
                f(self.free_of[j * 64 + w.trailing_zeros() as usize] as usize);
                w &= w - 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_env::{GameConfig, Rect};

    #[test]
    fn all_moves_in_is_the_lookup_per_cell_and_move() {
        for config in [
            GameConfig {
                width: 7,
                height: 5,
                obstacles: vec![Rect::new(1, 1, 2, 2)],
                ..GameConfig::default()
            },
            GameConfig { width: 11, height: 9, evader_speed: 2, ..GameConfig::default() },
            GameConfig { width: 4, height: 3, depth: 5, ..GameConfig::default() },
        ] {
            let game = config.validate().unwrap();
            let cells = game.free_cells().to_vec();
            let index = |p: Pos| cells.iter().position(|&c| c == p).unwrap();
            let dest = |i: usize, m: usize| index(game.moved_agent(game.evader(), cells[i], game.moves()[m]));
            let rows = Rows::new(&game, &cells, dest);
            let mut state = 0x9e37_79b9_7f4a_7c15u64;
            for _ in 0..50 {
                let mut row = vec![0u64; rows.words];
                for i in 0..cells.len() {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    if state >> 33 & 3 != 0 {
                        rows.put(&mut row, i);
                    }
                }
                let mut out = vec![0u64; rows.words];
                rows.all_moves_in(&row, &mut out);
                for i in 0..cells.len() {
                    let want = (0..game.n_moves()).all(|m| rows.has(&row, dest(i, m)));
                    assert_eq!(rows.has(&out, i), want, "cell {}", cells[i]);
                }
                let mut listed = Vec::new();
                rows.for_each(&out, |i| listed.push(i));
                assert_eq!(listed, (0..cells.len()).filter(|&i| rows.has(&out, i)).collect::<Vec<_>>());
            }
        }
    }
}
