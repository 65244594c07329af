//! Criterion benchmark of the exact solver on the paper's 10 x 10 game and on 7 x 7.
use criterion::{Criterion, criterion_group, criterion_main};
use pursuit_env::GameConfig;
use std::hint::black_box;

fn solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("solver");
    group.sample_size(10);
    for side in [7u32, 10] {
        let game = GameConfig { width: side, height: side, ..GameConfig::default() }.validate().unwrap();
        group.bench_function(format!("solve_{side}x{side}"), |b| {
            b.iter(|| black_box(pursuit_solver::solve(&game).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, solve);
criterion_main!(benches);
