//! Criterion benchmark of the environment step with observations and rewards.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pursuit_env::bench::EnvBench;
use std::hint::black_box;

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("env");
    let mut b = EnvBench::new(pursuit_env::GameConfig::default().validate().unwrap(), 1);
    let steps = 10_000;
    group.throughput(Throughput::Elements((steps * b.n_agents()) as u64));
    group.bench_function("step_observe_reward_10x10", |bench| bench.iter(|| black_box(b.run(steps))));
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
