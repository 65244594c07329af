//! Criterion benchmarks of the MADDPG hot paths on the paper's game: one update of all three
//! agents at batch 1024 (the figure `pursuit bench update` prints, and `bench/maddpg_torch.py`
//! measures in PyTorch), and batch-1 inference of the three actors for one game step.
use criterion::{Criterion, criterion_group, criterion_main};
use pursuit_marl::config::TrainConfig;
use pursuit_marl::mlp::Workspace;
use pursuit_marl::trainer::Trainer;
use std::hint::black_box;

fn update(c: &mut Criterion) {
    let game = pursuit_env::GameConfig::default().validate().unwrap();
    let config = TrainConfig { warmup: 1024, buffer: 100_000, ..TrainConfig::default() };
    let mut trainer = Trainer::new(game, config, 1).unwrap();
    while trainer.updates == 0 {
        trainer.step().expect("a self-play round");
    }
    let mut group = c.benchmark_group("maddpg");
    group.sample_size(30);
    group.bench_function("update_3_agents_batch_1024", |b| b.iter(|| black_box(trainer.update())));
    let actors: Vec<_> = trainer.agents.iter().map(|a| a.actor.clone()).collect();
    let mut ws: Vec<Workspace> = actors.iter().map(|_| Workspace::default()).collect();
    let obs = [0.1f32, -0.3, 0.5, 0.2, -0.4, 0.0];
    group.bench_function("inference_3_actors_batch_1", |b| {
        b.iter(|| {
            for (actor, ws) in actors.iter().zip(&mut ws) {
                black_box(actor.forward(black_box(&obs), 1, ws));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, update);
criterion_main!(benches);
