//! What this machine can hold: every large allocation (a replay buffer, the solver's tables, a
//! feature matrix) is estimated first and refused with a clear message when it exceeds the
//! memory budget, instead of ending in an abort when the allocator fails. What one command
//! holds at once is checked as one sum ([`check_memory_parts`]): a league's trainer, solution,
//! teacher and best responses together, not each alone.
//!
//! The budget is three quarters of the memory this process may use: the machine's physical
//! memory (`MemTotal` of `/proc/meminfo`; 8 GiB where that cannot be read), or less where the
//! process runs in a container or a cluster job with a memory limit (the cgroup's
//! `memory.max`, or `memory.limit_in_bytes` of cgroup v1). The environment variable
//! `PURSUIT_MEMORY_LIMIT` sets it instead: a number of bytes, or one with a binary unit (`8G`,
//! `512M`, `16GiB`), for a cluster job's share of a machine and for tests; a value that is not
//! one is an error, never ignored.

use crate::files::bytes_text;
use thiserror::Error;

/// The environment variable that sets the budget.
pub const LIMIT_VARIABLE: &str = "PURSUIT_MEMORY_LIMIT";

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

/// Why a large allocation is refused.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum MemoryError {
    /// It does not fit the budget.
    #[error(transparent)]
    TooLarge(#[from] TooLarge),
    /// `PURSUIT_MEMORY_LIMIT` is not a number of bytes.
    #[error(
        "{LIMIT_VARIABLE}={value:?} is not a memory size: give a number of bytes (8000000000) or one with a binary unit (8G, 512M, 16GiB)"
    )]
    BadLimit {
        /// The variable's value.
        value: String,
    },
}

/// The memory budget in bytes and where it comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Bytes.
    pub bytes: u64,
    /// Where it comes from, in words.
    pub source: String,
}

/// Parses a memory size: digits, optionally followed by `K`, `M`, `G` or `T` (powers of 1024,
/// with an optional `iB` or `B`).
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let digits = t.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    let number: u64 = t[..digits].parse().ok()?;
    let shift = match t[digits..].trim_start() {
        "" | "B" => 0,
        "K" | "k" | "KB" | "KiB" | "kB" => 10,
        "M" | "MB" | "MiB" => 20,
        "G" | "GB" | "GiB" => 30,
        "T" | "TB" | "TiB" => 40,
        _ => return None,
    };
    number.checked_mul(1u64 << shift)
}

/// The memory budget: three quarters of what this process may use, or `PURSUIT_MEMORY_LIMIT`.
pub fn memory_budget() -> Result<Budget, MemoryError> {
    if let Some(value) = std::env::var_os(LIMIT_VARIABLE) {
        let text = value.to_string_lossy().into_owned();
        return match parse_size(&text) {
            Some(bytes) if bytes > 0 => Ok(Budget { bytes, source: LIMIT_VARIABLE.into() }),
            _ => Err(MemoryError::BadLimit { value: text }),
        };
    }
    let physical = physical_memory();
    let (total, what) = match (physical, cgroup_limit()) {
        (Some(p), Some(c)) if c < p => {
            (c, format!("this process's memory limit (cgroup) of {}", bytes_text(c)))
        }
        (Some(p), _) => (p, format!("this machine's {}", bytes_text(p))),
        (None, Some(c)) => (c, format!("this process's memory limit (cgroup) of {}", bytes_text(c))),
        (None, None) => {
            return Ok(Budget {
                bytes: 8 << 30,
                source: "a default; this machine's memory is unknown".into(),
            });
        }
    };
    Ok(Budget { bytes: total / 4 * 3, source: format!("3/4 of {what}") })
}

fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The memory limit of this process's cgroup (v2 `memory.max`, or v1
/// `memory.limit_in_bytes`), if it has one.
fn cgroup_limit() -> Option<u64> {
    let own = std::fs::read_to_string("/proc/self/cgroup").unwrap_or_default();
    cgroup_limit_of(&own, |path| std::fs::read_to_string(path).ok())
}

/// The memory limit that the cgroup lines `own` (`/proc/self/cgroup`) lead to, with `read`
/// reading a file of `/sys/fs/cgroup`: the least of the limits found at the cgroup's own
/// folder and at the hierarchy's root (a container's namespace shows its cgroup as the root).
fn cgroup_limit_of(own: &str, read: impl Fn(&str) -> Option<String>) -> Option<u64> {
    let mut candidates = Vec::new();
    for line in own.lines() {
        // `0::/path` (v2) or `N:memory:/path` (v1).
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next(), parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        let path = path.trim_start_matches('/');
        if controllers.is_empty() {
            candidates.push(format!("/sys/fs/cgroup/{path}/memory.max"));
            candidates.push("/sys/fs/cgroup/memory.max".into());
        } else if controllers.split(',').any(|c| c == "memory") {
            candidates.push(format!("/sys/fs/cgroup/memory/{path}/memory.limit_in_bytes"));
            candidates.push("/sys/fs/cgroup/memory/memory.limit_in_bytes".into());
        }
    }
    candidates
        .iter()
        .filter_map(|p| read(p))
        .filter_map(|t| t.trim().parse::<u64>().ok()) // "max" (no limit) does not parse
        .filter(|&b| b < (1 << 60)) // v1 writes a huge number for "no limit"
        .min()
}

