//! The taxonomy of pursuit actions (the paper's Eqs. 26-30, Figs. 2 and 4; SPEC section 5).
//!
//! # Single actions
//!
//! For pursuer `P` at step `t`, from positions `X(t)` and velocities `V(t) = X(t+1) - X(t)`:
//! rotate the frame so the evader's velocity points along `+y`; let `phi` be the angle of
//! `X_P - X_E` and `theta` the angle of `V_P`, both in `[0, 2 pi)` from `+x`. Then
//!
//! | condition | action |
//! |---|---|
//! | `V_P = 0` | `idle` |
//! | `cos(theta) cos(phi + pi) < 0` (moving laterally away) | `invalid` |
//! | `0 < phi < pi` (ahead of the evader), `sin(theta) <, =, > sin(phi + pi)` | `flank`, `engage`, `ambush` |
//! | otherwise (behind or level), `sin(theta) <, =, > sin(phi + pi)` | `drive`, `chase`, `intercept` |
//!
//! If the evader does not move at `t`, its most recent non-zero velocity is used; before it has
//! moved, its first future non-zero velocity; if it never moves, `+y`.
//!
//! # In `D` dimensions (SPEC section 10)
//!
//! With `h` the evader's heading (a unit axis vector), `d = X_P - X_E` and `v = V_P`:
//! `idle` if `v = 0`; `invalid` if the lateral parts `v_perp = v - (v.h) h` and
//! `u_perp = -d - (-d.h) h` point apart, `v_perp . u_perp < 0`; ahead if `d.h > 0`, else behind
//! (level counts as behind); then `s_v = v.h / |v|` against `s_d = -d.h / |d|` picks
//! flank / engage / ambush ahead, drive / chase / intercept behind. In 2-D, `v_perp . u_perp`
//! has the sign of `cos(theta) cos(phi + pi)` and `s_v`, `s_d` are `sin(theta)` and
//! `sin(phi + pi)`: the rule above, so one function ([`classify_d`]) labels both games.
//!
//! On the grid every quantity is an integer vector, so the classification is done exactly in
//! integers: `v_perp . u_perp = (v.h)(d.h) - v.d`, and `s_v` versus `s_d` is `(v.h) |d|`
//! versus `-(d.h) |v|`, compared by signs and squares. [`classify_float`] is the 2-D
//! floating-point form of the paper's angles with a tolerance for the equality, kept for
//! comparison (the tests check they agree).
//!
//! # Cooperative actions
//!
//! The unordered pair of the two pursuers' single actions (SPEC's table, [`coop_name`]); a step
//! where either pursuer is `idle` or `invalid` has none.

use pursuit_env::Pos;
use std::cmp::Ordering;
use std::fmt;

/// A pursuer's single action at one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Action {
    /// Behind, turning across the evader's path less than straight at it.
    Drive,
    /// Behind, moving straight along the line to the evader.
    Chase,
    /// Behind, turning further ahead of the evader: cutting it off.
    Intercept,
    /// Ahead, approaching from the side.
    Flank,
    /// Ahead, moving straight along the line to the evader (head-on).
    Engage,
    /// Ahead, waiting across or along the evader's path.
    Ambush,
    /// Not moving (by choice or blocked).
    Idle,
    /// Moving laterally away from the evader.
    Invalid,
}

impl Action {
    /// The six pursuit actions, in the order of the cooperative table.
    pub const PURSUIT: [Action; 6] =
        [Action::Drive, Action::Chase, Action::Intercept, Action::Flank, Action::Engage, Action::Ambush];
    /// All eight labels.
    pub const ALL: [Action; 8] = [
        Action::Drive,
        Action::Chase,
        Action::Intercept,
        Action::Flank,
        Action::Engage,
        Action::Ambush,
        Action::Idle,
        Action::Invalid,
    ];

