//! The board's symmetries: the maps of the grid onto itself that keep the game's rules, so that
//! a state and its image have the same values and the solver need tabulate only one state of
//! each orbit.
//!
//! The candidates are the signed permutations of the axes that map the box onto itself (an axis
//! goes to one of the same length): the square's 8, a rectangle's 4, the cube's 48, a 2 x 2 x 4
//! box's 16. A candidate is kept only if the game's own moves commute with it, checked cell by
//! cell and agent by agent: every agent's cells one move away from `g(c)` are the images of
//! those from `c`, and capture is kept (`within_capture(g a, g b) = within_capture(a, b)`).
//! So obstacles keep only the symmetries their layout has, and a rule that broke a symmetry
//! would drop it rather than give wrong values.

use pursuit_env::{Game, Pos};

/// One signed permutation of the axes: output axis `k` takes input axis `perm[k]`, mirrored
/// if `flip[k]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Signed {
    perm: [usize; 3],
    flip: [bool; 3],
}

impl Signed {
    fn apply(&self, p: Pos, size: [i32; 3]) -> Pos {
        let c = [p.x, p.y, p.z];
        let at = |k: usize| {
            let v = c[self.perm[k]];
            if self.flip[k] { size[k] - 1 - v } else { v }
        };
        Pos::new3(at(0), at(1), at(2))
    }
}

/// The symmetries of one game, as maps of its free cells (by index, [`Game::free_cells`]
/// order). The identity is the first.
#[derive(Clone, Debug)]
pub struct Symmetries {
    /// `maps[g][i]`: the free cell that symmetry `g` takes free cell `i` to.
    pub maps: Vec<Vec<u16>>,
    /// `inverse[g][i]`: the free cell that `g` takes to `i`.
    pub inverse: Vec<Vec<u16>>,
}

impl Symmetries {
    /// Only the identity: tables over every state.
    pub fn identity(game: &Game) -> Self {
        let id: Vec<u16> = (0..game.free_cells().len() as u16).collect();
        Self { maps: vec![id.clone()], inverse: vec![id] }
    }

    /// Every symmetry of `game`'s box that its rules keep (a game with an open boundary, which
    /// the solver does not tabulate, has only the identity here).
    pub fn of(game: &Game) -> Self {
        if game.config().boundary != pursuit_env::Boundary::Bounded {
            return Self::identity(game);
        }
        let cells = game.free_cells();
        let size = [game.width(), game.height(), game.depth()];
        let dims = game.dims();
        let index = |p: Pos| game.cell_index(p).filter(|_| game.is_free(p));
        let mut by_box = vec![u16::MAX; game.n_cells()];
        for (i, &c) in cells.iter().enumerate() {
            by_box[game.cell_index(c).expect("a free cell is in the box")] = i as u16;
        }
        let mut out = Self { maps: Vec::new(), inverse: Vec::new() };
        for perm in permutations(dims) {
            if (0..3).any(|k| size[perm[k]] != size[k]) {
                continue;
            }
            for flips in 0..1u8 << dims {
                let g = Signed { perm, flip: [flips & 1 != 0, flips & 2 != 0, flips & 4 != 0] };
                let map: Option<Vec<u16>> =
                    cells.iter().map(|&c| index(g.apply(c, size)).map(|b| by_box[b])).collect();
                let Some(map) = map else { continue };
                if keeps_the_rules(game, &map, &by_box) {
                    let mut inverse = vec![0u16; map.len()];
                    for (i, &j) in map.iter().enumerate() {
                        inverse[j as usize] = i as u16;
                    }
                    out.maps.push(map);
                    out.inverse.push(inverse);
                }
            }
        }
        debug_assert!(out.maps[0].iter().enumerate().all(|(i, &j)| i == j as usize), "the identity first");
        out
    }

    /// Their number (at least 1: the identity).
    pub fn count(&self) -> usize {
        self.maps.len()
    }

