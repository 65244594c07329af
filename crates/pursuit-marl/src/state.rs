//! The complete trainer state as one checkpoint file, so that a run continues exactly where it
//! stopped: training N episodes straight, or N/2, a save, a load and N/2 more, gives the same
//! bytes.
//!
//! What is saved, by tensor name (`{i}` is the agent):
//!
//! | tensors | content |
//! |---|---|
//! | `actor.{i}`, `critic.{i}`, `target_actor.{i}`, `target_critic.{i}` | the networks |
//! | `adam.actor.{i}.m`, `.v`; `adam.critic.{i}.m`, `.v` | Adam's moments |
//! | `replay.states`, `replay.next_states`, `replay.rewards`, `replay.done` (f32), `replay.actions` (u8) | the filled rows of the buffer |
//! | `envs.positions` (i32, `[n_envs, n_agents, dims]`, `dims` 2 or 3), `envs.t` (i32), `envs.returns` (f32) | the games in progress |
//!
//! and in the header, under `trainer`: the counters, Adam's step counts, the buffer's fill and
//! cursor, and every random stream as its ChaCha8 seed, stream id and word position. The
//! networks use the same names as a weights file, so a checkpoint can also be played.

use crate::checkpoint::{CheckpointError, Reader, Writer};
use crate::config::TrainConfig;
use crate::trainer::Trainer;
use pursuit_env::seed::GameRng;
use pursuit_env::{Game, Pos, State, Status};
use rand::SeedableRng;
use serde_json::{Value, json};
use std::path::Path;

pub(crate) fn rng_json(rng: &GameRng) -> Value {
    let seed: String = rng.get_seed().iter().map(|b| format!("{b:02x}")).collect();
    json!({ "seed": seed, "stream": rng.get_stream(), "word_pos": rng.get_word_pos().to_string() })
}

pub(crate) fn rng_from(r: &Reader, v: &Value, name: &str) -> Result<GameRng, CheckpointError> {
    let bad = || r.corrupt(format!("random stream '{name}' is missing or malformed"));
    let hex = v.get("seed").and_then(Value::as_str).filter(|h| h.len() == 64).ok_or_else(bad)?;
    let mut seed = [0u8; 32];
    for (k, b) in seed.iter_mut().enumerate() {
        *b = u8::from_str_radix(&hex[2 * k..2 * k + 2], 16).map_err(|_| bad())?;
    }
    let stream = v.get("stream").and_then(Value::as_u64).ok_or_else(bad)?;
    let pos: u128 = v.get("word_pos").and_then(Value::as_str).and_then(|p| p.parse().ok()).ok_or_else(bad)?;
    let mut rng = GameRng::from_seed(seed);
    rng.set_stream(stream);
    rng.set_word_pos(pos);
    Ok(rng)
}

/// Writes the games in progress `envs` of `game`: `envs.positions` (`[games, agents, dims]`)
/// and `envs.t`.
pub(crate) fn write_envs(w: &mut Writer, game: &Game, envs: &[State]) {
    let dims = game.dims();
    let positions: Vec<i32> =
        envs.iter().flat_map(|s| s.positions.iter().flat_map(|p| p.coords()[..dims].to_vec())).collect();
    w.i32s("envs.positions", &positions);
    w.i32s("envs.t", &envs.iter().map(|s| s.t as i32).collect::<Vec<_>>());
}

/// Reads `games` games in progress of `game` written by [`write_envs`] (`setting` names the
/// setting that fixes their number, for the error); each must be at a round before the limit.
pub(crate) fn read_envs(
    r: &Reader,
    game: &Game,
    games: usize,
    setting: &str,
) -> Result<Vec<State>, CheckpointError> {
    let (n, dims) = (game.n_agents(), game.dims());
    let positions = r.i32s("envs.positions", games * n * dims).map_err(|e| match e {
        CheckpointError::Mismatch { .. } => {
            r.mismatch(format!("the games in progress do not fit {setting} = {games} with {n} agents"))
        }
        e => e,
    })?;
    let rounds = r.i32s("envs.t", games)?;
    (0..games)
        .map(|e| {
            let p = &positions[e * n * dims..(e + 1) * n * dims];
            let t = u32::try_from(rounds[e])
                .ok()
                .filter(|&x| x < game.config().max_steps)
                .ok_or_else(|| r.corrupt(format!("game {e} in progress is at round {}", rounds[e])))?;
            let positions = p
                .chunks_exact(dims)
                .map(|c| Pos::new3(c[0], c[1], if dims == 3 { c[2] } else { 0 }))
                .collect();
            Ok(State { positions, t, status: Status::Running })
        })
        .collect()
}

