//! The marker of a folder pursuit wrote ([`MARKER`]): what kind of folder it is, which command
//! wrote it, and every file it wrote. The marker is what lets a later command replace or
//! continue the folder, and nothing without one is ever replaced.

use serde::{Deserialize, Serialize};
use std::fs;
use std::io;
use std::path::Path;

/// The marker file of every folder pursuit writes: JSON naming the folder's kind and the
/// command that wrote it, and listing the files it wrote.
pub const MARKER: &str = ".pursuit-output.json";

/// The lock file inside a folder.
pub const INNER_LOCK: &str = ".pursuit-lock";

/// The largest marker file read (bytes): a marker lists file names, never megabytes of them.
const MARKER_LIMIT: u64 = 4 << 20;

/// What an output folder holds, apart from the command that wrote it: a folder of games is of
/// kind `games` whether `pursuit simulate`, `pursuit eval` or Python's `records.write` wrote it.
/// A command replaces or continues only a folder of the kind it writes.
///
/// Each kind is declared once, by the crate that writes its folders (`pursuit_env::records`
/// the games, `pursuit_marl::run` the training run, and so on), with the files of a folder
/// written in place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kind {
    /// The name recorded in the marker, e.g. `games`.
    pub name: &'static str,
    /// The files of a folder written in place over a long time (a training run, a suite),
    /// listed by its marker before they all exist, and owned by the folder's writer even where
    /// an older marker left one out. Empty for a folder written whole, whose marker lists what
    /// it holds when it is complete.
    pub files: &'static [&'static str],
}

impl Kind {
    /// A kind of folder written whole: filled beside its place and renamed into it.
    pub const fn whole(name: &'static str) -> Self {
        Self { name, files: &[] }
    }

    /// A kind of folder written in place, whose files are `files` (`name/` a nested folder
    /// with a marker of its own).
    pub const fn in_place(name: &'static str, files: &'static [&'static str]) -> Self {
        Self { name, files }
    }
}

fn complete_default() -> bool {
    true
}

/// The contents of [`MARKER`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    /// Always `pursuit`.
    pub program: String,
    /// The folder's [`Kind`], e.g. `games`. Markers written before kinds were recorded have
    /// none; their kind is the one of the command that wrote them ([`Marker::kind`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// The command that wrote the folder, e.g. `simulate` or `python records.write`.
    pub command: String,
    /// The version of pursuit that wrote it.
    pub version: String,
    /// Whether the folder is complete (a folder being filled is not, until it is renamed into
    /// place).
    #[serde(default = "complete_default")]
    pub complete: bool,
    /// The files written, as paths relative to the folder with `/` separators; `name/` is a
    /// nested folder with a marker of its own.
    pub files: Vec<String>,
}

/// The kind of a folder whose marker records only the command that wrote it (markers written
/// before kinds were recorded).
fn kind_of_command(command: &str) -> &str {
    match command {
        "simulate" | "eval" | "records" | "python records.write" => "games",
        "analyze" | "python analyze" => "analysis",
        "train" => "run",
        "reproduce" => "suite",
        "solve" => "solution",
        "imitate" => "imitation",
        "report" => "sweep report",
        "render" => "figures",
        other => other,
    }
}

impl Marker {
    /// A marker of a complete folder of kind `kind`, written by `command`, listing `files`.
    pub fn new(kind: &Kind, command: &str, files: Vec<String>) -> Self {
        Self {
            program: "pursuit".into(),
            kind: Some(kind.name.into()),
            command: command.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            complete: true,
            files,
        }
    }

    /// The folder's kind: the one recorded, or for an older marker the kind of its command.
    pub fn kind(&self) -> &str {
        self.kind.as_deref().unwrap_or_else(|| kind_of_command(&self.command))
    }

    /// Reads the marker of `dir`, if it has one that pursuit wrote.
    pub fn read(dir: &Path) -> Option<Marker> {
        let path = dir.join(MARKER);
        if !fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
            return None;
        }
        let text = crate::files::read_text(&path, MARKER_LIMIT).ok()?;
        serde_json::from_str::<Marker>(&text).ok().filter(|m| m.program == "pursuit")
    }

    /// Writes this marker into `dir` (atomically, and synced).
    pub fn write(&self, dir: &Path) -> io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(io::Error::other)? + "\n";
        crate::files::write_file(&dir.join(MARKER), text)
    }

    /// Whether `rel` (relative, `/`-separated) is one of the files listed.
    pub(crate) fn lists(&self, rel: &str) -> bool {
        self.files.iter().any(|f| f == rel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_older_marker_has_the_kind_of_its_command() {
        let text = r#"{"program": "pursuit", "command": "python analyze", "version": "0.1.0", "files": []}"#;
        let m: Marker = serde_json::from_str(text).unwrap();
        assert_eq!(m.kind(), "analysis");
        let games = Kind::whole("games");
        let m = Marker::new(&games, "python records.write", vec![]);
        assert_eq!(m.kind(), "games");
        let back: Marker = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
    }
}
