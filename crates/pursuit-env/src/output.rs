//! Output folders that are safe with the user's files.
//!
//! Every command that writes results writes one *output folder* and keeps four rules:
//!
//! 1. **It writes only there.** Besides the folder itself, only two hidden names beside it are
//!    touched while it works: the lock `.NAME.pursuit-lock` and the temporary `.NAME.tmp-PID`
//!    that an atomic write fills before renaming it into place. Both are removed when the
//!    command ends; the next writer of the same folder removes what a killed one left.
//! 2. **One writer at a time.** The lock is an operating-system lock on `.NAME.pursuit-lock`
//!    (released when the process ends, even by a kill), so a second writer of the same folder
//!    is refused with the first one's process id and command instead of interleaving with it.
//! 3. **It replaces only what pursuit wrote.** A folder may be replaced (`--overwrite`) only if
//!    it holds the marker [`MARKER`], every file in it is one the marker lists (or lies in a
//!    nested folder that passes the same test, such as the `analysis/` folder of a folder of
//!    games), it is not `/`, the home folder, the working folder or one of its ancestors, and it
//!    does not hold an input of the command. Anything else is refused with the reason.
//! 4. **Replacing is atomic.** The new folder is filled beside the old one and renamed into
//!    place when complete; the old one is removed only then. A killed or failed run leaves the
//!    old folder as it was.
//!
//! [`OutputDir`] enforces all four: [`OutputDir::create`] for a folder written whole (checked,
//! locked, filled by [`OutputDir::write`]), [`OutputDir::open`] for one written in place over a
//! long time (a training run, a reproduction suite).

use serde::{Deserialize, Serialize};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// The marker file of every folder pursuit writes: JSON naming the command and listing the
/// files it wrote.
pub const MARKER: &str = ".pursuit-output.json";

/// The largest marker file read (bytes): a marker lists file names, never megabytes of them.
const MARKER_LIMIT: u64 = 4 << 20;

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
    /// The files written, as paths relative to the folder with `/` separators; a path ending
    /// in `/` covers a whole subfolder.
    pub files: Vec<String>,
}

impl Marker {
    /// A marker of `command` listing `files`.
    pub fn new(command: &str, files: Vec<String>) -> Self {
        Self {
            program: "pursuit".into(),
            command: command.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            files,
        }
    }

    /// Reads the marker of `dir`, if it has one that pursuit wrote.
    pub fn read(dir: &Path) -> Option<Marker> {
        let text = crate::files::read_text(&dir.join(MARKER), MARKER_LIMIT).ok()?;
        serde_json::from_str::<Marker>(&text).ok().filter(|m| m.program == "pursuit")
    }

    /// Writes this marker into `dir`.
    pub fn write(&self, dir: &Path) -> io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(io::Error::other)? + "\n";
        crate::files::write_file(&dir.join(MARKER), text)
    }

    /// Whether `rel` (relative, `/`-separated) is one of the files listed.
    fn covers(&self, rel: &str) -> bool {
        self.files.iter().any(|f| f == rel || (f.ends_with('/') && rel.starts_with(f.as_str())))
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
    /// The path is a symbolic link.
    #[error("refusing to replace {0}: it is a symbolic link (name the folder itself)")]
    Symlink(PathBuf),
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
    #[error("{path} was written by `pursuit {found}`, not by `pursuit {expected}`")]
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

/// Whether `name` is one of the hidden names pursuit uses beside a folder it writes:
/// `.X.tmp-PID`, `.X.old-PID` or `.X.pursuit-lock`.
fn is_own_hidden(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else { return false };
    if rest.ends_with(".pursuit-lock") {
        return true;
    }
    [".tmp-", ".old-"].iter().any(|tag| {
        rest.rfind(tag).is_some_and(|at| {
            let pid = &rest[at + tag.len()..];
            at > 0 && !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())
        })
    })
}

/// Checks that `dir` may be replaced (rule 3 of the [module docs](self)).
pub fn check_replaceable(dir: &Path, inputs: &[PathBuf]) -> Result<(), OutputError> {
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
    let mut foreign = Vec::new();
    owned(dir, &mut foreign)?;
    if !foreign.is_empty() {
        let more = if foreign.len() > 5 { format!(" and {} more", foreign.len() - 5) } else { String::new() };
        let shown: Vec<String> = foreign.iter().take(5).cloned().collect();
        return Err(OutputError::ForeignFiles { path: dir.to_owned(), files: shown.join(", ") + &more });
    }
    Ok(())
}