fn count(r: &Reader, v: &Value, key: &str) -> Result<u64, CheckpointError> {
    v.get(key).and_then(Value::as_u64).ok_or_else(|| r.corrupt(format!("no counter '{key}'")))
}

impl Trainer {
    /// Whether every weight and optimiser moment of every agent is finite (a checkpoint is
    /// only ever written from such a state).
    pub fn is_finite(&self) -> bool {
        self.agents.iter().all(crate::agent::Agent::is_finite)
    }

    /// Saves the whole state to `path` atomically, with `run` (the caller's JSON: settings,
    /// bookkeeping) stored in the header beside it.
    pub fn save_state(&self, path: &Path, run: Value) -> Result<(), CheckpointError> {
        let mut w = Writer::default();
        let mut adam_t = Vec::new();
        let mut rngs = serde_json::Map::new();
        for (i, a) in self.agents.iter().enumerate() {
            w.network(&format!("actor.{i}"), &a.actor);
            w.network(&format!("critic.{i}"), &a.critic);
            w.network(&format!("target_actor.{i}"), &a.target_actor);
            w.network(&format!("target_critic.{i}"), &a.target_critic);
            w.f32s(&format!("adam.actor.{i}.m"), &a.actor_opt.m);
            w.f32s(&format!("adam.actor.{i}.v"), &a.actor_opt.v);
            w.f32s(&format!("adam.critic.{i}.m"), &a.critic_opt.m);
            w.f32s(&format!("adam.critic.{i}.v"), &a.critic_opt.v);
            adam_t.push([a.actor_opt.t, a.critic_opt.t]);
            rngs.insert(format!("agent.{i}"), rng_json(&a.rng));
        }
        rngs.insert("env".into(), rng_json(&self.env_rng));
        rngs.insert("sample".into(), rng_json(&self.sample_rng));
        rngs.insert("teacher".into(), rng_json(&self.teacher_rng));
        let (len, sd, n) = (self.replay.len(), self.game.state_dim(), self.game.n_agents());
        w.f32s("replay.states", &self.replay.states[..len * sd]);
        w.f32s("replay.next_states", &self.replay.next_states[..len * sd]);
        w.f32s("replay.rewards", &self.replay.rewards[..len * n]);
        w.f32s("replay.done", &self.replay.done[..len]);
        w.u8s("replay.actions", &self.replay.actions[..len * n]);
        write_envs(&mut w, &self.game, &self.envs);
        w.f32s("envs.returns", &self.returns.concat());
        let mut league_json = Value::Null;
        if let Some(l) = &self.league {
            w.u8s("replay.next_fixed", &self.replay.next_fixed[..len * n]);
            if !self.replay.codes.is_empty() {
                let codes: Vec<i32> = self.replay.codes[..len].iter().map(|&c| c as i32).collect();
                w.i32s("replay.codes", &codes);
            }
            for (k, snap) in l.snapshots.iter().enumerate() {
                for (i, a) in snap.iter().enumerate() {
                    w.network(&format!("league.snapshot.{k}.actor.{i}"), a);
                }
            }
            if let Some(of) = &l.best_response_of {
                for (i, a) in of.iter().enumerate() {
                    w.network(&format!("league.best_response_of.actor.{i}"), a);
                }
            }
            if let Some([evader, pursuers]) = &l.learned_q {
                w.network("league.learned_q.evader", evader);
                w.network("league.learned_q.pursuers", pursuers);
            }
            let matchups: Vec<u8> = l
                .matchups
                .iter()
                .flat_map(|m| {
                    let side = match m.fixed {
                        None => 0,
                        Some(pursuit_env::Side::Pursuers) => 1,
                        Some(pursuit_env::Side::Evader) => 2,
                    };
                    [side, m.opponent.code()]
                })
                .collect();
            w.u8s("league.matchups", &matchups);
            let mut pending = vec![crate::replay::NEXT_LEARNER; l.pending.len() * n];
            for (e, p) in l.pending.iter().enumerate() {
                if let (Some(moves), Some(side)) = (p, l.matchups[e].fixed) {
                    for (agent, m) in side.agents(&self.game).zip(moves) {
                        pending[e * n + agent] = m.index() as u8;
                    }
                }
            }
            w.u8s("league.pending", &pending);
            league_json = json!({
                "rng": rng_json(&l.rng),
                "snapshots": l.snapshots.len(),
                "best_response_of": l.best_response_of.is_some(),
                "learned_q": l.learned_q.is_some(),
                "next_snapshot": l.next_snapshot,
                "next_best_response": l.next_best_response,
            });
        }
        let trainer = json!({
            "env_steps": self.env_steps,
            "updates": self.updates,
            "episodes": self.episodes,
            "since_update": self.since_update,
            "replay_len": len,
            "replay_cursor": self.replay.cursor(),
            "adam_t": adam_t,
            "rngs": rngs,
            "league": league_json,
        });
        w.save(path, json!({ "trainer": trainer, "run": run }))
    }

