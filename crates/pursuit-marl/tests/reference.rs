//! Adam and one full MADDPG update against PyTorch.
//!
//! The reference values in `tests/reference/update.json` come from the repo's PyTorch version
//! of the update:
//!
//! ```sh
//! python3 bench/maddpg_torch.py --reference crates/pursuit-marl/tests/reference/update.json
//! ```
//!
//! (PyTorch 2.15.0 on CPU.) The script builds networks and a batch from the closed-form values
//! below (the same formulas in both languages), makes one update of agent 1 of 3, and records
//! the losses, the clipped gradients and every parameter afterwards; it also runs
//! `torch.optim.Adam` alone for three steps on fixed gradients.

use pursuit_marl::adam::Adam;
use pursuit_marl::agent::{Agent, Batch};
use pursuit_marl::config::TrainConfig;
use pursuit_marl::mlp::Mlp;
use rand::SeedableRng;
use serde_json::Value;

fn reference() -> Value {
    serde_json::from_str(include_str!("reference/update.json")).unwrap()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect()
}

/// `n * fn(a * j + b)` for `j` in `0..k`, computed in f64 and rounded as Python's floats are.
fn closed_form(n: f64, k: usize, a: f64, b: f64, f: fn(f64) -> f64) -> Vec<f32> {
    (0..k).map(|j| ((f(a * j as f64 + b)) as f32) * n as f32).collect()
}

fn one_hot_rows(rows: usize, agents: usize, f: impl Fn(usize, usize) -> usize) -> Vec<f32> {
    let mut out = vec![0.0; rows * agents * 5];
    for r in 0..rows {
        for j in 0..agents {
            out[r * agents * 5 + j * 5 + f(r, j)] = 1.0;
        }
    }
    out
}

/// Element-wise closeness; returns the largest absolute difference.
fn close(what: &str, ours: &[f32], theirs: &[f32], tol: f32) -> f32 {
    assert_eq!(ours.len(), theirs.len(), "{what}: lengths");
    let mut worst = 0.0f32;
    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
        let d = (a - b).abs();
        assert!(d <= tol * (1.0 + b.abs()), "{what}[{k}]: ours {a}, PyTorch {b}");
        worst = worst.max(d);
    }
    worst
}

#[test]
fn adam_matches_torch_optim_adam() {
    let r = reference();
    let mut p = vec![1.0f32, -2.0, 0.5, 0.0];
    let mut adam = Adam::new(4, 0.1);
    let grads = [[0.3f32, -4.0, 0.0, 1e-3], [0.25, 2.0, -1.0, 1e-3], [-0.75, 0.5, 2.0, -5.0]];
    for (step, g) in grads.iter().enumerate() {
        adam.step(&mut p, g);
        close(&format!("Adam step {}", step + 1), &p, &floats(&r["adam"][step]), 1e-6);
    }
}

