//! Training lifts the pursuers' success against a random evader clearly above untrained actors.

use pursuit_env::players::RandomPlayer;
use pursuit_env::{GameConfig, Side, simulate};
use pursuit_marl::config::TrainConfig;
use pursuit_marl::player::LearnedPlayer;
use pursuit_marl::trainer::Trainer;
use std::sync::Arc;

fn small() -> (pursuit_env::Game, TrainConfig) {
    let game = GameConfig { width: 6, height: 5, max_steps: 20, ..GameConfig::default() }.validate().unwrap();
    let config = TrainConfig {
        episodes: 1,
        n_envs: 16,
        hidden: 64,
        batch: 256,
        buffer: 50_000,
        warmup: 2_000,
        update_every: 32,
        ..TrainConfig::default()
    };
    (game, config)
}

fn success_vs_random(trainer: &Trainer, games: usize) -> f64 {
    let actors = Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect::<Vec<_>>());
    let pursuers = LearnedPlayer::new("learned".into(), Side::Pursuers, actors);
    let records = simulate(&trainer.game, &pursuers, &RandomPlayer::new(Side::Evader), games, 99, &|| {});
    records.iter().filter(|r| r.outcome.captured).count() as f64 / games as f64
}

#[test]
fn a_short_training_beats_untrained_actors() {
    for seed in [1u64, 2, 3] {
        let (game, config) = small();
        let mut trainer = Trainer::new(game, config, seed).unwrap();
        let before = success_vs_random(&trainer, 300);
        let t0 = std::time::Instant::now();
        while trainer.episodes < 2_500 {
            trainer.step();
        }
        let after = success_vs_random(&trainer, 300);
        eprintln!(
            "seed {seed}: {before:.3} -> {after:.3} in {:.1} s, {} updates",
            t0.elapsed().as_secs_f64(),
            trainer.updates
        );
        assert!(after > before + 0.15, "seed {seed}: success {before} before, {after} after training");
    }
}

#[test]
fn the_same_seed_gives_identical_weights_with_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (game, config) = small();
            let mut trainer = Trainer::new(game, config, 7).unwrap();
            while trainer.updates < 20 {
                trainer.step();
            }
            trainer
                .agents
                .iter()
                .flat_map(|a| {
                    [a.actor.params.clone(), a.critic.params.clone(), a.target_critic.params.clone()]
                })
                .collect::<Vec<_>>()
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one == two, "weights differ between 1 and 2 threads");
    let (game, config) = small();
    let mut other = Trainer::new(game, config, 8).unwrap();
    while other.updates < 20 {
        other.step();
    }
    assert_ne!(other.agents[0].actor.params, one[0], "another seed gives other weights");
}

#[test]
fn a_bad_hyperparameter_is_refused_with_its_rule() {
    let (game, mut config) = small();
    config.gamma = 1.5;
    let err = Trainer::new(game.clone(), config, 1).err().unwrap().to_string();
    assert!(err.contains("train.gamma") && err.contains("[0, 1]"), "{err}");
    let (_, mut config) = small();
    config.buffer = 10;
    let err = Trainer::new(game, config, 1).err().unwrap().to_string();
    assert!(err.contains("train.buffer"), "{err}");
}