    /// Loads a state saved by [`Trainer::save_state`] for `game` and `config` (which must be
    /// the run's own: the networks, the buffer and the number of games must fit); returns it
    /// with the caller's `run` JSON.
    pub fn load_state(
        path: &Path,
        game: Game,
        config: TrainConfig,
    ) -> Result<(Self, Value), CheckpointError> {
        Self::from_checkpoint(&Reader::open(path)?, game, config)
    }

    /// [`Trainer::load_state`] from a checkpoint file already open.
    pub fn from_checkpoint(
        r: &Reader,
        game: Game,
        config: TrainConfig,
    ) -> Result<(Self, Value), CheckpointError> {
        let h = r.header().get("trainer").cloned().ok_or_else(|| r.corrupt("no trainer state".into()))?;
        // A trainer of the right shapes, whose every field is then overwritten.
        let mut t = Trainer::build(game, config, 0).map_err(|e| r.mismatch(e.to_string()))?;
        let (n, sd) = (t.game.n_agents(), t.game.state_dim());
        let adam_t: Vec<[u64; 2]> = h
            .get("adam_t")
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .ok_or_else(|| r.corrupt("no Adam step counts".into()))?;
        if adam_t.len() != n {
            return Err(r.mismatch(format!(
                "the checkpoint holds {} agents but this game has {n} agents (a run of another game?)",
                adam_t.len()
            )));
        }
        let rngs = h.get("rngs").cloned().unwrap_or(Value::Null);
        for (i, a) in t.agents.iter_mut().enumerate() {
            // Each network must have the layers this configuration builds (train.hidden).
            let fit = |name: String, want: &[usize]| -> Result<crate::mlp::Mlp, CheckpointError> {
                let net = r.network(&name, want[0], want[want.len() - 1])?;
                if net.sizes() != want {
                    return Err(r.mismatch(format!(
                        "{name} has layers {:?}, but this configuration (train.hidden) builds {want:?}",
                        net.sizes()
                    )));
                }
                Ok(net)
            };
            let (sa, sc) = (a.actor.sizes().to_vec(), a.critic.sizes().to_vec());
            let actor = fit(format!("actor.{i}"), &sa)?;
            let critic = fit(format!("critic.{i}"), &sc)?;
            a.target_actor = fit(format!("target_actor.{i}"), &sa)?;
            a.target_critic = fit(format!("target_critic.{i}"), &sc)?;
            let (pa, pc) = (actor.n_params(), critic.n_params());
            (a.actor, a.critic) = (actor, critic);
            a.actor_opt.m = r.f32s(&format!("adam.actor.{i}.m"), Some(pa))?;
            a.actor_opt.v = r.f32s(&format!("adam.actor.{i}.v"), Some(pa))?;
            a.critic_opt.m = r.f32s(&format!("adam.critic.{i}.m"), Some(pc))?;
            a.critic_opt.v = r.f32s(&format!("adam.critic.{i}.v"), Some(pc))?;
            [a.actor_opt.t, a.critic_opt.t] = adam_t[i];
            a.rng = rng_from(r, &rngs[format!("agent.{i}")], &format!("agent.{i}"))?;
        }
        t.env_rng = rng_from(r, &rngs["env"], "env")?;
        t.sample_rng = rng_from(r, &rngs["sample"], "sample")?;
        if !rngs["teacher"].is_null() {
            t.teacher_rng = rng_from(r, &rngs["teacher"], "teacher")?;
        }
        let len = count(r, &h, "replay_len")? as usize;
        let cursor = count(r, &h, "replay_cursor")? as usize;
        if len > t.replay.capacity() {
            return Err(r.mismatch(format!(
                "the replay holds {len} transitions but train.buffer is {}",
                t.replay.capacity()
            )));
        }
        t.replay
            .set_fill(len, cursor)
            .ok_or_else(|| r.corrupt(format!("replay cursor {cursor} with {len} rows")))?;
        t.replay.states[..len * sd].copy_from_slice(&r.f32s("replay.states", Some(len * sd))?);
        t.replay.next_states[..len * sd].copy_from_slice(&r.f32s("replay.next_states", Some(len * sd))?);
        t.replay.rewards[..len * n].copy_from_slice(&r.f32s("replay.rewards", Some(len * n))?);
        t.replay.done[..len].copy_from_slice(&r.f32s("replay.done", Some(len))?);
        t.replay.actions[..len * n].copy_from_slice(&r.u8s("replay.actions", len * n)?);
        let moves = t.game.n_moves();
        if t.replay.actions[..len * n].iter().any(|&a| usize::from(a) >= moves) {
            return Err(r.corrupt(format!("replay.actions holds an action index of {moves} or more")));
        }
        let g = t.envs.len();
        t.envs = read_envs(r, &t.game, g, "train.n_envs")?;
        let returns = r.f32s("envs.returns", Some(g * n))?;
        for e in 0..g {
            t.returns[e].copy_from_slice(&returns[e * n..(e + 1) * n]);
        }
        if t.league.is_some() {
            load_league(r, &h, &mut t, len)?;
        } else if !h.get("league").is_none_or(Value::is_null) {
            return Err(
                r.mismatch("the checkpoint is of league training, but train.league.enabled is false".into())
            );
        }
        t.env_steps = count(r, &h, "env_steps")?;
        t.updates = count(r, &h, "updates")?;
        t.episodes = count(r, &h, "episodes")?;
        t.since_update = count(r, &h, "since_update")? as usize;
        let run = r.header().get("run").cloned().unwrap_or(Value::Null);
        Ok((t, run))
    }
}

