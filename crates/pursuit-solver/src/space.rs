//! The finite state space of a bounded game: free cells, pursuer placements up to
//! interchangeability, and the move tables every sweep of the solver reads.

use crate::SolveError;
use crate::rows::Rows;
use crate::symmetry::Symmetries;
use pursuit_env::{Boundary, Extent, Game, Move, Pos};
use rayon::prelude::*;

/// Binomial coefficient `C(n, k)` (0 when `k > n`), saturating.
fn binom(n: u64, k: u64) -> u64 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut r: u64 = 1;
    for i in 0..k {
        r = r.saturating_mul(n - i) / (i + 1);
    }
    r
}

/// The most pursuer placements the solver accepts (tables grow with them).
pub const MAX_PLACEMENTS: u64 = 1 << 22;

/// The state space: a state is a *placement* of the pursuers (a multiset of free cells, since
/// pursuers are interchangeable and the values do not depend on their order) and the evader's
/// free cell.
///
/// The tables hold one placement of each orbit of the board's symmetries ([`Symmetries`]):
/// its *representative*, the one of least rank. A state `(P, e)` has the values of
/// `(g P, g e)`, where `g` takes `P` to its representative ([`Space::canonical`]). So a
/// square's tables are about an eighth, a cube's a 48th, of one entry per placement.
#[derive(Clone, Debug)]
pub struct Space {
    /// Free cells in row-major order, bottom layer first; cells are referred to by their index
    /// here.
    pub cells: Vec<Pos>,
    /// `cell_of[game.cell_index(p)]`: index of a free cell, `u16::MAX` for a blocked one.
    cell_of: Vec<u16>,
    /// The box, whose cell indices `cell_of` is over.
    extent: Extent,
    /// The game's moves: five in 2-D, seven in 3-D.
    pub moves: &'static [Move],
    /// Number of pursuers.
    pub n: usize,
    /// Number of placements, `C(cells + n - 1, n)`.
    pub placements: usize,
    /// The board's symmetries the tables use.
    pub symmetries: Symmetries,
    /// `reps[r]`: the placement (rank) of representative `r`, in increasing rank.
    pub reps: Vec<u32>,
    /// `rep_of[p] = r * 64 + g`: placement `p`'s representative `r`, and the symmetry `g` that
    /// takes `p` to it.
    rep_of: Vec<u32>,
    /// `u64` words per bit set over the evader's cells ([`Rows`]).
    pub words: usize,
    /// The layout of those bit sets: one bit per cell of the box.
    pub rows: Rows,
    /// `evader_dest[e * n_moves + m]`: the evader's cell after move `m` from cell `e`.
    pub evader_dest: Vec<u16>,
    /// What one joint pursuer move can reach from each representative, in CSR form
    /// (`succ[succ_start[r]..succ_start[r + 1]]`): the distinct placements, each as its
    /// representative and the symmetry that takes it there, `q * 64 + g`.
    pub succ_start: Vec<u32>,
    /// See `succ_start`.
    pub succ: Vec<u32>,
    /// `captured[r * words..]`: the row of the cells within the capture radius of some pursuer
    /// of representative `r`.
    pub captured: Vec<u64>,
}

impl Space {
    /// Builds the space of `game`, its tables over the board's symmetries. Needs a bounded grid.
    pub fn new(game: &Game) -> Result<Self, SolveError> {
        Self::with_symmetries(game, Symmetries::of(game))
    }

