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
//!    holds the marker [`MARKER`] of the same command, every file in it is one the marker lists
//!    (or lies in a nested folder with a marker of its own that passes the same test, such as
//!    the `analysis/` folder of a folder of games), it holds no symbolic link, it is not `/`,
//!    the home folder, the working folder or one of its ancestors, and it holds no input of the
//!    command. This is checked when the folder is claimed and again just before it is replaced.
//! 4. **Replacing is atomic.** The new folder is filled beside the old one and renamed into
//!    place when complete; the old one is removed only then. A killed or failed run leaves the
//!    old folder as it was.
//!
//! [`OutputDir`] enforces all four: [`OutputDir::create`] for a folder written whole (checked,
//! locked, filled by [`OutputDir::write`]), [`OutputDir::open`] for one written in place over a
//! long time.

use serde::{Deserialize, Serialize};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// The marker file of every folder pursuit writes: JSON naming the command and listing the
/// files it wrote.
pub const MARKER: &str = ".pursuit-output.json";

/// The lock file inside a folder.
pub const INNER_LOCK: &str = ".pursuit-lock";

/// The largest marker file read (bytes): a marker lists file names, never megabytes of them.
const MARKER_LIMIT: u64 = 4 << 20;

fn complete_default() -> bool {
    true
}

/// The contents of [`MARKER`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    /// Always `pursuit`.
    pub program: String,
    /// The command that wrote the folder, e.g. `simulate`.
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

impl Marker {
    /// A marker of a complete folder of `command` listing `files`.
    pub fn new(command: &str, files: Vec<String>) -> Self {
        Self {
            program: "pursuit".into(),
            command: command.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            complete: true,
            files,
        }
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

    /// Writes this marker into `dir`.
    pub fn write(&self, dir: &Path) -> io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(io::Error::other)? + "\n";
        crate::files::write_file(&dir.join(MARKER), text)
    }

    /// Whether `rel` (relative, `/`-separated) is one of the files listed.
    fn lists(&self, rel: &str) -> bool {
        self.files.iter().any(|f| f == rel)
    }
}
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
    /// The path is, or the folder holds, a symbolic link.
    #[error(
        "refusing to replace {0}: it is or holds a symbolic link (pursuit writes none; name the folder itself)"
    )]
    Symlink(PathBuf),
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
    /// The folder was written by another command.
    #[error(
        "{path} was written by `pursuit {found}`, not by `pursuit {expected}` (a command replaces or continues only its own output)"
    )]
    WrongCommand {
        /// The folder.
        path: PathBuf,
        /// The command that wrote it.
        found: String,
        /// The command that was asked to continue it.
        expected: String,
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

fn io_at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.to_owned(), source }
}

/// `path` made absolute, with `.` and `..` resolved and every existing prefix canonicalised
/// (so `..` after a symbolic link means what the operating system means by it).
pub fn resolve(path: &Path) -> io::Result<PathBuf> {
    let abs = std::path::absolute(path)?;
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::Prefix(_) | Component::RootDir => out.push(c),
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            Component::Normal(name) => {
                out.push(name);
                if let Ok(canonical) = out.canonicalize() {
                    out = canonical;
                }
            }
        }
    }
    Ok(out)
}

/// `path` resolved, except that a final name is kept as it is (not followed if it is a link),
/// so that a link given as the output is seen as a link.
fn resolve_output(path: &Path) -> io::Result<PathBuf> {
    match path.components().next_back() {
        Some(Component::Normal(name)) => {
            let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Ok(resolve(parent)?.join(name))
        }
        _ => resolve(path),
    }
}

/// Why `dir` (resolved) may never be replaced, if it may not.
fn protected(dir: &Path) -> Option<&'static str> {
    if dir.parent().is_none() {
        return Some("the root folder");
    }
    let canonical = dir.canonicalize().unwrap_or_else(|_| dir.to_owned());
    let home = std::env::var_os("HOME").map(PathBuf::from).and_then(|h| h.canonicalize().ok());
    if home.as_deref() == Some(canonical.as_path()) {
        return Some("the home folder");
    }
    let cwd = std::env::current_dir().ok().and_then(|c| c.canonicalize().ok());
    match cwd {
        Some(cwd) if cwd == canonical => Some("the working folder"),
        Some(cwd) if cwd.starts_with(&canonical) => Some("an ancestor of the working folder"),
        _ => None,
    }
}

