//! Output folders that are safe with the user's files.
//!
//! Every command that writes results writes one *output folder* and keeps four rules:
//!
//! 1. **It writes only there.** Besides the folder itself, only two hidden names beside it are
//!    touched while it works: the lock `.NAME.pursuit-lock` and the temporary `.NAME.tmp-PID`
//!    that an atomic write fills before renaming it into place. Both are removed when the
//!    command ends; the next writer of the same folder removes what a killed one left, and
//!    only what carries pursuit's marker.
//! 2. **One writer at a time.** Every writer holds an operating-system lock (released when the
//!    process ends, even by a kill): a folder written whole locks `.NAME.pursuit-lock` beside
//!    it, and the folder's own `.pursuit-lock` when it replaces one; a folder written in place
//!    (a training run, a suite) locks its own `.pursuit-lock`. A second writer is refused with
//!    the first one's process id and command instead of interleaving with it.
//! 3. **It replaces only what it wrote.** A folder may be replaced (`--overwrite`) only if it
//!    holds the marker [`MARKER`] of the same [`Kind`] of folder, every file in it is one the marker lists
//!    (or lies in a nested folder with a marker of its own that passes the same test, such as
//!    the `analysis/` folder of a folder of games), it holds no symbolic link, it is not `/`,
//!    the home folder, the working folder or one of its ancestors, and it holds no input of the
//!    command. This is checked when the folder is claimed and again just before it is replaced.
//! 4. **Replacing is atomic.** The new folder is filled beside the old one, synced to the disk
//!    and renamed into place when complete; the old one is removed only then. A killed or
//!    failed run, or a power cut, leaves the old folder as it was.
//!
//! [`OutputDir`] enforces all four: [`OutputDir::create`] for a folder written whole (checked,
//! locked, filled by [`OutputDir::write`]), [`OutputDir::open`] for one written in place over a
//! long time.
//!
//! One file per concept: [`marker`] (the marker and the kinds of folder), [`names`] (resolved
//! paths and the hidden names beside a folder), [`lock`] (the lock against a second writer),
//! [`claim`] (claiming, filling, replacing).

pub mod claim;
pub mod lock;
pub mod marker;
pub mod names;

pub use claim::{OutputDir, add_to_marker, check_replaceable, settle};
pub use marker::{INNER_LOCK, Kind, MARKER, Marker};
pub use names::resolve;

use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why an output folder cannot be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The path names something that is not a folder.
    #[error("{0} exists and is not a folder: the output must be a folder (choose another path)")]
    NotAFolder(PathBuf),
    /// The folder exists and replacing it was not asked for.
    #[error("{0} already exists (choose another folder, or overwrite it)")]
    AlreadyExists(PathBuf),
    /// The folder is one that is never replaced.
    #[error("refusing to replace {path}: it is {what}")]
    Protected {
        /// The folder.
        path: PathBuf,
        /// What it is: the root, the home folder, the working folder or an ancestor of it.
        what: &'static str,
    },
    /// The folder has no marker: pursuit did not write it.
    #[error(
        "refusing to replace {0}: pursuit did not write it (it has no {MARKER}); remove it yourself or choose another folder"
    )]
    NotOurs(PathBuf),
    /// The folder holds files that pursuit did not write.
    #[error(
        "refusing to replace {path}: it holds files pursuit did not write ({files}); move them out or choose another folder"
    )]
    ForeignFiles {
        /// The folder.
        path: PathBuf,
        /// Some of the files, comma-separated.
        files: String,
    },
    /// The folder is, or holds, an input of the command.
    #[error("refusing to replace {path}: {}", input_text(path, input))]
    ContainsInput {
        /// The folder.
        path: PathBuf,
        /// The input inside it.
        input: PathBuf,
    },
    /// The path given is a symbolic link.
    #[error("refusing to replace {0}: it is a symbolic link (name the folder it points to instead)")]
    IsSymlink(PathBuf),
    /// The folder holds a symbolic link, which pursuit never writes.
    #[error(
        "refusing to replace {path}: it holds a symbolic link, {link}, which pursuit never writes; remove it or choose another folder"
    )]
    HoldsSymlink {
        /// The folder.
        path: PathBuf,
        /// The link, relative to the folder.
        link: String,
    },
    /// A file in pursuit's place for its lock is not pursuit's lock.
    #[error("{0} is not a lock file of pursuit (remove it if it is not yours)")]
    NotALock(PathBuf),
    /// Another process writes the folder.
    #[error(
        "{path} is being written by another pursuit process ({holder}); wait for it to finish or choose another folder"
    )]
    Locked {
        /// The folder.
        path: PathBuf,
        /// Who holds the lock: process id and command.
        holder: String,
    },
    /// The folder is of another kind than the command writes.
    #[error(
        "{path} is a `{found}` folder (written by `pursuit {command}`), not a `{expected}` folder: a command replaces or continues only a folder of the kind it writes"
    )]
    WrongKind {
        /// The folder.
        path: PathBuf,
        /// Its kind.
        found: String,
        /// The command that wrote it.
        command: String,
        /// The kind the command writes.
        expected: &'static str,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
}

fn input_text(path: &Path, input: &Path) -> String {
    if path == input {
        "it is an input of this command, which replacing it would delete".into()
    } else {
        format!("it holds {}, an input of this command, which replacing it would delete", input.display())
    }
}