    /// Whether there is none but the identity.
    pub fn is_trivial(&self) -> bool {
        self.maps.len() == 1
    }
}

/// The permutations of the first `dims` axes (the others fixed), the identity first.
fn permutations(dims: usize) -> Vec<[usize; 3]> {
    let all = [[0, 1, 2], [1, 0, 2], [0, 2, 1], [2, 1, 0], [1, 2, 0], [2, 0, 1]];
    all.into_iter().filter(|p| (dims..3).all(|k| p[k] == k)).collect()
}

/// Whether the cell map `map` commutes with every agent's moves and keeps capture (`by_box`:
/// the free cell at each index of the box).
fn keeps_the_rules(game: &Game, map: &[u16], by_box: &[u16]) -> bool {
    let cells = game.free_cells();
    let at = |p: Pos| by_box[game.cell_index(p).expect("moves end in the box")];
    let near = |k: usize, c: Pos| -> Vec<u16> {
        let mut d: Vec<u16> = game.moves().iter().map(|&m| at(game.moved_agent(k, c, m))).collect();
        d.sort_unstable();
        d.dedup();
        d
    };
    for k in 0..game.n_agents() {
        for (i, &c) in cells.iter().enumerate() {
            let mut image: Vec<u16> = near(k, c).into_iter().map(|j| map[j as usize]).collect();
            image.sort_unstable();
            if image != near(k, cells[map[i] as usize]) {
                return false;
            }
        }
    }
    cells.iter().enumerate().all(|(i, &a)| {
        cells.iter().enumerate().all(|(j, &b)| {
            game.within_capture(a, b) == game.within_capture(cells[map[i] as usize], cells[map[j] as usize])
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_env::{GameConfig, Rect};

    fn count(config: GameConfig) -> usize {
        Symmetries::of(&config.validate().unwrap()).count()
    }

    #[test]
    fn boards_have_the_symmetries_their_shape_and_obstacles_share() {
        let base = GameConfig { capture_radius: 1, ..GameConfig::default() };
        assert_eq!(count(GameConfig { width: 6, height: 6, ..base.clone() }), 8, "the square");
        assert_eq!(count(GameConfig { width: 7, height: 5, ..base.clone() }), 4, "a rectangle");
        assert_eq!(count(GameConfig { width: 4, height: 4, depth: 4, ..base.clone() }), 48, "the cube");
        assert_eq!(count(GameConfig { width: 2, height: 2, depth: 4, ..base.clone() }), 16, "a square prism");
        // Four blocks near the corners keep the square's 8; one block off the diagonal keeps
        // only the mirror that maps it onto itself; one in a corner keeps the diagonal mirror.
        let central = [(1, 1), (8, 1), (1, 8), (8, 8)].map(|(x, y)| Rect::new(x, y, 1, 1)).to_vec();
        assert_eq!(count(GameConfig { obstacles: central, ..base.clone() }), 8);
        let off = vec![Rect::new(1, 4, 1, 2)];
        assert_eq!(count(GameConfig { obstacles: off, ..base.clone() }), 2);
        let corner = vec![Rect::new(0, 0, 1, 1)];
        assert_eq!(count(GameConfig { obstacles: corner, ..base.clone() }), 2);
        let skew = vec![Rect::new(0, 0, 1, 1), Rect::new(3, 0, 1, 1)];
        assert_eq!(count(GameConfig { obstacles: skew, ..base }), 1, "none but the identity");
    }

    #[test]
    fn every_symmetry_is_a_bijection_with_its_inverse() {
        let game = GameConfig { width: 5, height: 5, depth: 5, ..GameConfig::default() }.validate().unwrap();
        let s = Symmetries::of(&game);
        for (m, inv) in s.maps.iter().zip(&s.inverse) {
            for i in 0..m.len() {
                assert_eq!(inv[m[i] as usize] as usize, i);
            }
        }
    }
}