/// The name `X` and tag of a hidden name `.X.tmp-PID`, `.X.old-PID` or (for figures, whose
/// temporary keeps its extension) `.STEM.tmp-PID.EXT`, where `X` is `STEM.EXT`.
fn temporary_of(name: &str) -> Option<(String, &'static str)> {
    let rest = name.strip_prefix('.')?;
    for tag in ["tmp", "old"] {
        let marker = format!(".{tag}-");
        let Some(at) = rest.rfind(&marker) else { continue };
        let (stem, after) = (&rest[..at], &rest[at + marker.len()..]);
        let (pid, ext) = match after.split_once('.') {
            Some((pid, ext)) => (pid, Some(ext)),
            None => (after, None),
        };
        if stem.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        let target = match ext {
            Some(ext) if !ext.is_empty() => format!("{stem}.{ext}"),
            Some(_) => continue,
            None => stem.to_owned(),
        };
        return Some((target, if tag == "tmp" { "tmp" } else { "old" }));
    }
    None
}

/// Whether `path` is a lock file pursuit wrote: a plain file, empty or holding `pid N: pursuit
/// COMMAND`.
fn is_lock_file(path: &Path) -> bool {
    let Ok(meta) = fs::symlink_metadata(path) else { return false };
    if !meta.is_file() || meta.len() > 256 {
        return false;
    }
    let text = fs::read_to_string(path).unwrap_or_default();
    text.is_empty() || (text.starts_with("pid ") && text.contains(": pursuit "))
}

/// Whether the hidden entry `name` of a folder listed by `marker` is pursuit's own: its lock, a
/// lock of a nested writer, a temporary or old copy of a listed file, or a temporary or old
/// folder with a pursuit marker.
fn is_leftover(dir: &Path, name: &str, marker: &Marker) -> bool {
    let path = dir.join(name);
    if name == INNER_LOCK || (name.starts_with('.') && name.ends_with(".pursuit-lock")) {
        return is_lock_file(&path);
    }
    let Some((target, _)) = temporary_of(name) else { return false };
    match fs::symlink_metadata(&path) {
        Ok(m) if m.is_dir() => Marker::read(&path).is_some(),
        Ok(m) if m.is_file() => marker.lists(&target),
        _ => false,
    }
}

/// Checks that `dir` may be replaced by `command` (rule 3 of the [module docs](self)).
pub fn check_replaceable(dir: &Path, inputs: &[PathBuf], command: &str) -> Result<(), OutputError> {
    let meta = fs::symlink_metadata(dir).map_err(io_at(dir))?;
    if meta.file_type().is_symlink() {
        return Err(OutputError::Symlink(dir.to_owned()));
    }
    if !meta.is_dir() {
        return Err(OutputError::NotAFolder(dir.to_owned()));
    }
    if let Some(what) = protected(dir) {
        return Err(OutputError::Protected { path: dir.to_owned(), what });
    }
    let canonical = dir.canonicalize().map_err(io_at(dir))?;
    for input in inputs {
        let Ok(input) = resolve(input) else { continue };
        if input == canonical {
            return Err(OutputError::ContainsInput { path: dir.to_owned(), input: dir.to_owned() });
        }
        if input.starts_with(&canonical) {
            return Err(OutputError::ContainsInput { path: dir.to_owned(), input });
        }
    }
    let marker = Marker::read(dir).ok_or_else(|| OutputError::NotOurs(dir.to_owned()))?;
    if marker.command != command {
        return Err(OutputError::WrongCommand {
            path: dir.to_owned(),
            found: marker.command,
            expected: command.to_owned(),
        });
    }
    let mut foreign = Vec::new();
    owned(dir, "", &mut foreign)?;
    if !foreign.is_empty() {
        let more = if foreign.len() > 5 { format!(" and {} more", foreign.len() - 5) } else { String::new() };
        let shown: Vec<String> = foreign.iter().take(5).cloned().collect();
        return Err(OutputError::ForeignFiles { path: dir.to_owned(), files: shown.join(", ") + &more });
    }
    Ok(())
}