    /// The label used in files.
    pub const fn name(self) -> &'static str {
        match self {
            Action::Drive => "drive",
            Action::Chase => "chase",
            Action::Intercept => "intercept",
            Action::Flank => "flank",
            Action::Engage => "engage",
            Action::Ambush => "ambush",
            Action::Idle => "idle",
            Action::Invalid => "invalid",
        }
    }

    /// Index in [`Action::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Whether this is one of the six pursuit actions (not idle or invalid).
    pub const fn is_pursuit(self) -> bool {
        (self as usize) < 6
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The cooperative action names, `COOP[i][j]` for pursuit actions `i <= j` in
/// [`Action::PURSUIT`] order (SPEC section 5).
pub const COOP: [[&str; 6]; 6] = [
    ["drive", "evict", "block", "outflank", "expel", "entrap"],
    ["evict", "chase", "hunt", "surround", "pincer attack", "besiege"],
    ["block", "hunt", "intercept", "encircle", "contain", "envelop"],
    ["outflank", "surround", "encircle", "flank", "confront", "interfere"],
    ["expel", "pincer attack", "contain", "confront", "engage", "snipe"],
    ["entrap", "besiege", "envelop", "interfere", "snipe", "ambush"],
];

/// The cooperative action of two pursuers' single actions, or `None` if either is idle or
/// invalid. Symmetric by construction.
pub fn coop_name(a: Action, b: Action) -> Option<&'static str> {
    (a.is_pursuit() && b.is_pursuit()).then(|| COOP[a.index()][b.index()])
}

/// The 21 cooperative action names, each once, in table order (row by row, `i <= j`).
pub fn coop_names() -> Vec<&'static str> {
    (0..6).flat_map(|i| (i..6).map(move |j| COOP[i][j])).collect()
}

/// Compares `a * sqrt(p)` with `b * sqrt(q)` exactly (`p, q >= 0`).
fn cmp_scaled_roots(a: i64, p: i64, b: i64, q: i64) -> Ordering {
    let (sa, sb) = (a.signum() * i64::from(p > 0), b.signum() * i64::from(q > 0));
    if sa != sb {
        return sa.cmp(&sb);
    }
    // Same sign: compare the squares, reversed for negatives.
    let (aa, bb) =
        (i128::from(a) * i128::from(a) * i128::from(p), i128::from(b) * i128::from(b) * i128::from(q));
    if sa >= 0 { aa.cmp(&bb) } else { bb.cmp(&aa) }
}

/// The action of the ahead (`0 < phi < pi`) or behind branch, from how `sin(theta)` compares
/// with `sin(phi + pi)`.
fn branch(ahead: bool, order: Ordering) -> Action {
    match (ahead, order) {
        (true, Ordering::Less) => Action::Flank,
        (true, Ordering::Equal) => Action::Engage,
        (true, Ordering::Greater) => Action::Ambush,
        (false, Ordering::Less) => Action::Drive,
        (false, Ordering::Equal) => Action::Chase,
        (false, Ordering::Greater) => Action::Intercept,
    }
}

/// The single action of a pursuer of a 2-D game at `pursuer` moving by `velocity`, with the
/// evader at `evader` heading along `heading` (non-zero, axis-aligned): [`classify_d`] on the
/// plane.
pub fn classify(pursuer: Pos, velocity: (i32, i32), evader: Pos, heading: (i32, i32)) -> Action {
    classify_d(pursuer, [velocity.0, velocity.1, 0], evader, [heading.0, heading.1, 0])
}

