//! The replay buffer of Algorithm 1, in flat arrays: no allocation per transition.

use rand::Rng;

/// A ring buffer of joint transitions `(s, a, r, s', done)`.
#[derive(Clone, Debug)]
pub struct Replay {
    capacity: usize,
    state_dim: usize,
    n_agents: usize,
    len: usize,
    cursor: usize,
    /// `[capacity, state_dim]`: every agent's observation, concatenated.
    pub states: Vec<f32>,
    /// `[capacity, n_agents]`: action indices.
    pub actions: Vec<u8>,
    /// `[capacity, n_agents]`.
    pub rewards: Vec<f32>,
    /// `[capacity, state_dim]`.
    pub next_states: Vec<f32>,
    /// `[capacity]`: 1 when the transition ended the game.
    pub done: Vec<f32>,
    /// `[capacity, n_agents]` in league training, empty otherwise: for an agent a fixed
    /// opponent played (not its learner), the action that opponent takes at `s'`, which the
    /// critics' targets use instead of the agent's target actor ([`NEXT_LEARNER`] for a
    /// learner).
    pub next_fixed: Vec<u8>,
    /// `[capacity]` when the exact solver teaches (`train.league.teacher`), empty otherwise:
    /// each transition's state as a code of [`crate::teacher::Teacher`].
    pub codes: Vec<u32>,
}

/// The [`Replay::next_fixed`] entry of an agent its learner played.
pub const NEXT_LEARNER: u8 = u8::MAX;

impl Replay {
    /// An empty buffer for `capacity` transitions.
    pub fn new(capacity: usize, state_dim: usize, n_agents: usize) -> Self {
        Self {
            capacity,
            state_dim,
            n_agents,
            len: 0,
            cursor: 0,
            states: vec![0.0; capacity * state_dim],
            actions: vec![0; capacity * n_agents],
            rewards: vec![0.0; capacity * n_agents],
            next_states: vec![0.0; capacity * state_dim],
            done: vec![0.0; capacity],
            next_fixed: Vec::new(),
            codes: Vec::new(),
        }
    }

    /// Keeps the teacher's code of every transition's state from now on.
    pub fn keep_codes(&mut self) {
        self.codes = vec![crate::teacher::UNKNOWN; self.capacity];
    }

    /// Sets the teacher's code of the transition stored last.
    pub fn set_last_code(&mut self, code: u32) {
        if !self.codes.is_empty() {
            let last = (self.cursor + self.capacity - 1) % self.capacity;
            self.codes[last] = code;
        }
    }

    /// An empty buffer that also keeps the fixed opponents' next actions (league training).
    pub fn with_fixed_opponents(capacity: usize, state_dim: usize, n_agents: usize) -> Self {
        let mut r = Self::new(capacity, state_dim, n_agents);
        r.next_fixed = vec![NEXT_LEARNER; capacity * n_agents];
        r
    }

    /// Whether the buffer keeps the fixed opponents' next actions.
    pub fn has_fixed_opponents(&self) -> bool {
        !self.next_fixed.is_empty()
    }

    /// Capacity in transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The next row to be written.
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    /// Sets how many rows are filled and where the next one goes (restoring a saved buffer);
    /// `None` if they do not fit the capacity.
    pub fn set_fill(&mut self, len: usize, cursor: usize) -> Option<()> {
        let ok = len <= self.capacity && cursor < self.capacity && (len == self.capacity || cursor == len);
        ok.then(|| {
            self.len = len;
            self.cursor = cursor;
        })
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Stores one transition, overwriting the oldest when full; `next_fixed` (one entry per
    /// agent, see [`Replay::next_fixed`]) only for a buffer that keeps them.
    pub fn push(&mut self, state: &[f32], actions: &[u8], rewards: &[f32], next: &[f32], done: bool) {
        self.push_fixed(state, actions, rewards, next, done, None);
    }

    /// [`Replay::push`] with the fixed opponents' next actions.
    pub fn push_fixed(
        &mut self,
        state: &[f32],
        actions: &[u8],
        rewards: &[f32],
        next: &[f32],
        done: bool,
        next_fixed: Option<&[u8]>,
    ) {
        let (i, d, n) = (self.cursor, self.state_dim, self.n_agents);
        if self.has_fixed_opponents() {
            let row = &mut self.next_fixed[i * n..(i + 1) * n];
            match next_fixed {
                Some(f) => row.copy_from_slice(f),
                None => row.fill(NEXT_LEARNER),
            }
        }
        self.states[i * d..(i + 1) * d].copy_from_slice(state);
        self.next_states[i * d..(i + 1) * d].copy_from_slice(next);
        self.actions[i * n..(i + 1) * n].copy_from_slice(actions);
        self.rewards[i * n..(i + 1) * n].copy_from_slice(rewards);
        self.done[i] = f32::from(u8::from(done));
        self.cursor = (self.cursor + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// `batch` indices drawn uniformly with replacement.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R, batch: usize, out: &mut Vec<usize>) {
        out.clear();
        out.extend((0..batch).map(|_| rng.random_range(0..self.len)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ring_overwrites_the_oldest() {
        let mut r = Replay::new(2, 1, 1);
        for k in 0..3 {
            r.push(&[k as f32], &[k as u8], &[0.0], &[0.0], false);
        }
        assert_eq!(r.len(), 2);
        assert_eq!(r.states, vec![2.0, 1.0]);
        assert_eq!(r.actions, vec![2, 1]);
    }
}