/// Collects into `foreign` the files of `dir` that its marker does not cover; fails if `dir`
/// has no marker.
fn owned(dir: &Path, foreign: &mut Vec<String>) -> Result<(), OutputError> {
    let marker = Marker::read(dir).ok_or_else(|| OutputError::NotOurs(dir.to_owned()))?;
    let mut stack = vec![(dir.to_owned(), String::new())];
    while let Some((here, prefix)) = stack.pop() {
        for entry in fs::read_dir(&here).map_err(io_at(&here))? {
            let entry = entry.map_err(io_at(&here))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let rel = format!("{prefix}{name}");
            let path = entry.path();
            let kind = entry.file_type().map_err(io_at(&path))?;
            if (prefix.is_empty() && name == MARKER) || is_own_hidden(&name) || marker.covers(&rel) {
                continue;
            }
            if kind.is_dir() {
                if marker.covers(&format!("{rel}/")) {
                    continue;
                }
                if Marker::read(&path).is_some() {
                    owned(&path, foreign)?;
                } else {
                    stack.push((path, format!("{rel}/")));
                }
            } else {
                foreign.push(rel);
            }
        }
    }
    Ok(())
}

/// The exclusive lock of one output folder: `.NAME.pursuit-lock` beside it.
#[derive(Debug)]
struct Lock {
    path: PathBuf,
    _file: File,
}

impl Lock {
    fn acquire(dir: &Path, shown: &Path, command: &str) -> Result<Self, OutputError> {
        let (parent, name) = split(dir);
        let path = parent.join(format!(".{name}.pursuit-lock"));
        // A writer that ends removes its lock file; one that opened the file before that and
        // locks it after would hold a lock on a removed file, so check that the locked file is
        // still the one at the path (and try again if not).
        for _ in 0..16 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io_at(&path))?;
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
                Err(fs::TryLockError::Error(e)) => return Err(OutputError::Io { path, source: e }),
            }
            if same_file(&file, &path) {
                let holder = format!("pid {}: pursuit {command}", std::process::id());
                file.set_len(0).map_err(io_at(&path))?;
                file.write_all(holder.as_bytes()).map_err(io_at(&path))?;
                return Ok(Self { path, _file: file });
            }
        }
        Err(OutputError::Io { path, source: io::Error::other("the lock file keeps being replaced") })
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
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