    /// Builds the space of `game` with tables over `symmetries` (of the game:
    /// [`Symmetries::of`], or [`Symmetries::identity`] for one entry per placement).
    pub fn with_symmetries(game: &Game, symmetries: Symmetries) -> Result<Self, SolveError> {
        if game.config().boundary != Boundary::Bounded {
            return Err(SolveError::Unbounded(game.config().boundary));
        }
        let cells: Vec<Pos> = game.free_cells().to_vec();
        let n = game.n_pursuers();
        let f = cells.len();
        let placements = binom((f + n - 1) as u64, n as u64);
        if placements > MAX_PLACEMENTS {
            return Err(SolveError::TooLarge { placements, limit: MAX_PLACEMENTS });
        }
        if f >= usize::from(u16::MAX) {
            // Cells are indexed by u16, with u16::MAX marking blocked cells.
            return Err(SolveError::TooManyCells { cells: f, limit: usize::from(u16::MAX) - 1 });
        }
        let moves = game.moves();
        let g = symmetries.count();
        pursuit_io::limits::check_memory(
            format!(
                "solving this game exactly ({n} pursuers on {f} free cells: {placements} placements, {g} symmetries)"
            ),
            Self::memory_bytes(placements, f, game.n_cells(), n, moves.len(), g),
            "solve a smaller grid or fewer pursuers",
        )?;
        let placements = placements as usize;
        let mut cell_of = vec![u16::MAX; game.n_cells()];
        for (i, &p) in cells.iter().enumerate() {
            cell_of[game.cell_index(p).expect("a free cell is in the box")] = i as u16;
        }
        let mut space = Space {
            cells,
            cell_of,
            extent: game.extent(),
            moves,
            n,
            placements,
            symmetries,
            reps: Vec::new(),
            rep_of: Vec::new(),
            words: 0,
            rows: Rows::new(game, &[], |_, _| 0),
            evader_dest: Vec::new(),
            succ_start: Vec::new(),
            succ: Vec::new(),
            captured: Vec::new(),
        };
        let ev = game.evader();
        space.evader_dest = (0..f)
            .flat_map(|e| moves.iter().map(move |&m| (e, m)))
            .map(|(e, m)| space.cell(game.moved_agent(ev, space.cells[e], m)))
            .collect();
        let k_moves = moves.len();
        space.rows = Rows::new(game, &space.cells, |e, m| space.evader_dest[e * k_moves + m] as usize);
        space.words = space.rows.words;
        space.representatives();

        // Successors and capture sets, representative by representative. A placement is a
        // multiset of cells (pursuers are interchangeable), so member `k` moves as pursuer `k`
        // would: that needs every pursuer to move alike, which the rules give (one
        // `game.pursuer_speed` for all; SPEC section 1). A rule that gave pursuers their own
        // speeds would have to drop the interchangeability.
        assert!(
            (0..n).all(|k| game.speed(k) == game.speed(0)),
            "the solver's placements need pursuers that all move alike"
        );
        let joint = k_moves.pow(n as u32);
        let w = space.words;
        let per_rep: Vec<(Vec<u32>, Vec<u64>)> = space
            .reps
            .par_iter()
            .map(|&p| {
                let mut members = vec![0u16; n];
                let mut next = vec![0u16; n];
                space.unrank(p as usize, &mut members);
                let mut list = Vec::with_capacity(joint);
                for j in 0..joint {
                    let mut code = j;
                    for (k, &c) in members.iter().enumerate() {
                        let m = moves[code % k_moves];
                        code /= k_moves;
                        next[k] = space.cell(game.moved_agent(k, space.cells[c as usize], m));
                    }
                    list.push(space.rep_of[space.rank_unsorted(&mut next)]);
                }
                list.sort_unstable();
                list.dedup();
                let mut bits = vec![0u64; w];
                for e in 0..f {
                    if members.iter().any(|&c| game.within_capture(space.cells[c as usize], space.cells[e])) {
                        space.rows.put(&mut bits, e);
                    }
                }
                (list, bits)
            })
            .collect();
        space.succ_start.reserve(space.reps.len() + 1);
        space.captured.reserve(space.reps.len() * w);
        for (list, bits) in per_rep {
            space.succ_start.push(space.succ.len() as u32);
            space.succ.extend_from_slice(&list);
            space.captured.extend_from_slice(&bits);
        }
        space.succ_start.push(space.succ.len() as u32);
        Ok(space)
    }

    /// Finds each placement's representative: the image of least rank under the symmetries.
    fn representatives(&mut self) {
        let n = self.n;
        let best: Vec<(u32, u8)> = (0..self.placements)
            .into_par_iter()
            .map(|p| {
                let mut members = vec![0u16; n];
                let mut image = vec![0u16; n];
                self.unrank(p, &mut members);
                let mut best = (p as u32, 0u8);
                for (g, map) in self.symmetries.maps.iter().enumerate().skip(1) {
                    for (i, &c) in image.iter_mut().zip(&members) {
                        *i = map[c as usize];
                    }
                    let r = self.rank_unsorted(&mut image) as u32;
                    if r < best.0 {
                        best = (r, g as u8);
                    }
                }
                best
            })
            .collect();
        let mut index = vec![u32::MAX; self.placements];
        for (p, &(r, _)) in best.iter().enumerate() {
            if r as usize == p {
                index[p] = self.reps.len() as u32;
                self.reps.push(p as u32);
            }
        }
        self.rep_of = best.iter().map(|&(r, g)| index[r as usize] * 64 + u32::from(g)).collect();
    }

    /// The representative of placement `p` and the symmetry that takes `p` to it: the state
    /// `(p, e)` is tabulated as `(r, maps[g][e])`.
    #[inline]
    pub fn canonical(&self, p: usize) -> (usize, usize) {
        let rg = self.rep_of[p];
        ((rg / 64) as usize, (rg % 64) as usize)
    }

    /// The index in the value tables (`r * n_cells + e'`) of the state of placement `p` and
    /// evader cell `e`.
    #[inline]
    pub fn table_index(&self, p: usize, e: usize) -> usize {
        let (r, g) = self.canonical(p);
        r * self.cells.len() + self.symmetries.maps[g][e] as usize
    }

