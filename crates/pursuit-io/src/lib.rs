//! # Files and folders safe with the user's data
//!
//! What every pursuit command that reads or writes files keeps to, apart from any game:
//!
//! - [`files`]: one file written atomically (a synced temporary sibling renamed into place)
//!   and read only up to a size limit, so `/dev/zero` given as a configuration ends in an
//!   error, not in memory running out; typed JSON files ([`files::read_json`]).
//! - [`output`]: output folders. A command claims its folder before any work, holds a lock
//!   against a second writer, fills it beside its place and renames it in (or writes it in
//!   place and resumably), marks it with the [`output::Kind`] of folder and every file it
//!   wrote, and replaces only a folder of its own kind that holds nothing else.
//! - [`limits`]: the memory budget that every large allocation is estimated against first.
//!
//! The game crate (`pursuit-env`) and every crate above it use these; none of them writes a
//! folder any other way.

pub mod files;
pub mod limits;
pub mod output;