/// Restores the league of a checkpoint into `t` (whose league was built from the
/// configuration), with `len` transitions in the replay.
fn load_league(r: &Reader, h: &Value, t: &mut Trainer, len: usize) -> Result<(), CheckpointError> {
    use crate::league::{Matchup, Opponent};
    let lj = h.get("league").filter(|v| !v.is_null()).ok_or_else(|| {
        r.mismatch("train.league.enabled is true, but the checkpoint is of plain self-play".into())
    })?;
    let (n, od, g) = (t.game.n_agents(), t.game.obs_dim(), t.envs.len());
    t.replay.next_fixed[..len * n].copy_from_slice(&r.u8s("replay.next_fixed", len * n)?);
    if !t.replay.codes.is_empty() {
        let codes = r.i32s("replay.codes", len)?;
        let states = t.teacher.as_ref().map_or(0, |teacher| teacher.pursuers.len());
        for (k, (c, &v)) in t.replay.codes.iter_mut().zip(&codes).enumerate() {
            *c = v as u32;
            if *c != crate::teacher::UNKNOWN && *c as usize >= states {
                return Err(r.corrupt(format!("replay.codes[{k}] is {v}, not a state of this game")));
            }
        }
    }
    let actors = |prefix: &str| -> Result<Vec<crate::mlp::Mlp>, CheckpointError> {
        (0..n).map(|i| r.network(&format!("{prefix}.actor.{i}"), od, t.game.n_moves())).collect()
    };
    let snapshots = count(r, lj, "snapshots")? as usize;
    let league = t.league.as_mut().expect("checked above");
    league.snapshots = (0..snapshots)
        .map(|k| actors(&format!("league.snapshot.{k}")).map(std::sync::Arc::new))
        .collect::<Result<_, _>>()?;
    league.best_response_of = match lj.get("best_response_of").and_then(Value::as_bool) {
        Some(true) => Some(std::sync::Arc::new(actors("league.best_response_of")?)),
        _ => None,
    };
    // The learned oracle's networks, where the configuration's league learns its best
    // responses (their layers are the configuration's).
    let saved_q = lj.get("learned_q").and_then(Value::as_bool) == Some(true);
    if saved_q != (league.learned_oracle() && league.best_response_of.is_some()) {
        return Err(r.mismatch(if saved_q {
            "the checkpoint's league learned its best responses, and this configuration's tabulates them (train.league.oracle)".into()
        } else {
            "this configuration's league learns its best responses, and the checkpoint holds none (train.league.oracle)".into()
        }));
    }
    if saved_q {
        let c = &league.config.learned_br;
        let q = |name: &str, side| -> Result<std::sync::Arc<crate::mlp::Mlp>, CheckpointError> {
            let want = c.q_sizes(&t.game, side).map_err(|e| r.mismatch(e.to_string()))?;
            Ok(std::sync::Arc::new(r.network_of(name, &want, "train.league.learned_br")?))
        };
        let evader = q("league.learned_q.evader", pursuit_env::Side::Evader)?;
        let pursuers = q("league.learned_q.pursuers", pursuit_env::Side::Pursuers)?;
        league.learned_q = Some([evader, pursuers]);
    }
    let codes = r.u8s("league.matchups", g * 2)?;
    for e in 0..g {
        let fixed = match codes[2 * e] {
            0 => None,
            1 => Some(pursuit_env::Side::Pursuers),
            2 => Some(pursuit_env::Side::Evader),
            c => return Err(r.corrupt(format!("league matchup side {c}"))),
        };
        let opponent = Opponent::from_code(codes[2 * e + 1])
            .filter(|o| !matches!(o, Opponent::Snapshot(k) if *k >= snapshots))
            .ok_or_else(|| r.corrupt(format!("league opponent {}", codes[2 * e + 1])))?;
        league.matchups[e] = Matchup { fixed, opponent };
    }
    let pending = r.u8s("league.pending", g * n)?;
    for e in 0..g {
        let row = &pending[e * n..(e + 1) * n];
        league.pending[e] = match league.matchups[e].fixed {
            Some(_) if row.iter().all(|&p| p == crate::replay::NEXT_LEARNER) => None,
            Some(side) => Some(
                side.agents(&t.game)
                    .map(|a| {
                        t.game.move_at(usize::from(row[a])).ok_or_else(|| {
                            r.corrupt(format!("league.pending holds {} for game {e}, not a move", row[a]))
                        })
                    })
                    .collect::<Result<_, _>>()?,
            ),
            None => None,
        };
    }
    league.rng = rng_from(r, &lj["rng"], "league")?;
    league.next_snapshot = count(r, lj, "next_snapshot")?;
    league.next_best_response = count(r, lj, "next_best_response")?;
    league.restore(&t.game).map_err(|e| r.mismatch(e.to_string()))?;
    if let Some(e) = league.unplayable() {
        return Err(r.corrupt(format!(
            "league.matchups gives game {e} a fixed {} opponent that the league cannot build",
            league.matchups[e].opponent.name()
        )));
    }
    Ok(())
}