/// Collects into `foreign` the files of `dir` that its marker does not list (nested folders
/// with markers of their own are checked against theirs); fails if `dir` has no marker or
/// holds a symbolic link.
fn owned(dir: &Path, shown: &str, foreign: &mut Vec<String>) -> Result<(), OutputError> {
    let marker = Marker::read(dir).ok_or_else(|| OutputError::NotOurs(dir.to_owned()))?;
    let mut stack = vec![(dir.to_owned(), String::new())];
    while let Some((here, prefix)) = stack.pop() {
        for entry in fs::read_dir(&here).map_err(io_at(&here))? {
            let entry = entry.map_err(io_at(&here))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let rel = format!("{prefix}{name}");
            let path = entry.path();
            let kind = entry.file_type().map_err(io_at(&path))?;
            if prefix.is_empty() && name == MARKER {
                continue;
            }
            if kind.is_symlink() {
                return Err(OutputError::Symlink(path));
            }
            if kind.is_dir() {
                if temporary_of(&name).is_some() && Marker::read(&path).is_some() {
                    continue; // a temporary folder of a (dead) pursuit writer
                }
                if Marker::read(&path).is_some() {
                    owned(&path, &format!("{shown}{rel}/"), foreign)?;
                } else {
                    stack.push((path, format!("{rel}/")));
                }
            } else if !marker.lists(&rel) && !is_leftover(&here, &name, &marker) {
                foreign.push(format!("{shown}{rel}"));
            }
        }
    }
    Ok(())
}

/// An exclusive lock held on a lock file.
#[derive(Debug)]
struct Lock {
    path: PathBuf,
    _file: File,
}

impl Lock {
    /// Locks `path` for `command`, or says who holds it.
    fn acquire(path: &Path, shown: &Path, command: &str) -> Result<Self, OutputError> {
        // A writer that ends removes its lock file; one that opened the file before that and
        // locks it after would hold a lock on a removed file, so check that the locked file is
        // still the one at the path (and try again if not).
        for _ in 0..16 {
            match fs::symlink_metadata(path) {
                Ok(m) if !m.is_file() => return Err(OutputError::NotALock(path.to_owned())),
                Ok(_) if !is_lock_file(path) => return Err(OutputError::NotALock(path.to_owned())),
                _ => {}
            }
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(io_at(path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    let mut holder = String::new();
                    let _ = (&file).take(256).read_to_string(&mut holder);
                    let holder = match holder.trim() {
                        "" => "its process id is not recorded".to_owned(),
                        h => h.to_owned(),
                    };
                    return Err(OutputError::Locked { path: shown.to_owned(), holder });
                }
                Err(fs::TryLockError::Error(e)) => {
                    return Err(OutputError::Io { path: path.to_owned(), source: e });
                }
            }
            if same_file(&file, path) {
                let holder = format!("pid {}: pursuit {command}", std::process::id());
                file.set_len(0).map_err(io_at(path))?;
                file.write_all(holder.as_bytes()).map_err(io_at(path))?;
                return Ok(Self { path: path.to_owned(), _file: file });
            }
        }
        Err(OutputError::Io {
            path: path.to_owned(),
            source: io::Error::other("the lock file keeps being replaced"),
        })
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Removed while still locked (the file closes after this), so no other writer can
        // hold a lock on it by then.
        let _ = fs::remove_file(&self.path);
    }
}

/// The parent folder and the final name of a resolved path.
fn split(dir: &Path) -> (&Path, String) {
    let parent = dir.parent().unwrap_or(Path::new("/"));
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    (parent, name)
}

/// `.NAME.TAG-PID` beside `dir`, for this process.
fn sibling(dir: &Path, tag: &str) -> PathBuf {
    let (parent, name) = split(dir);
    parent.join(format!(".{name}.{tag}-{}", std::process::id()))
}