#[test]
fn one_update_matches_pytorch() {
    let r = reference();
    let (n, od, hidden, b, i) = (3usize, 6usize, 16usize, 8usize, 1usize);
    let sd = n * od;
    let ci = sd + 5 * n;
    let config = pursuit_env::Valid::new(TrainConfig { hidden, ..TrainConfig::default() }).unwrap();
    let mut init = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut agent = Agent::new(od, 5, ci, &config, &mut init, rand_chacha::ChaCha8Rng::seed_from_u64(0));
    // Parameter k of each network = 0.2 sin(0.37 k + phase).
    let set = |net: &mut Mlp, phase: f64| {
        let k = net.n_params();
        net.params = closed_form(0.2, k, 0.37, phase, f64::sin);
    };
    set(&mut agent.actor, 0.1);
    set(&mut agent.critic, 0.2);
    set(&mut agent.target_actor, 0.3);
    set(&mut agent.target_critic, 0.4);
    let batch = Batch {
        size: b,
        states: closed_form(1.0, b * sd, 0.13, 0.5, f64::sin),
        actions: one_hot_rows(b, n, |r, j| (r + 2 * j) % 5),
        rewards: (0..b).flat_map(|r| (0..n).map(move |j| (((r + j) % 3) as f32 - 1.0) * 0.5)).collect(),
        next_states: closed_form(1.0, b * sd, 0.11, 0.0, f64::cos),
        next_actions: one_hot_rows(b, n, |r, j| (3 * r + j) % 5),
        done: (0..b).map(|r| if r % 4 == 3 { 1.0 } else { 0.0 }).collect(),
    };
    let noise = closed_form(0.5, b * 5, 1.7, 0.0, f64::sin);
    let stats = agent.update_with_noise(i, &batch, None, od, &config, &noise);
    let (cl, al) = (r["critic_loss"].as_f64().unwrap() as f32, r["actor_loss"].as_f64().unwrap() as f32);
    assert!(
        (stats.critic_loss - cl).abs() < 1e-5 * (1.0 + cl.abs()),
        "critic loss {} vs {cl}",
        stats.critic_loss
    );
    assert!(
        (stats.actor_loss - al).abs() < 1e-5 * (1.0 + al.abs()),
        "actor loss {} vs {al}",
        stats.actor_loss
    );
    // After Adam's first step m = (1 - beta1) g: the clipped gradients, recovered.
    let grad = |m: &[f32]| m.iter().map(|v| v / 0.1).collect::<Vec<f32>>();
    close("critic gradient", &grad(&agent.critic_opt.m), &floats(&r["critic_grad"]), 1e-5);
    close("actor gradient", &grad(&agent.actor_opt.m), &floats(&r["actor_grad"]), 1e-5);
    // Every parameter afterwards. Adam's first step moves each parameter by about lr times the
    // sign of its gradient, so a gradient within rounding of zero could move either way; none
    // here is (the gradients above agree), and the parameters agree to float precision.
    close("actor", &agent.actor.params, &floats(&r["actor"]), 1e-5);
    close("critic", &agent.critic.params, &floats(&r["critic"]), 1e-5);
    close("target actor", &agent.target_actor.params, &floats(&r["target_actor"]), 1e-5);
    close("target critic", &agent.target_critic.params, &floats(&r["target_critic"]), 1e-5);
}

/// Set in a child run of this test binary: the kernel `gemm` must choose there.
const CHILD: &str = "PURSUIT_EXPECT_KERNEL";

#[test]
fn the_kernel_is_the_one_this_processor_supports() {
    match std::env::var(CHILD) {
        Ok(expected) => assert_eq!(pursuit_marl::linalg::kernel(), expected),
        Err(_) => {
            let avx512 = std::arch::is_x86_feature_detected!("avx512f");
            let fma = std::arch::is_x86_feature_detected!("fma");
            let expected = if avx512 {
                "avx512f"
            } else if fma {
                "fma"
            } else {
                "scalar"
            };
            assert_eq!(pursuit_marl::linalg::kernel(), expected);
        }
    }
}

/// The same binary on processors without AVX-512 (and without AVX2): under `qemu-x86_64`
/// emulating a Haswell (AVX2 + FMA) and a baseline x86-64, `gemm` must take its AVX2 and its
/// scalar kernels, and the update must still match PyTorch to the same tolerance. (QEMU does not
/// emulate AVX-512; on a processor that has it, the tests above run that path natively.)
/// Skipped without `qemu-x86_64`, unless `PURSUIT_REQUIRE_QEMU` is set (as `.ci/run` does).
#[test]
fn the_update_matches_pytorch_on_every_kernel_path() {
    if std::env::var_os(CHILD).is_some() {
        return;
    }
    let qemu = std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .map(|d| d.join("qemu-x86_64"))
        .find(|p| p.is_file());
    let Some(qemu) = qemu else {
        assert!(
            std::env::var_os("PURSUIT_REQUIRE_QEMU").is_none(),
            "PURSUIT_REQUIRE_QEMU is set but qemu-x86_64 is not on PATH"
        );
        eprintln!("skipped: qemu-x86_64 is not installed (Debian's qemu-user)");
        return;
    };
    let me = std::env::current_exe().unwrap();
    for (cpu, kernel) in [("Haswell", "fma"), ("qemu64", "scalar")] {
        let out = std::process::Command::new(&qemu)
            .args(["-cpu", cpu])
            .arg(&me)
            .args(["--exact", "--test-threads", "1"])
            .args([
                "one_update_matches_pytorch",
                "adam_matches_torch_optim_adam",
                "the_kernel_is_the_one_this_processor_supports",
            ])
            .env(CHILD, kernel)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "on a {cpu} ({kernel}):\n{text}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(text.contains("3 passed"), "on a {cpu}: {text}");
    }
}