/// The single action of a pursuer at `pursuer` moving by `velocity`, with the evader at
/// `evader` heading along `heading` (a non-zero vector along one axis), in any number of
/// dimensions (SPEC section 10), exactly in integers.
///
/// # Panics
/// If `heading` is zero or not along one axis (the labels derive it from the evader's moves,
/// which always are).
pub fn classify_d(pursuer: Pos, velocity: [i32; 3], evader: Pos, heading: [i32; 3]) -> Action {
    if velocity == [0, 0, 0] {
        return Action::Idle;
    }
    let h = heading.map(|c| i64::from(c.signum()));
    assert!(
        h.iter().map(|c| c.abs()).sum::<i64>() == 1,
        "the evader's heading must be a non-zero axis-aligned vector"
    );
    let d = [pursuer.x - evader.x, pursuer.y - evader.y, pursuer.z - evader.z].map(i64::from);
    let v = velocity.map(i64::from);
    if d == [0, 0, 0] {
        return Action::Invalid; // on the evader's cell: no direction to it
    }
    let dot = |a: [i64; 3], b: [i64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (vh, dh) = (dot(v, h), dot(d, h));
    // v_perp . u_perp = (v - vh h) . (-d + dh h) = vh dh - v . d (h . h = 1).
    if vh * dh - dot(v, d) < 0 {
        return Action::Invalid;
    }
    let ahead = dh > 0;
    // s_v = vh / |v| against s_d = -dh / |d|: compare vh |d| with -dh |v|.
    let order = cmp_scaled_roots(vh, dot(d, d), -dh, dot(v, v));
    branch(ahead, order)
}

/// [`classify`] in floating point, from the angles as the paper writes them, with `tolerance`
/// for the equality of the sines.
pub fn classify_float(
    pursuer: Pos,
    velocity: (i32, i32),
    evader: Pos,
    heading: (i32, i32),
    tolerance: f64,
) -> Action {
    use std::f64::consts::{PI, TAU};
    if velocity == (0, 0) {
        return Action::Idle;
    }
    let turn = f64::from(heading.1).atan2(f64::from(heading.0)) - PI / 2.0;
    let rot = |x: f64, y: f64| (x * (-turn).cos() - y * (-turn).sin(), x * (-turn).sin() + y * (-turn).cos());
    let (dx, dy) = rot(f64::from(pursuer.x - evader.x), f64::from(pursuer.y - evader.y));
    let (vx, vy) = rot(f64::from(velocity.0), f64::from(velocity.1));
    if dx.hypot(dy) < 1e-12 {
        return Action::Invalid;
    }
    let clean = |a: f64| if a.abs() < 1e-9 { 0.0 } else { a };
    let (dx, dy, vx, vy) = (clean(dx), clean(dy), clean(vx), clean(vy));
    let phi = dy.atan2(dx).rem_euclid(TAU);
    let theta = vy.atan2(vx).rem_euclid(TAU);
    if theta.cos() * (phi + PI).cos() < -1e-12 {
        return Action::Invalid;
    }
    let (s, t) = (theta.sin(), (phi + PI).sin());
    let ahead = phi > 1e-12 && phi < PI - 1e-12;
    let order = if (s - t).abs() <= tolerance { Ordering::Equal } else { s.partial_cmp(&t).expect("finite") };
    branch(ahead, order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const UP: (i32, i32) = (0, 1);

    fn at(x: i32, y: i32) -> Pos {
        Pos::new(x, y)
    }

    /// The 2-D integer form as it was written before 3-D: the frame rotated so the heading is
    /// `+y`, then `v_x d_x > 0` invalid, `d_y > 0` ahead, `v_y |d|` against `-d_y |v|`. The
    /// `D`-dimensional rule must give its labels on every 2-D step.
    fn classify_rotated(pursuer: Pos, velocity: (i32, i32), evader: Pos, heading: (i32, i32)) -> Action {
        fn rotate(p: (i64, i64), heading: (i64, i64)) -> (i64, i64) {
            let (x, y) = p;
            match (heading.0.signum(), heading.1.signum()) {
                (0, 1) => (x, y),
                (0, -1) => (-x, -y),
                (1, 0) => (-y, x),
                (-1, 0) => (y, -x),
                _ => panic!("axis-aligned heading"),
            }
        }
        if velocity == (0, 0) {
            return Action::Idle;
        }
        let h = (i64::from(heading.0), i64::from(heading.1));
        let (dx, dy) = rotate((i64::from(pursuer.x - evader.x), i64::from(pursuer.y - evader.y)), h);
        let (vx, vy) = rotate((i64::from(velocity.0), i64::from(velocity.1)), h);
        if (dx, dy) == (0, 0) || vx * dx > 0 {
            return Action::Invalid;
        }
        branch(dy > 0, cmp_scaled_roots(vy, dx * dx + dy * dy, -dy, vx * vx + vy * vy))
    }

    #[test]
    fn each_single_action_in_3d_and_a_lateral_move_along_the_third_axis() {
        let e = Pos::new3(0, 0, 0);
        let at3 = |x, y, z| Pos::new3(x, y, z);
        let (up, rise) = ([0, 1, 0], [0, 0, 1]);
        // Heading +z (the evader climbs): behind is below, ahead above.
        assert_eq!(classify_d(at3(0, 0, -3), [0, 0, 1], e, rise), Action::Chase);
        assert_eq!(classify_d(at3(0, 0, 3), [0, 0, -1], e, rise), Action::Engage);
        assert_eq!(classify_d(at3(-2, 0, -2), [1, 0, 0], e, rise), Action::Drive);
        assert_eq!(classify_d(at3(0, -2, -2), [0, 0, 1], e, rise), Action::Intercept);
        assert_eq!(classify_d(at3(2, 0, 2), [0, 0, -1], e, rise), Action::Flank);
        assert_eq!(classify_d(at3(0, 2, 2), [0, -1, 0], e, rise), Action::Ambush);
        assert_eq!(classify_d(at3(2, 2, 0), [0, 0, 0], e, rise), Action::Idle);
        // Heading +y with the pursuer level and off to the side along z: a move along z towards
        // the evader is lateral and closes (chase, the level case), one away from it is invalid.
        assert_eq!(classify_d(at3(0, 0, 2), [0, 0, -1], e, up), Action::Chase);
        assert_eq!(classify_d(at3(0, 0, 2), [0, 0, 1], e, up), Action::Invalid);
        // Sideways along x while the evader is off along z: perpendicular laterals, not away.
        assert_eq!(classify_d(at3(0, -2, 2), [1, 0, 0], e, up), Action::Drive);
        // The same rule whatever the speed.
        assert_eq!(classify_d(at3(0, -3, 0), [0, 2, 0], e, [0, 2, 0]), Action::Chase);
    }

    #[test]
    fn each_single_action_on_a_fixture() {
        // Evader at the origin heading +y.
        let e = at(0, 0);
        // Behind (0, -3), moving up straight at it: chase.
        assert_eq!(classify(at(0, -3), (0, 1), e, UP), Action::Chase);
        // Behind-left (-2, -2), moving right: sin(theta) = 0 < sin(phi + pi) > 0: drive.
        assert_eq!(classify(at(-2, -2), (1, 0), e, UP), Action::Drive);
        // Behind-left (-2, -2), moving up alongside: sin = 1 > 0.707: intercept.
        assert_eq!(classify(at(-2, -2), (0, 1), e, UP), Action::Intercept);
        // Ahead (0, 3), moving down straight at it: engage.
        assert_eq!(classify(at(0, 3), (0, -1), e, UP), Action::Engage);
        // Ahead-left (-2, 2), moving down: sin = -1 < -0.707: flank.
        assert_eq!(classify(at(-2, 2), (0, -1), e, UP), Action::Flank);
        // Ahead-left (-2, 2), moving right across the path: sin = 0 > -0.707: ambush.
        assert_eq!(classify(at(-2, 2), (1, 0), e, UP), Action::Ambush);
        // Left of it (-2, 0) moving further left: laterally away: invalid.
        assert_eq!(classify(at(-2, 0), (-1, 0), e, UP), Action::Invalid);
        // Not moving: idle.
        assert_eq!(classify(at(-2, 0), (0, 0), e, UP), Action::Idle);
    }

    #[test]
    fn level_with_the_evader_belongs_to_the_behind_branch() {
        // phi = 0 (pursuer to the right, level) moving left at it: chase, not engage.
        assert_eq!(classify(at(3, 0), (-1, 0), at(0, 0), UP), Action::Chase);
        // phi = pi (to the left, level), moving right at it: chase.
        assert_eq!(classify(at(-3, 0), (1, 0), at(0, 0), UP), Action::Chase);
    }

    #[test]
    fn the_frame_turns_with_the_evader() {
        // Evader heading +x; pursuer behind it at (-3, 0) moving +x: chase.
        assert_eq!(classify(at(-3, 0), (1, 0), at(0, 0), (1, 0)), Action::Chase);
        // Evader heading -y; pursuer at (0, -3) is ahead, moving +y at it: engage.
        assert_eq!(classify(at(0, -3), (0, 1), at(0, 0), (0, -1)), Action::Engage);
        // Evader heading -x; pursuer at (-2, 2) is ahead-right in the evader's frame.
        assert_eq!(classify(at(-2, 2), (1, 0), at(0, 0), (-1, 0)), classify(at(2, 2), (0, -1), at(0, 0), UP));
    }

    #[test]
    fn speed_two_moves_classify_like_speed_one() {
        assert_eq!(classify(at(0, -3), (0, 2), at(0, 0), UP), Action::Chase);
        assert_eq!(classify(at(-2, -2), (2, 0), at(0, 0), (0, 2)), Action::Drive);
    }

    #[test]
    fn the_coop_table_is_symmetric_with_21_names() {
        for a in Action::PURSUIT {
            for b in Action::PURSUIT {
                assert_eq!(coop_name(a, b), coop_name(b, a));
            }
            assert_eq!(coop_name(a, a), Some(a.name()), "a pair of equal actions keeps its name");
            assert_eq!(coop_name(a, Action::Idle), None);
            assert_eq!(coop_name(Action::Invalid, a), None);
        }
        let names = coop_names();
        assert_eq!(names.len(), 21);
        let unique: std::collections::HashSet<_> = names.iter().collect();
        assert_eq!(unique.len(), 21);
        assert_eq!(coop_name(Action::Chase, Action::Engage), Some("pincer attack"));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5000))]
        #[test]
        fn integer_and_float_forms_agree(
            px in -9i32..10, py in -9i32..10, ex in -9i32..10, ey in -9i32..10,
            v in 0usize..5, speed in 1i32..3, h in 0usize..4, hs in 1i32..3,
        ) {
            let dirs = [(0, 0), (0, 1), (0, -1), (-1, 0), (1, 0)];
            let velocity = (dirs[v].0 * speed, dirs[v].1 * speed);
            let heading = (dirs[h + 1].0 * hs, dirs[h + 1].1 * hs);
            let (p, e) = (at(px, py), at(ex, ey));
            prop_assert_eq!(classify(p, velocity, e, heading), classify_float(p, velocity, e, heading, 1e-9));
            prop_assert_eq!(classify(p, velocity, e, heading), classify_rotated(p, velocity, e, heading));
        }

        #[test]
        fn a_2d_step_lifted_to_any_plane_of_3d_keeps_its_label(
            px in -9i32..10, py in -9i32..10, ex in -9i32..10, ey in -9i32..10, z in -5i32..5,
            v in 0usize..5, speed in 1i32..3, h in 0usize..4, hs in 1i32..3,
        ) {
            let dirs = [(0, 0), (0, 1), (0, -1), (-1, 0), (1, 0)];
            let velocity = (dirs[v].0 * speed, dirs[v].1 * speed);
            let heading = (dirs[h + 1].0 * hs, dirs[h + 1].1 * hs);
            let want = classify(at(px, py), velocity, at(ex, ey), heading);
            let got = classify_d(
                Pos::new3(px, py, z), [velocity.0, velocity.1, 0], Pos::new3(ex, ey, z), [heading.0, heading.1, 0],
            );
            prop_assert_eq!(got, want);
        }
    }
}