/// Removes what killed writers of `dir` left beside it (called with the lock beside it held,
/// so no live writer owns them): its temporary and old folders, recognised by their names and
/// their pursuit markers (anything else is left alone). If a killed replacement left `dir`
/// missing between its two renames, the complete new folder or else the old one is put back.
fn clean_siblings(dir: &Path) -> Result<(), OutputError> {
    let (parent, name) = split(dir);
    let mut tmps = Vec::new();
    let mut olds = Vec::new();
    if let Ok(entries) = fs::read_dir(parent) {
        for entry in entries.flatten() {
            let entry_name = entry.file_name().to_string_lossy().into_owned();
            let Some((target, tag)) = temporary_of(&entry_name) else { continue };
            let path = entry.path();
            let folder = fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir());
            let Some(marker) = folder.then(|| Marker::read(&path)).flatten() else { continue };
            if target == name {
                if tag == "tmp" { tmps.push((path, marker.complete)) } else { olds.push(path) }
            }
        }
    }
    if fs::symlink_metadata(dir).is_err() {
        let restore = match tmps.iter().position(|(_, complete)| *complete) {
            Some(i) => Some(tmps.remove(i).0),
            None if !olds.is_empty() => Some(olds.remove(0)),
            None => None,
        };
        if let Some(from) = restore {
            fs::rename(&from, dir).map_err(io_at(&from))?;
        }
    }
    for path in tmps.iter().map(|(p, _)| p).chain(&olds) {
        remove_any(path)?;
    }
    Ok(())
}

/// Removes the temporary files of atomic file writes that killed writers left inside `dir`
/// (`.X.tmp-PID` of a file `X` its marker lists).
fn clean_inside(dir: &Path) -> Result<(), OutputError> {
    let Some(marker) = Marker::read(dir) else { return Ok(()) };
    for entry in fs::read_dir(dir).map_err(io_at(dir))?.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && temporary_of(&name).is_some_and(|(target, _)| marker.lists(&target)) {
            remove_any(&entry.path())?;
        }
    }
    Ok(())
}

fn remove_any(path: &Path) -> Result<(), OutputError> {
    let meta = fs::symlink_metadata(path).map_err(io_at(path))?;
    if meta.is_dir() { fs::remove_dir_all(path) } else { fs::remove_file(path) }
        .map_err(|source| OutputError::Io { path: path.to_owned(), source })
}