/// One part of what a command holds at once: what it is, and its estimate in bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    /// What it is, naming the setting it comes from where there is one.
    pub what: String,
    /// Bytes.
    pub bytes: u64,
}

impl Part {
    /// A part of `bytes` bytes.
    pub fn new(what: impl Into<String>, bytes: u64) -> Self {
        Self { what: what.into(), bytes }
    }
}

/// Checks that `needs` bytes for `what` fit the budget; `hint` says what to change.
pub fn check_memory(what: impl Into<String>, needs: u64, hint: &str) -> Result<(), MemoryError> {
    let budget = memory_budget()?;
    if needs <= budget.bytes {
        return Ok(());
    }
    let hint = if hint.is_empty() { String::new() } else { format!("; {hint}") };
    Err(TooLarge { what: what.into(), needs, budget: budget.bytes, source_of_budget: budget.source, hint }
        .into())
}

/// Checks that the parts a command holds at once fit the budget together: `what` names the
/// whole, and the message lists the parts, largest first.
pub fn check_memory_parts(what: &str, parts: &[Part], hint: &str) -> Result<(), MemoryError> {
    let needs = parts.iter().fold(0u64, |s, p| s.saturating_add(p.bytes));
    let mut shown: Vec<&Part> = parts.iter().filter(|p| p.bytes > 0).collect();
    shown.sort_by_key(|p| std::cmp::Reverse(p.bytes));
    let list: Vec<String> = shown.iter().map(|p| format!("{} {}", p.what, bytes_text(p.bytes))).collect();
    check_memory(format!("{what} ({})", list.join(", ")), needs, hint)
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
        let budget = memory_budget().unwrap();
        assert!(budget.bytes >= 1 << 20);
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

    #[test]
    fn sizes_are_bytes_or_binary_units_and_nothing_else() {
        for (text, bytes) in [
            ("1000000", Some(1_000_000)),
            ("4G", Some(4 << 30)),
            ("1M", Some(1 << 20)),
            ("16GiB", Some(16 << 30)),
            (" 512 MB ", Some(512 << 20)),
            ("1e6", None),
            ("1_000_000", None),
            ("-5", None),
            ("abc", None),
            ("", None),
            ("4X", None),
            ("99999999999999999999", None),
            ("99999999999T", None),
        ] {
            assert_eq!(parse_size(text), bytes, "{text:?}");
        }
    }

    #[test]
    fn a_containers_cgroup_limit_is_read() {
        let files = |entries: &'static [(&'static str, &'static str)]| {
            move |p: &str| entries.iter().find(|(k, _)| *k == p).map(|(_, v)| (*v).to_owned())
        };
        let v2 = files(&[
            ("/sys/fs/cgroup/job/memory.max", "4294967296\n"),
            ("/sys/fs/cgroup/memory.max", "max\n"),
        ]);
        assert_eq!(cgroup_limit_of("0::/job\n", v2), Some(4 << 30));
        let v1 = files(&[("/sys/fs/cgroup/memory/memory.limit_in_bytes", "9223372036854771712\n")]);
        assert_eq!(cgroup_limit_of("5:memory:/\n4:cpu:/\n", v1), None, "v1's no-limit value");
        let v1 = files(&[("/sys/fs/cgroup/memory/slurm/memory.limit_in_bytes", "2147483648")]);
        assert_eq!(cgroup_limit_of("5:cpuacct,memory:/slurm\n", v1), Some(2 << 30));
        assert_eq!(cgroup_limit_of("", files(&[])), None);
    }

    #[test]
    fn parts_are_checked_together() {
        let budget = memory_budget().unwrap().bytes;
        let half = Part::new("the half", budget / 2 + 1);
        assert!(check_memory_parts("one", std::slice::from_ref(&half), "").is_ok());
        let err =
            check_memory_parts("both", &[half.clone(), Part::new("the other half", budget / 2 + 1)], "")
                .unwrap_err()
                .to_string();
        assert!(err.starts_with("both (the half ") && err.contains("the other half"), "{err}");
    }
}