    /// The bytes solving `game` takes ([`Space::memory_bytes`]), without building anything.
    pub fn estimate_bytes(game: &Game) -> u64 {
        let (f, n) = (game.free_cells().len(), game.n_pursuers());
        let g = Symmetries::of(game).count();
        Self::memory_bytes(binom((f + n - 1) as u64, n as u64), f, game.n_cells(), n, game.n_moves(), g)
    }

    /// An estimate (from above) of the bytes a solve takes, for `n` pursuers with `moves`
    /// moves each on `cells` free cells of a box of `box_cells` (the rows' bits), with
    /// `symmetries` symmetries: the representatives (`placements / symmetries`, plus those an
    /// orbit of fewer images adds: from above, twice as many) with their capture sets and
    /// successor lists, each placement's representative, both value tables, and the work rows
    /// of a sweep (two, and the images of one under every symmetry).
    pub fn memory_bytes(
        placements: u64,
        cells: usize,
        box_cells: usize,
        n: usize,
        moves: usize,
        symmetries: usize,
    ) -> u64 {
        let (p, f, g) = (placements, cells as u64, symmetries.max(1) as u64);
        let reps = if g == 1 { p } else { p.div_ceil(g).saturating_mul(2).min(p) };
        let words = (box_cells as u64).div_ceil(64);
        let joint = (moves as u64).saturating_pow(n as u32).min(p);
        let space = reps.saturating_mul(8 * words + 4 * joint + 4).saturating_add(p.saturating_mul(4 + 8));
        let values = reps.saturating_mul(f).saturating_mul(2 * 2);
        let work = reps.saturating_mul(words).saturating_mul((2 + g) * 8);
        space.saturating_add(values).saturating_add(work)
    }

    /// Number of free cells.
    pub fn n_cells(&self) -> usize {
        self.cells.len()
    }

    /// The index of the free cell `p`.
    ///
    /// # Panics
    /// If `p` is not a free cell of the grid.
    pub fn cell(&self, p: Pos) -> u16 {
        let c = self.try_cell(p);
        assert!(c.is_some(), "{p} is not a free cell");
        c.unwrap_or(u16::MAX)
    }

    /// The index of the free cell `p`, if it is one.
    pub fn try_cell(&self, p: Pos) -> Option<u16> {
        self.extent.index(p).map(|i| self.cell_of[i]).filter(|&c| c != u16::MAX)
    }

    /// The number of moves each agent has: five in 2-D, seven in 3-D.
    #[inline]
    pub fn n_moves(&self) -> usize {
        self.moves.len()
    }

    /// The placement index of pursuer cells in any order (sorted in place).
    ///
    /// Placements are ranked in the combinatorial number system: the sorted cells
    /// `c_1 <= ... <= c_n` become the distinct `d_i = c_i + i`, ranked `sum C(d_i, i + 1)`.
    pub fn rank_unsorted(&self, members: &mut [u16]) -> usize {
        members.sort_unstable();
        members.iter().enumerate().map(|(i, &c)| binom(u64::from(c) + i as u64, i as u64 + 1) as usize).sum()
    }

    /// The sorted pursuer cells of placement `rank`.
    pub fn unrank(&self, mut rank: usize, members: &mut [u16]) {
        for i in (0..self.n).rev() {
            // The largest d with C(d, i + 1) <= rank.
            let k = i as u64 + 1;
            let mut d = i as u64;
            while binom(d + 1, k) as usize <= rank {
                d += 1;
            }
            rank -= binom(d, k) as usize;
            members[i] = (d - i as u64) as u16;
        }
    }

    /// The placement index and evader cell of a state given as positions (pursuers, then the
    /// evader), or `None` if some agent is not on a free cell.
    pub fn state_of(&self, positions: &[Pos]) -> Option<(usize, u16)> {
        let mut members: Vec<u16> =
            positions[..self.n].iter().map(|&p| self.try_cell(p)).collect::<Option<_>>()?;
        let e = self.try_cell(positions[self.n])?;
        Some((self.rank_unsorted(&mut members), e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_env::GameConfig;

    #[test]
    fn ranks_are_a_bijection() {
        for n in 1..=3u32 {
            let game =
                GameConfig { width: 4, height: 3, n_pursuers: n, capture_radius: 0, ..GameConfig::default() }
                    .validate()
                    .unwrap();
            let space = Space::new(&game).unwrap();
            assert_eq!(space.placements as u64, binom(12 + u64::from(n) - 1, u64::from(n)));
            let mut m = vec![0u16; n as usize];
            for r in 0..space.placements {
                space.unrank(r, &mut m);
                assert!(m.windows(2).all(|w| w[0] <= w[1]));
                assert_eq!(space.rank_unsorted(&mut m.clone()), r);
            }
        }
    }
}