/// Every file under `dir`, relative and `/`-separated, sorted; folders holding their own
/// marker are listed as `name/` (they are another writer's, or nested outputs of this one).
fn list_files(dir: &Path) -> io::Result<Vec<String>> {
    let mut out = Vec::new();
    let mut stack = vec![(dir.to_owned(), String::new())];
    while let Some((here, prefix)) = stack.pop() {
        for entry in fs::read_dir(&here)? {
            let entry = entry?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if prefix.is_empty() && (name == MARKER || name == INNER_LOCK) {
                continue;
            }
            let rel = format!("{prefix}{name}");
            if entry.file_type()?.is_dir() {
                if Marker::read(&entry.path()).is_some() {
                    out.push(format!("{rel}/"));
                } else {
                    stack.push((entry.path(), format!("{rel}/")));
                }
            } else {
                out.push(rel);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// An output folder claimed by this process: checked, and locked against other writers until
/// dropped (see the [module docs](self)).
#[derive(Debug)]
pub struct OutputDir {
    /// The folder, resolved.
    path: PathBuf,
    /// The folder as the user named it, for messages.
    shown: PathBuf,
    command: String,
    /// The command's inputs, checked again before a folder is replaced.
    inputs: Vec<PathBuf>,
    /// The lock beside the folder (folders written whole).
    outer: Option<Lock>,
    /// The folder's own lock (folders written in place, and a folder about to be replaced).
    inner: Option<Lock>,
    /// Missing ancestors of the folder that claiming it created, outermost first: removed
    /// again when dropped if still empty, so a refused or failed command leaves no trace.
    created: Vec<PathBuf>,
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        drop(self.inner.take());
        drop(self.outer.take());
        for dir in self.created.iter().rev() {
            if fs::remove_dir(dir).is_err() {
                break;
            }
        }
    }
}

/// Creates `dir` and its missing ancestors; returns those it created, outermost first.
fn create_ancestors(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let mut missing = Vec::new();
    let mut here = dir;
    while fs::symlink_metadata(here).is_err() {
        missing.push(here.to_owned());
        match here.parent() {
            Some(p) => here = p,
            None => break,
        }
    }
    missing.reverse();
    fs::create_dir_all(dir).map_err(io_at(dir))?;
    Ok(missing)
}

impl OutputDir {
    /// Claims `path` for a folder written whole by `command`: it must not exist, or, with
    /// `overwrite`, be a folder of `command` that holds none of `inputs` (checked before
    /// anything is written, and again before it is replaced). Fill it with
    /// [`OutputDir::write`], or [`OutputDir::begin`] and [`OutputDir::commit`].
    pub fn create(
        path: &Path,
        command: &str,
        overwrite: bool,
        inputs: &[PathBuf],
    ) -> Result<Self, OutputError> {
        let dir = resolve_output(path).map_err(io_at(path))?;
        let (parent, name) = split(&dir);
        if name.is_empty() {
            return Err(OutputError::Protected { path: path.to_owned(), what: "the root folder" });
        }
        Self::check_new(path, &dir, overwrite, inputs, command)?;
        let created = create_ancestors(parent)?;
        let mut this = Self {
            path: dir.clone(),
            shown: path.to_owned(),
            command: command.to_owned(),
            inputs: inputs.to_vec(),
            outer: None,
            inner: None,
            created,
        };
        let outer = parent.join(format!(".{name}.pursuit-lock"));
        this.outer = Some(Lock::acquire(&outer, path, command)?);
        clean_siblings(&dir)?;
        // Checked again under the lock: another writer may have finished in between.
        Self::check_new(path, &dir, overwrite, inputs, command)?;
        if dir.is_dir() {
            this.inner = Some(Lock::acquire(&dir.join(INNER_LOCK), path, command)?);
        }
        Ok(this)
    }

    fn check_new(
        shown: &Path,
        dir: &Path,
        overwrite: bool,
        inputs: &[PathBuf],
        command: &str,
    ) -> Result<(), OutputError> {
        match fs::symlink_metadata(dir) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(OutputError::Io { path: shown.to_owned(), source: e }),
            Ok(meta) if !meta.is_dir() && !meta.file_type().is_symlink() => {
                Err(OutputError::NotAFolder(shown.to_owned()))
            }
            Ok(_) if !overwrite => Err(OutputError::AlreadyExists(shown.to_owned())),
            Ok(_) => check_replaceable(dir, inputs, command).map_err(|e| e.shown_as(dir, shown)),
        }
    }

    /// Claims `path` for a folder that `command` writes in place over a long time. With
    /// `create`, a missing or empty folder is made (with its marker, listing `files`);
    /// otherwise the folder must exist. An existing folder must have been written by
    /// `command` (`adopt` may accept one without a marker, e.g. from an older version; it is
    /// given the marker then). Only once it is known to be the command's own are the
    /// leftovers of killed writers removed from it.
    pub fn open(
        path: &Path,
        command: &str,
        create: bool,
        files: &[&str],
        adopt: impl FnOnce(&Path) -> bool,
    ) -> Result<Self, OutputError> {
        let dir = resolve(path).map_err(io_at(path))?;
        match fs::metadata(&dir) {
            Ok(meta) if !meta.is_dir() => return Err(OutputError::NotAFolder(path.to_owned())),
            Err(e) if e.kind() == io::ErrorKind::NotFound && !create => {
                return Err(OutputError::Io { path: path.to_owned(), source: e });
            }
            _ => {}
        }
        let (parent, name) = split(&dir);
        if name.is_empty() {
            return Err(OutputError::Protected { path: path.to_owned(), what: "the root folder" });
        }
        let created = if dir.is_dir() { Vec::new() } else { create_ancestors(parent)? };
        let mut this = Self {
            path: dir.clone(),
            shown: path.to_owned(),
            command: command.to_owned(),
            inputs: Vec::new(),
            outer: None,
            inner: None,
            created,
        };
        fs::create_dir_all(&dir).map_err(io_at(path))?;
        this.inner = Some(Lock::acquire(&dir.join(INNER_LOCK), path, command)?);
        let empty =
            fs::read_dir(&dir).map(|d| d.flatten().all(|e| e.file_name() == INNER_LOCK)).unwrap_or(true);
        match Marker::read(&dir) {
            Some(m) if m.command == command => {}
            Some(m) => {
                return Err(OutputError::WrongCommand {
                    path: path.to_owned(),
                    found: m.command,
                    expected: command.to_owned(),
                });
            }
            None if empty && create => this.set_files(files)?,
            None if !empty && adopt(&dir) => this.set_files(files)?,
            None if !empty => return Err(OutputError::NotOurs(path.to_owned())),
            None => {
                return Err(OutputError::Io {
                    path: path.to_owned(),
                    source: io::ErrorKind::NotFound.into(),
                });
            }
        }
        clean_inside(&dir)?;
        Ok(this)
    }

    /// The folder (resolved to an absolute path).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The folder as it was named, for messages.
    pub fn shown(&self) -> &Path {
        &self.shown
    }

    /// Rewrites the marker of a folder written in place, listing `files`.
    pub fn set_files(&self, files: &[&str]) -> Result<(), OutputError> {
        let marker = Marker::new(&self.command, files.iter().map(|f| (*f).to_owned()).collect());
        marker.write(&self.path).map_err(io_at(&self.path))
    }

    /// A fresh temporary sibling `.NAME.tmp-PID` to build the folder in, marked as pursuit's
    /// (and not yet complete) from the start, so that a killed writer's copy is recognised.
    pub fn begin(&self) -> Result<PathBuf, OutputError> {
        let tmp = sibling(&self.path, "tmp");
        if fs::symlink_metadata(&tmp).is_ok() {
            remove_any(&tmp)?;
        }
        fs::create_dir(&tmp).map_err(io_at(&tmp))?;
        let marker = Marker { complete: false, ..Marker::new(&self.command, Vec::new()) };
        marker.write(&tmp).map_err(io_at(&tmp))?;
        Ok(tmp)
    }

    /// Marks the completed temporary folder `tmp` (its marker lists every file in it) and
    /// renames it to the folder, replacing the old one (checked again first), which is removed
    /// only once the new one is in place. The new folder is then locked as the old one was, so
    /// a command may go on writing in it.
    pub fn commit(&mut self, tmp: &Path) -> Result<(), OutputError> {
        let files = list_files(tmp).map_err(io_at(tmp))?;
        Marker::new(&self.command, files).write(tmp).map_err(io_at(tmp))?;
        let dir = self.path.clone();
        if fs::symlink_metadata(&dir).is_ok() {
            check_replaceable(&dir, &self.inputs, &self.command)
                .map_err(|e| e.shown_as(&dir, &self.shown))?;
            let old = sibling(&dir, "old");
            fs::rename(&dir, &old).map_err(io_at(&dir))?;
            if let Err(e) = fs::rename(tmp, &dir) {
                let _ = fs::rename(&old, &dir);
                return Err(OutputError::Io { path: dir, source: e });
            }
            drop(self.inner.take());
            remove_any(&old)?;
        } else {
            fs::rename(tmp, &dir).map_err(io_at(&dir))?;
        }
        self.inner = Some(Lock::acquire(&dir.join(INNER_LOCK), &self.shown, &self.command)?);
        Ok(())
    }

    /// Fills a fresh temporary folder with `fill`, then commits it (see [`OutputDir::commit`]);
    /// on failure the temporary folder is removed and the old folder is left as it was.
    pub fn write<T, E: From<OutputError>>(
        mut self,
        fill: impl FnOnce(&Path) -> Result<T, E>,
    ) -> Result<T, E> {
        let tmp = self.begin()?;
        match fill(&tmp) {
            Ok(value) => {
                if let Err(e) = self.commit(&tmp) {
                    let _ = remove_any(&tmp);
                    return Err(e.into());
                }
                Ok(value)
            }
            Err(e) => {
                let _ = remove_any(&tmp);
                Err(e)
            }
        }
    }
}

impl OutputError {
    /// The same error naming `shown` (as the user wrote it) where it named `dir`.
    fn shown_as(self, dir: &Path, shown: &Path) -> Self {
        let fix = |p: PathBuf| if p == dir { shown.to_owned() } else { p };
        match self {
            OutputError::NotAFolder(p) => OutputError::NotAFolder(fix(p)),
            OutputError::AlreadyExists(p) => OutputError::AlreadyExists(fix(p)),
            OutputError::Protected { path, what } => OutputError::Protected { path: fix(path), what },
            OutputError::NotOurs(p) => OutputError::NotOurs(fix(p)),
            OutputError::ForeignFiles { path, files } => OutputError::ForeignFiles { path: fix(path), files },
            OutputError::ContainsInput { path, input } => {
                let input = if input == path { fix(input) } else { input };
                OutputError::ContainsInput { path: fix(path), input }
            }
            OutputError::Symlink(p) => OutputError::Symlink(fix(p)),
            OutputError::WrongCommand { path, found, expected } => {
                OutputError::WrongCommand { path: fix(path), found, expected }
            }
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fill(dir: &Path, files: &[&str]) {
        for f in files {
            let p = dir.join(f);
            fs::create_dir_all(p.parent().unwrap()).unwrap();
            fs::write(p, "x").unwrap();
        }
    }

    #[test]
    fn a_failed_fill_leaves_nothing_and_a_good_one_replaces() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let failed: Result<(), OutputError> =
            OutputDir::create(&out, "test", false, &[]).unwrap().write(|tmp| {
                fs::write(tmp.join("half"), "x").unwrap();
                Err(OutputError::Io { path: tmp.to_owned(), source: io::Error::other("killed") })
            });
        assert!(failed.is_err());
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 0, "nothing left behind");
        for content in ["first", "second"] {
            OutputDir::create(&out, "test", true, &[])
                .unwrap()
                .write(|tmp| fs::write(tmp.join("f"), content).map_err(io_at(tmp)))
                .unwrap();
            assert_eq!(fs::read_to_string(out.join("f")).unwrap(), content);
        }
        let names: Vec<String> = fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into())
            .collect();
        assert_eq!(names, vec!["out".to_owned()], "no lock or temporary left");
        assert_eq!(Marker::read(&out).unwrap().files, vec!["f".to_owned()]);
    }

    #[test]
    fn only_folders_pursuit_wrote_are_replaced() {
        let root = tempfile::tempdir().unwrap();
        let user = root.path().join("thesis");
        fill(&user, &["thesis.txt"]);
        let err = OutputDir::create(&user, "test", true, &[]).unwrap_err();
        assert!(matches!(err, OutputError::NotOurs(_)), "{err}");
        assert!(user.join("thesis.txt").exists());

        // Ours, but the user added a file.
        let ours = root.path().join("ours");
        OutputDir::create(&ours, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["a/b.csv"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        fill(&ours, &["a/notes.txt"]);
        let err = OutputDir::create(&ours, "test", true, &[]).unwrap_err().to_string();
        assert!(err.contains("a/notes.txt"), "{err}");
        fs::remove_file(ours.join("a/notes.txt")).unwrap();

        // A nested folder of another writer is fine; its input is not.
        OutputDir::create(&ours.join("analysis"), "analyze", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["report.md"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        let input = ours.join("a/b.csv");
        let err = OutputDir::create(&ours, "test", true, &[input]).unwrap_err();
        assert!(matches!(err, OutputError::ContainsInput { .. }), "{err}");
        OutputDir::create(&ours, "test", true, &[]).unwrap();
    }

    #[test]
    fn a_file_is_not_replaced_and_not_touched() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("F");
        fs::write(&file, "mine").unwrap();
        for overwrite in [false, true] {
            let err = OutputDir::create(&file, "test", overwrite, &[]).unwrap_err();
            assert!(matches!(err, OutputError::NotAFolder(_)), "{err}");
        }
        assert_eq!(fs::read_to_string(&file).unwrap(), "mine");
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
    }

    #[test]
    fn ancestors_of_the_working_folder_are_protected() {
        let cwd = std::env::current_dir().unwrap();
        for p in [cwd.clone(), cwd.join(".."), PathBuf::from("/")] {
            let err = check_replaceable(&resolve(&p).unwrap(), &[], "test").unwrap_err();
            assert!(matches!(err, OutputError::Protected { .. }), "{p:?}: {err}");
        }
    }

    #[test]
    fn one_writer_at_a_time() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let first = OutputDir::create(&out, "first", false, &[]).unwrap();
        let err = OutputDir::create(&out, "second", false, &[]).unwrap_err().to_string();
        assert!(err.contains("being written") && err.contains("pursuit first"), "{err}");
        drop(first);
        OutputDir::create(&out, "second", false, &[]).unwrap();
    }

    #[test]
    fn leftovers_of_killed_writers_are_removed_and_an_interrupted_swap_is_undone() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let dead = root.path().join(".out.tmp-999999");
        fill(&dead, &["half"]);
        Marker { complete: false, ..Marker::new("test", vec![]) }.write(&dead).unwrap();
        let user = root.path().join(".out.tmp-notapid");
        fill(&user, &["mine"]);
        OutputDir::create(&out, "test", false, &[]).unwrap();
        assert!(!dead.exists());
        assert!(user.exists(), "only pursuit's own names are removed");

        // Killed between renaming the old folder away and the new one in.
        let old = root.path().join(".out.old-999998");
        fill(&old, &["old-file"]);
        Marker::new("test", vec!["old-file".into()]).write(&old).unwrap();
        fs::remove_dir(&out).ok();
        let _claim = OutputDir::create(&out, "test", true, &[]).unwrap();
        assert!(out.join("old-file").exists(), "the old folder is put back");
        assert!(!old.exists());
    }

    #[test]
    fn hidden_names() {
        for (name, target) in [
            (".out.tmp-12", Some(("out", "tmp"))),
            (".out.old-3", Some(("out", "old"))),
            (".checkpoint.safetensors.tmp-77", Some(("checkpoint.safetensors", "tmp"))),
            (".game-3.tmp-77.png", Some(("game-3.png", "tmp"))),
            (".git", None),
            (".env", None),
            (".out.tmp-", None),
            (".tmp-12", None),
            ("out.tmp-12", None),
            (".backup.old-2024x", None),
        ] {
            assert_eq!(temporary_of(name), target.map(|(t, g)| (t.to_owned(), g)), "{name}");
        }
    }

    #[test]
    fn a_users_hidden_file_with_a_pursuit_like_name_is_not_taken_for_a_leftover() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        OutputDir::create(&out, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["a.csv"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        // A folder with a pursuit-like name but no marker, and a file copy of an unlisted name.
        fill(&out, &[".backup.old-2024/notes.txt", ".notes.tmp-5"]);
        let err = OutputDir::create(&out, "test", true, &[]).unwrap_err().to_string();
        assert!(err.contains(".backup.old-2024/notes.txt") && err.contains(".notes.tmp-5"), "{err}");
        // Beside the folder, too: a user's `.out.tmp-1` without a marker stays.
        fill(root.path(), &[".out.tmp-1/mine.txt"]);
        fs::remove_dir_all(out.join(".backup.old-2024")).unwrap();
        fs::remove_file(out.join(".notes.tmp-5")).unwrap();
        OutputDir::create(&out, "test", true, &[]).unwrap();
        assert!(root.path().join(".out.tmp-1/mine.txt").exists());
    }

    #[test]
    fn another_commands_folder_is_not_replaced() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        OutputDir::create(&out, "train", false, &[]).unwrap().write(|_| Ok::<_, OutputError>(())).unwrap();
        let err = OutputDir::create(&out, "simulate", true, &[]).unwrap_err();
        assert!(matches!(err, OutputError::WrongCommand { .. }), "{err}");
    }

    #[test]
    fn a_file_added_while_the_new_folder_is_filled_stops_the_replacement() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        OutputDir::create(&out, "test", false, &[]).unwrap().write(|_| Ok::<_, OutputError>(())).unwrap();
        let result = OutputDir::create(&out, "test", true, &[]).unwrap().write(|_| {
            fs::write(out.join("added meanwhile.txt"), "mine").unwrap();
            Ok::<_, OutputError>(())
        });
        assert!(result.unwrap_err().to_string().contains("added meanwhile.txt"));
        assert_eq!(fs::read_to_string(out.join("added meanwhile.txt")).unwrap(), "mine");
        let names: Vec<String> = fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into())
            .collect();
        assert_eq!(names, vec!["out".to_owned()]);
    }

    #[test]
    fn a_lock_file_that_is_not_pursuits_is_not_touched() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let lock = root.path().join(".out.pursuit-lock");
        fs::write(&lock, "my diary").unwrap();
        let err = OutputDir::create(&out, "test", false, &[]).unwrap_err();
        assert!(matches!(err, OutputError::NotALock(_)), "{err}");
        assert_eq!(fs::read_to_string(&lock).unwrap(), "my diary");
        #[cfg(unix)]
        {
            fs::remove_file(&lock).unwrap();
            fs::write(root.path().join("thesis.txt"), "t").unwrap();
            std::os::unix::fs::symlink(root.path().join("thesis.txt"), &lock).unwrap();
            assert!(OutputDir::create(&out, "test", false, &[]).is_err());
            assert_eq!(fs::read_to_string(root.path().join("thesis.txt")).unwrap(), "t");
        }
    }
}
