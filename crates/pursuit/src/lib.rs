//! The toolkit as a library: what every front end (the `pursuit` binary, the Python binding, a
//! sweep runner) needs above the four engine crates.
//!
//! - [`scenario`]: a scenario file (`configs/*.toml`) read and checked, with `--set` overrides;
//! - [`analyze`]: the behaviour analysis of a folder of games into an output folder;
//! - [`players`]: the players named on the command line (`greedy`, `optimal`,
//!   `best-response`, `learned:RUN_DIR`, ...), parsed into a [`players::PlayerSpec`] and built
//!   by whichever crate implements them;
//! - [`sweep`]: the sweep model (the sweep file, its jobs and their folders, what a finished
//!   job measured), for `pursuit report` and the Ray runner alike;
//! - [`uncertainty`]: numbers over seeds with their intervals, by rliable's methods.
//!
//! The engine crates below stay independent of one another where they can: `pursuit-env` (the
//! game, free of ML and plotting), `pursuit-solver` (the exact solver), `pursuit-marl`
//! (MADDPG) and `pursuit-analysis` (the behaviour analysis).

pub mod analyze;
pub mod players;
pub mod scenario;
pub mod sweep;
pub mod uncertainty;

/// An error and its causes on one line, as every front end reports them (the binary after
/// `error: `, the Python binding as the exception's message): the chain joined by `: `, each
/// cause on one line, and a cause that its context already quotes in full not repeated.
pub fn error_line(err: &anyhow::Error) -> String {
    let mut chain: Vec<String> = Vec::new();
    for cause in err.chain() {
        let text = cause.to_string().replace('\n', " ");
        if chain.last().is_some_and(|last: &String| last.ends_with(&text)) {
            continue;
        }
        chain.push(text);
    }
    chain.join(": ")
}