/// Removes what killed writers of `dir` left beside and inside it (called with the lock held,
/// so no live writer owns them). If a killed replacement left `dir` missing between its two
/// renames, the complete new folder (it has its marker) or else the old one is put back.
fn clean_leftovers(dir: &Path) -> Result<(), OutputError> {
    let (parent, name) = split(dir);
    let mut tmps = Vec::new();
    let mut olds = Vec::new();
    if let Ok(entries) = fs::read_dir(parent) {
        for entry in entries.flatten() {
            let entry_name = entry.file_name().to_string_lossy().into_owned();
            let Some(rest) = entry_name.strip_prefix(&format!(".{name}.")) else { continue };
            let pid_of = |tag: &str| {
                rest.strip_prefix(tag).filter(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
            };
            if pid_of("tmp-").is_some() {
                tmps.push(entry.path());
            } else if pid_of("old-").is_some() {
                olds.push(entry.path());
            }
        }
    }
    if !dir.exists() {
        let complete = tmps.iter().position(|t| t.is_dir() && Marker::read(t).is_some());
        let restore = match complete {
            Some(i) => Some(tmps.remove(i)),
            None if !olds.is_empty() => Some(olds.remove(0)),
            None => None,
        };
        if let Some(from) = restore {
            fs::rename(&from, dir).map_err(io_at(&from))?;
        }
    }
    for path in tmps.iter().chain(&olds) {
        remove_any(path)?;
    }
    // Temporary files of atomic file writes inside a folder written in place.
    if dir.is_dir() {
        for entry in fs::read_dir(dir).map_err(io_at(dir))?.flatten() {
            let entry_name = entry.file_name().to_string_lossy().into_owned();
            let leftover = is_own_hidden(&entry_name) && !entry_name.ends_with(".pursuit-lock");
            if leftover && entry.file_type().is_ok_and(|t| t.is_file()) {
                remove_any(&entry.path())?;
            }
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
            if prefix.is_empty() && name == MARKER {
                continue;
            }
            let rel = format!("{prefix}{name}");
            if entry.file_type()?.is_dir() {
                if entry.path().join(MARKER).exists() {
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
    /// Taken (released) first when dropped.
    lock: Option<Lock>,
    /// Missing ancestors of the folder that claiming it created, outermost first: removed
    /// again when dropped if still empty, so a refused or failed command leaves no trace.
    created: Vec<PathBuf>,
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        drop(self.lock.take());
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
    /// `overwrite`, be a folder pursuit wrote that holds none of `inputs` (checked before
    /// anything is written). Fill it with [`OutputDir::write`].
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
        Self::check_new(path, &dir, overwrite, inputs)?;
        let this = Self::lock(dir.clone(), parent, path, command)?;
        // Checked again under the lock: another writer may have finished in between.
        Self::check_new(path, &dir, overwrite, inputs)?;
        Ok(this)
    }

    /// Makes the missing ancestors of `dir` (its parent is `parent`), takes its lock and
    /// removes what killed writers left.
    fn lock(dir: PathBuf, parent: &Path, shown: &Path, command: &str) -> Result<Self, OutputError> {
        let created = create_ancestors(parent)?;
        let mut this =
            Self { path: dir, shown: shown.to_owned(), command: command.to_owned(), lock: None, created };
        this.lock = Some(Lock::acquire(&this.path, shown, command)?);
        clean_leftovers(&this.path)?;
        Ok(this)
    }

    fn check_new(shown: &Path, dir: &Path, overwrite: bool, inputs: &[PathBuf]) -> Result<(), OutputError> {
        match fs::symlink_metadata(dir) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(OutputError::Io { path: shown.to_owned(), source: e }),
            Ok(meta) if !meta.is_dir() && !meta.file_type().is_symlink() => {
                Err(OutputError::NotAFolder(shown.to_owned()))
            }
            Ok(_) if !overwrite => Err(OutputError::AlreadyExists(shown.to_owned())),
            Ok(_) => check_replaceable(dir, inputs).map_err(|e| e.shown_as(dir, shown)),
        }
    }

    /// Claims `path` for a folder that `command` writes in place over a long time. With
    /// `create`, a missing or empty folder is made (with its marker, listing `files`);
    /// otherwise the folder must exist. An existing folder must have been written by
    /// `command` (`adopt` may accept one without a marker, e.g. from an older version; it is
    /// given the marker then).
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
        if split(&dir).1.is_empty() {
            return Err(OutputError::Protected { path: path.to_owned(), what: "the root folder" });
        }
        let (parent, _) = split(&dir);
        let this = Self::lock(dir.clone(), parent, path, command)?;
        let empty = fs::read_dir(&dir).map(|mut d| d.next().is_none()).unwrap_or(true);
        match Marker::read(&dir) {
            Some(m) if m.command == command => {}
            Some(m) => {
                return Err(OutputError::WrongCommand {
                    path: path.to_owned(),
                    found: m.command,
                    expected: command.to_owned(),
                });
            }
            None if empty && create => {
                fs::create_dir_all(&dir).map_err(io_at(path))?;
                this.set_files(files)?;
            }
            None if !empty && adopt(&dir) => this.set_files(files)?,
            None if !empty => return Err(OutputError::NotOurs(path.to_owned())),
            None => {
                return Err(OutputError::Io {
                    path: path.to_owned(),
                    source: io::ErrorKind::NotFound.into(),
                });
            }
        }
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

    /// A fresh temporary sibling `.NAME.tmp-PID` to build the folder in.
    pub fn begin(&self) -> Result<PathBuf, OutputError> {
        let tmp = sibling(&self.path, "tmp");
        if fs::symlink_metadata(&tmp).is_ok() {
            remove_any(&tmp)?;
        }
        fs::create_dir(&tmp).map_err(io_at(&tmp))?;
        Ok(tmp)
    }

    /// Marks the completed temporary folder `tmp` (its marker lists every file in it) and
    /// renames it to the folder, replacing the old one, which is removed only once the new one
    /// is in place.
    pub fn commit(&self, tmp: &Path) -> Result<(), OutputError> {
        let files = list_files(tmp).map_err(io_at(tmp))?;
        Marker::new(&self.command, files).write(tmp).map_err(io_at(tmp))?;
        let dir = &self.path;
        if fs::symlink_metadata(dir).is_ok() {
            let old = sibling(dir, "old");
            fs::rename(dir, &old).map_err(io_at(dir))?;
            fs::rename(tmp, dir).map_err(io_at(dir))?;
            remove_any(&old)
        } else {
            fs::rename(tmp, dir).map_err(io_at(dir))
        }
    }

    /// Fills a fresh temporary folder with `fill`, then commits it (see [`OutputDir::commit`]);
    /// on failure the temporary folder is removed and the old folder is left as it was.
    pub fn write<T, E: From<OutputError>>(self, fill: impl FnOnce(&Path) -> Result<T, E>) -> Result<T, E> {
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
            let err = check_replaceable(&resolve(&p).unwrap(), &[]).unwrap_err();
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
        let user = root.path().join(".out.tmp-notapid");
        fill(&user, &["mine"]);
        OutputDir::create(&out, "test", false, &[]).unwrap();
        assert!(!dead.exists());
        assert!(user.exists(), "only pursuit's own names are removed");

        // Killed between renaming the old folder away and the new one in.
        let old = root.path().join(".out.old-999998");
        fill(&old, &["old-file"]);
        Marker::new("test", vec!["old-file".into()]).write(&old).unwrap();
        let _claim = OutputDir::create(&out, "test", true, &[]).unwrap();
        assert!(out.join("old-file").exists(), "the old folder is put back");
        assert!(!old.exists());
    }

    #[test]
    fn hidden_names() {
        for (name, own) in [
            (".out.tmp-12", true),
            (".out.old-3", true),
            (".out.pursuit-lock", true),
            (".checkpoint.safetensors.tmp-77", true),
            (".git", false),
            (".env", false),
            (".out.tmp-", false),
            (".tmp-12", false),
            ("out.tmp-12", false),
        ] {
            assert_eq!(is_own_hidden(name), own, "{name}");
        }
    }
}
