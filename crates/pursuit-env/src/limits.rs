//! What this machine can hold: every large allocation (a replay buffer, the solver's tables, a
//! feature matrix) is estimated first and refused with a clear message when it exceeds the
//! memory budget, instead of ending in an abort when the allocator fails.
//!
//! The budget is three quarters of the machine's physical memory (`MemTotal` of
//! `/proc/meminfo`; 8 GiB where that cannot be read), or the number of bytes in the environment
//! variable `PURSUIT_MEMORY_LIMIT` when it is set (for a cluster job's share of a machine, and
//! for tests).

use crate::files::bytes_text;
use thiserror::Error;

/// A request for more memory than the budget.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("{what} needs about {} of memory, more than the budget of {} ({source_of_budget}){hint}", bytes_text(*needs), bytes_text(*budget))]
pub struct TooLarge {
    /// What was asked for, naming the setting: `train.buffer = 100000000 (the replay buffer)`.
    pub what: String,
    /// The estimate, bytes.
    pub needs: u64,
    /// The budget, bytes.
    pub budget: u64,
    /// Where the budget comes from.
    pub source_of_budget: String,
    /// What to do about it, with a leading separator, or empty.
    pub hint: String,
}

/// The memory budget in bytes and where it comes from.
pub fn memory_budget() -> (u64, String) {
    let set = std::env::var_os("PURSUIT_MEMORY_LIMIT");
    if let Some(bytes) = set.as_ref().and_then(|v| v.to_str()).and_then(|s| s.trim().parse::<u64>().ok()) {
        return (bytes, "PURSUIT_MEMORY_LIMIT".into());
    }
    match physical_memory() {
        Some(total) => (total / 4 * 3, format!("3/4 of this machine's {}", bytes_text(total))),
        None => (8 << 30, "a default; this machine's memory is unknown".into()),
    }
}

fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Checks that `needs` bytes for `what` fit the budget; `hint` says what to change.
pub fn check_memory(what: impl Into<String>, needs: u64, hint: &str) -> Result<(), TooLarge> {
    let (budget, source_of_budget) = memory_budget();
    if needs <= budget {
        return Ok(());
    }
    let hint = if hint.is_empty() { String::new() } else { format!("; {hint}") };
    Err(TooLarge { what: what.into(), needs, budget, source_of_budget, hint })
}

/// The most worker threads accepted by `--threads`.
pub const MAX_THREADS: usize = 1024;

/// Checks a `--threads` value: 1 to [`MAX_THREADS`].
pub fn check_threads(threads: usize) -> Result<(), String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if threads == 0 || threads > MAX_THREADS {
        return Err(format!(
            "--threads {threads}: give 1 to {MAX_THREADS} worker threads (this machine has {cores} cores; more threads than cores do not make the work faster)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_is_read_and_enforced() {
        let (budget, _) = memory_budget();
        assert!(budget >= 1 << 20);
        assert!(check_memory("x", 1, "").is_ok());
        let err = check_memory("train.buffer = 1e12 (the replay buffer)", u64::MAX, "lower it").unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("train.buffer") && msg.contains("more than the budget") && msg.ends_with("lower it"),
            "{msg}"
        );
        assert!(check_threads(0).is_err() && check_threads(100_000).unwrap_err().contains("1 to 1024"));
        assert!(check_threads(2).is_ok());
    }
}
