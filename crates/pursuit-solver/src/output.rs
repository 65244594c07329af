//! Writing a solution: `values.csv` (grids up to 8 x 8, 3-D up to 64 cells), `values.bin` (any
//! size) and `summary.json`, into a folder written atomically.
//!
//! `values.csv` has one row per ordered state with every agent on a free cell:
//! `p1x,p1y,...,pnx,pny,ex,ey,v_upper,v_lower` (3-D: `p1x,p1y,p1z,...,ex,ey,ez,...`), `-1` for
//! unreachable. Rows run over free cells in row-major order (bottom layer first), the first
//! pursuer outermost and the evader innermost.
//!
//! `values.bin`, little-endian: the magic `PURSUITV`, `u32` version (1), width, height,
//! pursuers, free cells `F`; then `F` pairs of `i16` (x, y), the free cells in order; then `V+`
//! and then `V-` as `u16` per ordered state, in the row order of `values.csv` (`65535`
//! unreachable). A 3-D game's file is version 2: width, height, depth, pursuers, `F`, then `F`
//! triples of `i16` (x, y, z), then the values as in version 1.

use crate::{Solution, UNREACHABLE};
use pursuit_env::Game;
use pursuit_io::output::Kind;
use serde::{Deserialize, Serialize};

/// A folder of `pursuit solve`: the values and their summary.
pub const SOLUTION: Kind = Kind::whole("solution");
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The statistics of a solution (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveSummary {
    /// Grid width.
    pub width: i32,
    /// Grid height.
    pub height: i32,
    /// Grid depth (3-D); left out, and read as 1, for a 2-D game.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub depth: i32,
    /// Pursuers.
    pub n_pursuers: usize,
    /// Free cells.
    pub cells: usize,
    /// Ordered states with every agent on a free cell (rows of `values.csv`).
    pub states: u64,
    /// Pursuer placements up to interchangeability.
    pub placements: usize,
    /// The board's symmetries the tables use (the square's 8, a rectangle's 4, the cube's 48,
    /// fewer with obstacles; read as 1 from a summary written before they were used).
    #[serde(default = "one_usize")]
    pub symmetries: usize,
    /// The placements tabulated, one per orbit of the symmetries (read as `placements` from a
    /// summary written before they were used).
    #[serde(default)]
    pub representatives: Option<usize>,
    /// States in which the evader is already captured (`V = 0`).
    pub captured_states: u64,
    /// Largest finite `V+`.
    pub max_v_upper: u16,
    /// Mean `V+` over the states not yet captured with finite `V+`.
    pub mean_v_upper: f64,
    /// States with unreachable `V+` (the evader escapes forever).
    pub unreachable_upper: u64,
    /// Largest finite `V-`.
    pub max_v_lower: u16,
    /// Mean `V-` over the states not yet captured with finite `V-`.
    pub mean_v_lower: f64,
    /// States with unreachable `V-`.
    pub unreachable_lower: u64,
    /// Valid random starts (SPEC section 1): evader on a central cell, pursuers on distinct
    /// free cells beyond the capture radius.
    pub random_starts: u64,
    /// Share of those from which capture is guaranteed within `max_steps` (`V+ <= max_steps`).
    pub guaranteed_share: f64,
    /// Mean `V+` over the random starts with finite `V+`.
    pub mean_v_upper_random_starts: f64,
    /// Sweeps for `V+`.
    pub sweeps_upper: u32,
    /// Sweeps for `V-`.
    pub sweeps_lower: u32,
    /// Solve time in seconds (not part of the bytes-identical outputs: see `timing.json`).
    #[serde(skip)]
    pub seconds: f64,
}

fn one_usize() -> usize {
    1
}

fn one() -> i32 {
    1
}

fn is_one(v: &i32) -> bool {
    *v == 1
}

/// Calls `f(ordered pursuer cells, evader cell, V+, V-)` for every ordered state, in row order.
fn for_each_state(solution: &Solution, mut f: impl FnMut(&[u16], u16, u16, u16)) {
    let space = &solution.space;
    let (n, nc) = (space.n, space.n_cells());
    let mut cells = vec![0u16; n];
    let mut sorted = vec![0u16; n];
    let total = nc.pow(n as u32);
    for code in 0..total {
        let mut c = code;
        for k in (0..n).rev() {
            cells[k] = (c % nc) as u16;
            c /= nc;
        }
        sorted.copy_from_slice(&cells);
        let (r, g) = space.canonical(space.rank_unsorted(&mut sorted));
        let map = &space.symmetries.maps[g];
        for e in 0..nc {
            let i = r * nc + map[e] as usize;
            f(&cells, e as u16, solution.v_upper[i], solution.v_lower[i]);
        }
    }
}

/// The statistics of `solution` for `game`.
pub fn summarize(game: &Game, solution: &Solution) -> SolveSummary {
    let space = &solution.space;
    let r = game.config().capture_radius;
    let max = game.config().max_steps;
    let evader_starts: Vec<u16> = game.evader_starts().iter().map(|&p| space.cell(p)).collect();
    let (mut states, mut captured, mut un_u, mut un_l) = (0u64, 0u64, 0u64, 0u64);
    let (mut max_u, mut max_l, mut sum_u, mut n_u, mut sum_l, mut n_l) = (0u16, 0u16, 0u64, 0u64, 0u64, 0u64);
    let (mut starts, mut guaranteed, mut sum_s, mut n_s) = (0u64, 0u64, 0u64, 0u64);
    for_each_state(solution, |cells, e, vu, vl| {
        states += 1;
        if vu == 0 {
            captured += 1;
        }
        match vu {
            UNREACHABLE => un_u += 1,
            0 => {}
            v => {
                max_u = max_u.max(v);
                sum_u += u64::from(v);
                n_u += 1;
            }
        }
        match vl {
            UNREACHABLE => un_l += 1,
            0 => {}
            v => {
                max_l = max_l.max(v);
                sum_l += u64::from(v);
                n_l += 1;
            }
        }
        if evader_starts.contains(&e) {
            let ep = space.cells[e as usize];
            let distinct = cells.iter().enumerate().all(|(i, c)| !cells[..i].contains(c) && *c != e);
            let beyond = cells.iter().all(|&c| i64::from(space.cells[c as usize].l1(ep)) > i64::from(r));
            if distinct && beyond {
                starts += 1;
                if vu != UNREACHABLE {
                    sum_s += u64::from(vu);
                    n_s += 1;
                    if u32::from(vu) <= max {
                        guaranteed += 1;
                    }
                }
            }
        }
    });
    let mean = |s: u64, n: u64| if n == 0 { 0.0 } else { s as f64 / n as f64 };
    SolveSummary {
        width: game.width(),
        height: game.height(),
        depth: game.depth(),
        n_pursuers: space.n,
        cells: space.n_cells(),
        states,
        placements: space.placements,
        symmetries: space.symmetries.count(),
        representatives: Some(space.reps.len()),
        captured_states: captured,
        max_v_upper: max_u,
        mean_v_upper: mean(sum_u, n_u),
        unreachable_upper: un_u,
        max_v_lower: max_l,
        mean_v_lower: mean(sum_l, n_l),
        unreachable_lower: un_l,
        random_starts: starts,
        guaranteed_share: mean(guaranteed, starts),
        mean_v_upper_random_starts: mean(sum_s, n_s),
        sweeps_upper: solution.sweeps_upper,
        sweeps_lower: solution.sweeps_lower,
        seconds: solution.seconds,
    }
}

/// Whether `values.csv` is written for this game: grids up to 8 x 8, and 3-D games of up to the
/// same 64 cells (4 x 4 x 4).
pub fn writes_csv(game: &Game) -> bool {
    if game.dims() == 3 { game.n_cells() <= 64 } else { game.width() <= 8 && game.height() <= 8 }
}

/// Writes `values.csv`.
pub fn write_values_csv(path: &Path, solution: &Solution) -> io::Result<()> {
    let space = &solution.space;
    let dims = if space.n_moves() == pursuit_env::Move::SPACE.len() { 3 } else { 2 };
    let mut out = BufWriter::with_capacity(1 << 20, File::create(path)?);
    let axes = &["x", "y", "z"][..dims];
    let mut header: Vec<String> =
        (1..=space.n).flat_map(|k| axes.iter().map(move |a| format!("p{k}{a}"))).collect();
    header.extend(axes.iter().map(|a| format!("e{a}")));
    header.extend(["v_upper", "v_lower"].map(String::from));
    let cell = |line: &mut String, p: pursuit_env::Pos| {
        for c in &p.coords()[..dims] {
            line.push_str(&format!("{c},"));
        }
    };
    writeln!(out, "{}", header.join(","))?;
    let v = |x: u16| if x == UNREACHABLE { -1 } else { i32::from(x) };
    let mut result = Ok(());
    for_each_state(solution, |cells, e, vu, vl| {
        if result.is_err() {
            return;
        }
        let mut line = String::with_capacity(48);
        for &c in cells {
            cell(&mut line, space.cells[c as usize]);
        }
        cell(&mut line, space.cells[e as usize]);
        line.push_str(&format!("{},{}", v(vu), v(vl)));
        result = writeln!(out, "{line}");
    });
    result?;
    out.flush()?;
    out.get_ref().sync_all()
}

/// Writes `values.bin`.
pub fn write_values_bin(path: &Path, game: &Game, solution: &Solution) -> io::Result<()> {
    let space = &solution.space;
    let mut out = BufWriter::with_capacity(1 << 20, File::create(path)?);
    out.write_all(b"PURSUITV")?;
    let three = game.dims() == 3;
    let (w, h, d, n, f) = (
        game.width() as u32,
        game.height() as u32,
        game.depth() as u32,
        space.n as u32,
        space.n_cells() as u32,
    );
    let header: &[u32] = if three { &[2, w, h, d, n, f] } else { &[1, w, h, n, f] };
    for x in header {
        out.write_all(&x.to_le_bytes())?;
    }
    for p in &space.cells {
        let coords = p.coords();
        for c in &coords[..if three { 3 } else { 2 }] {
            out.write_all(&(*c as i16).to_le_bytes())?;
        }
    }
    let mut lower = Vec::new();
    let mut result = Ok(());
    for_each_state(solution, |_, _, vu, vl| {
        if result.is_ok() {
            result = out.write_all(&vu.to_le_bytes());
        }
        lower.push(vl);
    });
    result?;
    for vl in lower {
        out.write_all(&vl.to_le_bytes())?;
    }
    out.flush()?;
    out.get_ref().sync_all()
}

/// The values of a `values.bin`: `(V+, V-)` per ordered state in row order.
pub fn read_values_bin(path: &Path) -> io::Result<(Vec<u16>, Vec<u16>)> {
    let bytes = std::fs::read(path)?;
    let bad = |m: &str| io::Error::new(io::ErrorKind::InvalidData, format!("{}: {m}", path.display()));
    if bytes.len() < 28 || &bytes[..8] != b"PURSUITV" {
        return Err(bad("not a values.bin file (no PURSUITV header)"));
    }
    let u = |i: usize| u32::from_le_bytes(bytes[8 + 4 * i..12 + 4 * i].try_into().expect("4 bytes"));
    // Version 1 (2-D): five header words and (x, y) cells; version 2 (3-D): six and (x, y, z).
    let (words, dims) = match u(0) {
        1 => (5, 2),
        2 if bytes.len() >= 32 => (6, 3),
        _ => return Err(bad("unknown version")),
    };
    let (n, f) = (u(words - 2) as usize, u(words - 1) as usize);
    let states = f.checked_pow(n as u32 + 1).filter(|s| *s <= bytes.len());
    let Some(states) = states else {
        return Err(bad("truncated: the length does not match the header"));
    };
    let start = 8 + 4 * words + 2 * dims * f;
    if bytes.len() != start + 4 * states {
        return Err(bad("truncated: the length does not match the header"));
    }
    let read = |from: usize| -> Vec<u16> {
        bytes[from..from + 2 * states].chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])).collect()
    };
    Ok((read(start), read(start + 2 * states)))
}
