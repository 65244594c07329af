//! Claiming an output folder ([`OutputDir`]): checked before any work, locked against a
//! second writer, filled beside its place and renamed into it (or written in place), and
//! replaced only when it is the claimer's own kind and holds nothing pursuit did not write.

use super::OutputError;
use super::lock::{Lock, is_leftover};
use super::marker::{INNER_LOCK, Kind, MARKER, Marker};
use super::names::{protected, resolve, resolve_output, sibling, split, temporary_of};
use crate::files::{sync_dir, sync_tree};
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

fn io_at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.to_owned(), source }
}

/// Checks that `dir` may be replaced by a writer of folders of kind `kind` (rule 3 of the
/// [module docs](super)).
pub fn check_replaceable(dir: &Path, inputs: &[PathBuf], kind: &Kind) -> Result<(), OutputError> {
    let meta = fs::symlink_metadata(dir).map_err(io_at(dir))?;
    if meta.file_type().is_symlink() {
        return Err(OutputError::IsSymlink(dir.to_owned()));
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
    if marker.kind() != kind.name {
        return Err(OutputError::WrongKind {
            path: dir.to_owned(),
            found: marker.kind().to_owned(),
            command: marker.command,
            expected: kind.name,
        });
    }
    let mut foreign = Vec::new();
    owned(dir, "", kind.files, &mut foreign)?;
    if !foreign.is_empty() {
        let more = if foreign.len() > 5 { format!(" and {} more", foreign.len() - 5) } else { String::new() };
        let shown: Vec<String> = foreign.iter().take(5).cloned().collect();
        return Err(OutputError::ForeignFiles { path: dir.to_owned(), files: shown.join(", ") + &more });
    }
    Ok(())
}

/// Collects into `foreign` the files of `dir` that neither its marker nor `also` (the files of
/// its kind) lists (nested folders with markers of their own are checked against theirs);
/// fails if `dir` has no marker or holds a symbolic link.
fn owned(dir: &Path, shown: &str, also: &[&str], foreign: &mut Vec<String>) -> Result<(), OutputError> {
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
                return Err(OutputError::HoldsSymlink {
                    path: dir.to_owned(),
                    link: format!("{shown}{rel}"),
                });
            }
            if kind.is_dir() {
                if temporary_of(&name).is_some() && Marker::read(&path).is_some() {
                    continue; // a temporary folder of a (dead) pursuit writer
                }
                if Marker::read(&path).is_some() {
                    owned(&path, &format!("{shown}{rel}/"), &[], foreign)?;
                } else {
                    stack.push((path, format!("{rel}/")));
                }
            } else if !marker.lists(&rel)
                && !also.contains(&rel.as_str())
                && !is_leftover(&here, &name, &marker)
            {
                foreign.push(format!("{shown}{rel}"));
            }
        }
    }
    Ok(())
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

/// Finishes what a killed writer of the folder `dir` left beside it, under the folder's lock:
/// a complete new copy that was not yet renamed into place is put there (or the old copy of an
/// interrupted replacement, when no new one was complete), and every other leftover sibling is
/// removed. A caller that decides what to run from whether `dir` exists (`pursuit reproduce`
/// choosing between a fresh step, `--resume` and `--overwrite`) settles it first, so that the
/// claim it then makes finds the folder as it decided (measured: a suite killed between a run's
/// marker and its rename, then started again, was refused "already exists" otherwise).
pub fn settle(dir: &Path) -> Result<(), OutputError> {
    let (parent, name) = split(dir);
    if name.is_empty() || !parent.is_dir() {
        return Ok(());
    }
    let _lock = Lock::acquire(&parent.join(format!(".{name}.pursuit-lock")), dir, "settle")?;
    clean_siblings(dir)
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

/// Tests: a hook called with a folder.
#[cfg(test)]
type Hook = Option<Box<dyn Fn(&Path)>>;

#[cfg(test)]
thread_local! {
    /// Tests: the old copy of a replaced folder cannot be removed.
    static KEEP_OLD: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Tests: called with the folder once a replacement is renamed into place.
    static AFTER_SWAP: std::cell::RefCell<Hook> = const { std::cell::RefCell::new(None) };
}

/// Removes the old copy of a replaced folder.
fn remove_old(old: &Path) -> Result<(), OutputError> {
    #[cfg(test)]
    if KEEP_OLD.with(|k| k.get()) {
        return Err(OutputError::Io { path: old.to_owned(), source: io::Error::other("kept by the test") });
    }
    remove_any(old)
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
/// dropped (see the [module docs](super)).
#[derive(Debug)]
pub struct OutputDir {
    /// The folder, resolved.
    path: PathBuf,
    /// The folder as the user named it, for messages.
    shown: PathBuf,
    /// What the folder holds.
    kind: Kind,
    /// The command writing it, recorded in its marker and its lock.
    command: String,
    /// The command's inputs, checked again before a folder is replaced.
    inputs: Vec<PathBuf>,
    /// Whether replacing an existing folder was asked for (a folder that appears after a
    /// claim without it is not replaced).
    overwrite: bool,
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
    /// Claims `path` for a folder of kind `kind` written whole by `command`: it must not exist,
    /// or, with `overwrite`, be a folder of the same kind that holds none of `inputs` (checked
    /// before anything is written, and again before it is replaced). Fill it with
    /// [`OutputDir::write`], or [`OutputDir::begin`] and [`OutputDir::commit`].
    pub fn create(
        path: &Path,
        kind: &Kind,
        command: &str,
        overwrite: bool,
        inputs: &[PathBuf],
    ) -> Result<Self, OutputError> {
        let dir = resolve_output(path).map_err(io_at(path))?;
        let (parent, name) = split(&dir);
        if name.is_empty() {
            return Err(OutputError::Protected { path: path.to_owned(), what: "the root folder" });
        }
        Self::check_new(path, &dir, overwrite, inputs, kind)?;
        let created = create_ancestors(parent)?;
        let mut this = Self {
            path: dir.clone(),
            shown: path.to_owned(),
            kind: *kind,
            command: command.to_owned(),
            inputs: inputs.to_vec(),
            overwrite,
            outer: None,
            inner: None,
            created,
        };
        let outer = parent.join(format!(".{name}.pursuit-lock"));
        this.outer = Some(Lock::acquire(&outer, path, command)?);
        clean_siblings(&dir)?;
        // Checked again under the lock: another writer may have finished in between.
        Self::check_new(path, &dir, overwrite, inputs, kind)?;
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
        kind: &Kind,
    ) -> Result<(), OutputError> {
        match fs::symlink_metadata(dir) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(OutputError::Io { path: shown.to_owned(), source: e }),
            Ok(meta) if !meta.is_dir() && !meta.file_type().is_symlink() => {
                Err(OutputError::NotAFolder(shown.to_owned()))
            }
            Ok(_) if !overwrite => Err(OutputError::AlreadyExists(shown.to_owned())),
            Ok(_) => check_replaceable(dir, inputs, kind).map_err(|e| e.shown_as(dir, shown)),
        }
    }

    /// Claims `path` for a folder of kind `kind` that `command` writes in place over a long
    /// time. With `create`, a missing or empty folder is made (with its marker, listing the
    /// kind's files); otherwise the folder must exist. An existing folder must be of that kind
    /// (`adopt` may accept one without a marker, e.g. from an older version; it is given the
    /// marker then). Only once it is known to be of that kind are the leftovers of killed
    /// writers removed from it.
    pub fn open(
        path: &Path,
        kind: &Kind,
        command: &str,
        create: bool,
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
            kind: *kind,
            command: command.to_owned(),
            inputs: Vec::new(),
            overwrite: true,
            outer: None,
            inner: None,
            created,
        };
        fs::create_dir_all(&dir).map_err(io_at(path))?;
        this.inner = Some(Lock::acquire(&dir.join(INNER_LOCK), path, command)?);
        // Empty but for the lock and a marker that a writer killed while marking it left
        // half-written (`..pursuit-output.json.tmp-PID`): measured, a suite killed in that
        // window was refused as "not pursuit's" on its next start.
        let half_marker = |e: &fs::DirEntry| {
            temporary_of(&e.file_name().to_string_lossy()).is_some_and(|(target, _)| target == MARKER)
        };
        let empty = fs::read_dir(&dir)
            .map(|d| d.flatten().all(|e| e.file_name() == INNER_LOCK || half_marker(&e)))
            .unwrap_or(true);
        if empty {
            for e in fs::read_dir(&dir).map_err(io_at(path))?.flatten().filter(|e| half_marker(e)) {
                remove_any(&e.path())?;
            }
        }
        match Marker::read(&dir) {
            Some(m) if m.kind() == kind.name => {}
            Some(m) => {
                return Err(OutputError::WrongKind {
                    path: path.to_owned(),
                    found: m.kind().to_owned(),
                    command: m.command,
                    expected: kind.name,
                });
            }
            None if empty && create => this.mark_in_place()?,
            None if !empty && adopt(&dir) => this.mark_in_place()?,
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

    /// Rewrites the marker of a folder written in place, listing the files of its kind.
    pub fn mark_in_place(&self) -> Result<(), OutputError> {
        let files = self.kind.files.iter().map(|f| (*f).to_owned()).collect();
        Marker::new(&self.kind, &self.command, files).write(&self.path).map_err(io_at(&self.path))
    }

    /// A fresh temporary sibling `.NAME.tmp-PID` to build the folder in, marked as pursuit's
    /// (and not yet complete) from the start, so that a killed writer's copy is recognised.
    pub fn begin(&self) -> Result<PathBuf, OutputError> {
        let tmp = sibling(&self.path, "tmp");
        if fs::symlink_metadata(&tmp).is_ok() {
            remove_any(&tmp)?;
        }
        fs::create_dir(&tmp).map_err(io_at(&tmp))?;
        let marker = Marker { complete: false, ..Marker::new(&self.kind, &self.command, Vec::new()) };
        marker.write(&tmp).map_err(io_at(&tmp))?;
        Ok(tmp)
    }

    /// Marks the completed temporary folder `tmp` (its marker lists every file in it), syncs
    /// it to the disk, and renames it to the folder, replacing the old one (checked again
    /// first), which is removed only once the new one is in place.
    ///
    /// The new folder is locked before it is renamed into place (the lock is held on its lock
    /// file, which moves with it), and the old one stays locked until it is gone, so no other
    /// writer can take either in between; a command may go on writing in the new folder. Once
    /// the new folder is in place the replacement has succeeded: an old folder that cannot be
    /// removed is left, with a warning, for the next writer of the folder to remove.
    pub fn commit(&mut self, tmp: &Path) -> Result<(), OutputError> {
        let files = list_files(tmp).map_err(io_at(tmp))?;
        Marker::new(&self.kind, &self.command, files).write(tmp).map_err(io_at(tmp))?;
        sync_tree(tmp).map_err(io_at(tmp))?;
        let mut lock = Lock::acquire(&tmp.join(INNER_LOCK), &self.shown, &self.command)?;
        let dir = self.path.clone();
        let (parent, _) = split(&dir);
        if fs::symlink_metadata(&dir).is_ok() {
            if !self.overwrite {
                return Err(OutputError::AlreadyExists(self.shown.clone()));
            }
            check_replaceable(&dir, &self.inputs, &self.kind).map_err(|e| e.shown_as(&dir, &self.shown))?;
            let old = sibling(&dir, "old");
            fs::rename(&dir, &old).map_err(io_at(&dir))?;
            if let Some(held) = &mut self.inner {
                held.moved_to(old.join(INNER_LOCK));
            }
            if let Err(e) = fs::rename(tmp, &dir) {
                if fs::rename(&old, &dir).is_ok()
                    && let Some(held) = &mut self.inner
                {
                    held.moved_to(dir.join(INNER_LOCK));
                }
                return Err(OutputError::Io { path: dir, source: e });
            }
            lock.moved_to(dir.join(INNER_LOCK));
            #[cfg(test)]
            AFTER_SWAP.with(|f| f.borrow().as_ref().map(|f| f(&dir)));
            // The replacement has happened: failing to make it durable is a warning, not a
            // failure that would leave the old copy and report the new folder as not written.
            if let Err(e) = sync_dir(parent) {
                eprintln!(
                    "warning: {} is in place, but {} could not be synced ({e})",
                    self.shown.display(),
                    parent.display()
                );
            }
            drop(self.inner.take());
            if let Err(e) = remove_old(&old) {
                eprintln!(
                    "warning: {} is in place, but its old copy {} could not be removed ({e}); the next writer of the folder removes it",
                    self.shown.display(),
                    old.display()
                );
            }
        } else {
            fs::rename(tmp, &dir).map_err(io_at(&dir))?;
            lock.moved_to(dir.join(INNER_LOCK));
            if let Err(e) = sync_dir(parent) {
                eprintln!(
                    "warning: {} is in place, but {} could not be synced ({e})",
                    self.shown.display(),
                    parent.display()
                );
            }
        }
        self.inner = Some(lock);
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

/// Adds `names` (files directly in `dir`) to the list of the marker of `dir`, a folder pursuit
/// wrote, under its lock (one writer at a time): for files drawn into another command's folder
/// (`pursuit render --out`), which its next replacement then takes for its own. Returns whether
/// `dir` has a marker; without one nothing is done.
pub fn add_to_marker(dir: &Path, names: &[String], command: &str) -> Result<bool, OutputError> {
    if Marker::read(dir).is_none() {
        return Ok(false);
    }
    let _lock = Lock::acquire(&dir.join(INNER_LOCK), dir, command)?;
    let Some(mut marker) = Marker::read(dir) else { return Ok(false) };
    let before = marker.files.len();
    for name in names {
        if !marker.lists(name) {
            marker.files.push(name.clone());
        }
    }
    if marker.files.len() != before {
        marker.files.sort();
        marker.write(dir).map_err(io_at(dir))?;
    }
    Ok(true)
}

impl OutputError {
    /// The same error naming `shown` (as the user wrote it) where it named `dir`.
    pub(crate) fn shown_as(self, dir: &Path, shown: &Path) -> Self {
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
            OutputError::IsSymlink(p) => OutputError::IsSymlink(fix(p)),
            OutputError::HoldsSymlink { path, link } => OutputError::HoldsSymlink { path: fix(path), link },
            OutputError::WrongKind { path, found, command, expected } => {
                OutputError::WrongKind { path: fix(path), found, command, expected }
            }
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEST: Kind = Kind::whole("test");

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
            OutputDir::create(&out, &TEST, "test", false, &[]).unwrap().write(|tmp| {
                fs::write(tmp.join("half"), "x").unwrap();
                Err(OutputError::Io { path: tmp.to_owned(), source: io::Error::other("killed") })
            });
        assert!(failed.is_err());
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 0, "nothing left behind");
        for content in ["first", "second"] {
            OutputDir::create(&out, &TEST, "test", true, &[])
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
        let err = OutputDir::create(&user, &TEST, "test", true, &[]).unwrap_err();
        assert!(matches!(err, OutputError::NotOurs(_)), "{err}");
        assert!(user.join("thesis.txt").exists());

        // Ours, but the user added a file.
        let ours = root.path().join("ours");
        OutputDir::create(&ours, &TEST, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["a/b.csv"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        fill(&ours, &["a/notes.txt"]);
        let err = OutputDir::create(&ours, &TEST, "test", true, &[]).unwrap_err().to_string();
        assert!(err.contains("a/notes.txt"), "{err}");
        fs::remove_file(ours.join("a/notes.txt")).unwrap();

        // A nested folder of another writer is fine; its input is not.
        OutputDir::create(&ours.join("analysis"), &Kind::whole("analysis"), "analyze", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["report.md"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        let input = ours.join("a/b.csv");
        let err = OutputDir::create(&ours, &TEST, "test", true, &[input]).unwrap_err();
        assert!(matches!(err, OutputError::ContainsInput { .. }), "{err}");
        OutputDir::create(&ours, &TEST, "test", true, &[]).unwrap();
    }

    #[test]
    fn a_file_is_not_replaced_and_not_touched() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("F");
        fs::write(&file, "mine").unwrap();
        for overwrite in [false, true] {
            let err = OutputDir::create(&file, &TEST, "test", overwrite, &[]).unwrap_err();
            assert!(matches!(err, OutputError::NotAFolder(_)), "{err}");
        }
        assert_eq!(fs::read_to_string(&file).unwrap(), "mine");
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
    }

    #[test]
    fn ancestors_of_the_working_folder_are_protected() {
        let cwd = std::env::current_dir().unwrap();
        for p in [cwd.clone(), cwd.join(".."), PathBuf::from("/")] {
            let err = check_replaceable(&resolve(&p).unwrap(), &[], &TEST).unwrap_err();
            assert!(matches!(err, OutputError::Protected { .. }), "{p:?}: {err}");
        }
    }

    #[test]
    fn one_writer_at_a_time() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let first = OutputDir::create(&out, &TEST, "first", false, &[]).unwrap();
        let err = OutputDir::create(&out, &TEST, "second", false, &[]).unwrap_err().to_string();
        assert!(err.contains("being written") && err.contains("pursuit first"), "{err}");
        drop(first);
        OutputDir::create(&out, &TEST, "second", false, &[]).unwrap();
    }

    #[test]
    fn leftovers_of_killed_writers_are_removed_and_an_interrupted_swap_is_undone() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let dead = root.path().join(".out.tmp-999999");
        fill(&dead, &["half"]);
        Marker { complete: false, ..Marker::new(&TEST, "test", vec![]) }.write(&dead).unwrap();
        let user = root.path().join(".out.tmp-notapid");
        fill(&user, &["mine"]);
        OutputDir::create(&out, &TEST, "test", false, &[]).unwrap();
        assert!(!dead.exists());
        assert!(user.exists(), "only pursuit's own names are removed");

        // Killed between renaming the old folder away and the new one in.
        let old = root.path().join(".out.old-999998");
        fill(&old, &["old-file"]);
        Marker::new(&TEST, "test", vec!["old-file".into()]).write(&old).unwrap();
        fs::remove_dir(&out).ok();
        let _claim = OutputDir::create(&out, &TEST, "test", true, &[]).unwrap();
        assert!(out.join("old-file").exists(), "the old folder is put back");
        assert!(!old.exists());
    }

    #[test]
    fn a_folder_left_with_a_half_written_marker_is_taken_up_and_one_with_a_users_file_is_not() {
        const SUITE: Kind = Kind::in_place("suite-test", &[]);
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        fs::create_dir(&out).unwrap();
        fs::write(out.join(format!(".{MARKER}.tmp-999996")), "{\"prog").unwrap();
        OutputDir::open(&out, &SUITE, "test", true, |_| false).unwrap();
        assert!(Marker::read(&out).is_some(), "marked as the suite's");
        assert!(!out.join(format!(".{MARKER}.tmp-999996")).exists(), "the half-written marker is gone");
        let mine = root.path().join("mine");
        fs::create_dir(&mine).unwrap();
        fs::write(mine.join("notes.txt"), "x").unwrap();
        assert!(matches!(
            OutputDir::open(&mine, &SUITE, "test", true, |_| false),
            Err(OutputError::NotOurs(_))
        ));
    }

    #[test]
    fn settling_puts_a_killed_writers_complete_copy_in_place_so_a_later_claim_sees_it() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let done = root.path().join(".out.tmp-999997");
        fill(&done, &["result"]);
        Marker::new(&TEST, "test", vec!["result".into()]).write(&done).unwrap();
        settle(&out).unwrap();
        assert!(out.join("result").exists() && !done.exists(), "the complete copy is in place");
        // The claim a caller then makes sees the folder it decided on: without --overwrite it
        // is refused at once, with it the folder is replaced.
        assert!(matches!(
            OutputDir::create(&out, &TEST, "test", false, &[]),
            Err(OutputError::AlreadyExists(_))
        ));
        assert!(OutputDir::create(&out, &TEST, "test", true, &[]).is_ok());
        // Nothing beside a folder, or no parent at all: nothing to do.
        settle(&root.path().join("none")).unwrap();
        settle(&root.path().join("no/parent")).unwrap();
        assert!(!root.path().join("no").exists());
    }

    #[test]
    fn a_users_hidden_file_with_a_pursuit_like_name_is_not_taken_for_a_leftover() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        OutputDir::create(&out, &TEST, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["a.csv"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        // A folder with a pursuit-like name but no marker, and a file copy of an unlisted name.
        fill(&out, &[".backup.old-2024/notes.txt", ".notes.tmp-5"]);
        let err = OutputDir::create(&out, &TEST, "test", true, &[]).unwrap_err().to_string();
        assert!(err.contains(".backup.old-2024/notes.txt") && err.contains(".notes.tmp-5"), "{err}");
        // Beside the folder, too: a user's `.out.tmp-1` without a marker stays.
        fill(root.path(), &[".out.tmp-1/mine.txt"]);
        fs::remove_dir_all(out.join(".backup.old-2024")).unwrap();
        fs::remove_file(out.join(".notes.tmp-5")).unwrap();
        OutputDir::create(&out, &TEST, "test", true, &[]).unwrap();
        assert!(root.path().join(".out.tmp-1/mine.txt").exists());
    }

    #[test]
    fn a_folder_of_another_kind_is_not_replaced_but_one_of_the_same_kind_is() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        let (run, games) = (Kind::in_place("run", &["config.json"]), Kind::whole("games"));
        OutputDir::create(&out, &run, "train", false, &[])
            .unwrap()
            .write(|_| Ok::<_, OutputError>(()))
            .unwrap();
        let err = OutputDir::create(&out, &games, "simulate", true, &[]).unwrap_err();
        assert!(matches!(err, OutputError::WrongKind { .. }), "{err}");
        assert!(err.to_string().contains("`run` folder (written by `pursuit train`)"), "{err}");
        // Games written by one command are replaced by another that writes games.
        let g = root.path().join("games");
        OutputDir::create(&g, &games, "python records.write", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["games.csv"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        OutputDir::create(&g, &games, "simulate", true, &[]).unwrap();
    }

    #[test]
    fn the_files_of_its_kind_are_the_writers_even_when_an_older_marker_leaves_one_out() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        let run = Kind::in_place("run", &["metrics.csv", "exploitability.csv"]);
        fs::create_dir(&out).unwrap();
        fill(&out, &["metrics.csv", "exploitability.csv"]);
        Marker::new(&run, "train", vec!["metrics.csv".into()]).write(&out).unwrap();
        OutputDir::create(&out, &run, "train", true, &[]).unwrap();
        // Another kind's files are not.
        let other = Kind::in_place("run", &["metrics.csv"]);
        let err = OutputDir::create(&out, &other, "train", true, &[]).unwrap_err().to_string();
        assert!(err.contains("exploitability.csv"), "{err}");
    }

    #[test]
    fn a_replaced_folder_is_locked_from_before_its_rename_and_a_kept_old_copy_is_no_failure() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let mut claim = OutputDir::create(&out, &TEST, "test", false, &[]).unwrap();
        let tmp = claim.begin().unwrap();
        fill(&tmp, &["f"]);
        claim.commit(&tmp).unwrap();
        // A writer in place is refused while the claim lives: the lock came with the folder.
        let err = OutputDir::open(&out, &TEST, "other", false, |_| false).unwrap_err().to_string();
        assert!(err.contains("being written") && err.contains("pursuit test"), "{err}");
        drop(claim);
        // Between the renames and after them, a writer in place is refused too.
        let refused = std::rc::Rc::new(std::cell::Cell::new(None));
        let seen = std::rc::Rc::clone(&refused);
        AFTER_SWAP.with(|f| {
            *f.borrow_mut() = Some(Box::new(move |dir: &Path| {
                seen.set(Some(OutputDir::open(dir, &TEST, "other", false, |_| false).is_err()));
            }))
        });
        let mut claim = OutputDir::create(&out, &TEST, "test", true, &[]).unwrap();
        let tmp = claim.begin().unwrap();
        fill(&tmp, &["f"]);
        let result = claim.commit(&tmp);
        AFTER_SWAP.with(|f| *f.borrow_mut() = None);
        result.unwrap();
        assert_eq!(refused.get(), Some(true), "the swapped-in folder is locked");
        drop(claim);
        // A replacement whose old copy cannot be removed has still succeeded.
        let mut claim = OutputDir::create(&out, &TEST, "test", true, &[]).unwrap();
        let tmp = claim.begin().unwrap();
        fill(&tmp, &["g"]);
        KEEP_OLD.with(|k| k.set(true));
        let result = claim.commit(&tmp);
        KEEP_OLD.with(|k| k.set(false));
        result.unwrap();
        assert!(out.join("g").exists() && !out.join("f").exists());
        drop(claim);
        let olds = || {
            fs::read_dir(root.path())
                .unwrap()
                .flatten()
                .filter(|e| e.file_name().to_string_lossy().contains(".old-"))
                .count()
        };
        assert_eq!(olds(), 1, "the old copy is kept");
        OutputDir::create(&out, &TEST, "test", true, &[]).unwrap();
        assert_eq!(olds(), 0, "and removed by the next writer");
    }

    #[test]
    fn a_folder_that_appears_after_a_claim_without_overwrite_is_not_replaced() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let mut claim = OutputDir::create(&out, &TEST, "test", false, &[]).unwrap();
        let tmp = claim.begin().unwrap();
        // Meanwhile the folder appears, one pursuit could replace.
        let other = root.path().join("other");
        OutputDir::create(&other, &TEST, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["theirs"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        fs::rename(&other, &out).unwrap();
        let err = claim.commit(&tmp).unwrap_err();
        assert!(matches!(err, OutputError::AlreadyExists(_)), "{err}");
        assert!(out.join("theirs").exists());
    }

    #[test]
    fn files_added_to_a_marker_are_listed_under_its_lock() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        OutputDir::create(&out, &TEST, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["a"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        fill(&out, &["fig.png"]);
        assert!(add_to_marker(&out, &["fig.png".into()], "render").unwrap());
        assert_eq!(Marker::read(&out).unwrap().files, vec!["a".to_owned(), "fig.png".to_owned()]);
        // Not while another writer holds it.
        let held = OutputDir::open(&out, &TEST, "test", false, |_| false).unwrap();
        assert!(matches!(add_to_marker(&out, &["b".into()], "render"), Err(OutputError::Locked { .. })));
        drop(held);
        assert!(!add_to_marker(root.path(), &["x".into()], "render").unwrap(), "no marker, nothing done");
    }

    #[test]
    fn a_symbolic_link_inside_is_named() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        OutputDir::create(&out, &TEST, "test", false, &[])
            .unwrap()
            .write(|t| {
                fill(t, &["a/b.csv"]);
                Ok::<_, OutputError>(())
            })
            .unwrap();
        fs::remove_file(out.join("a/b.csv")).unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("/etc/hostname", out.join("a/b.csv")).unwrap();
            let err = OutputDir::create(&out, &TEST, "test", true, &[]).unwrap_err().to_string();
            assert!(err.contains("holds a symbolic link, a/b.csv"), "{err}");
        }
    }

    #[test]
    fn a_file_added_while_the_new_folder_is_filled_stops_the_replacement() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        OutputDir::create(&out, &TEST, "test", false, &[])
            .unwrap()
            .write(|_| Ok::<_, OutputError>(()))
            .unwrap();
        let result = OutputDir::create(&out, &TEST, "test", true, &[]).unwrap().write(|_| {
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
        let err = OutputDir::create(&out, &TEST, "test", false, &[]).unwrap_err();
        assert!(matches!(err, OutputError::NotALock(_)), "{err}");
        assert_eq!(fs::read_to_string(&lock).unwrap(), "my diary");
        #[cfg(unix)]
        {
            fs::remove_file(&lock).unwrap();
            fs::write(root.path().join("thesis.txt"), "t").unwrap();
            std::os::unix::fs::symlink(root.path().join("thesis.txt"), &lock).unwrap();
            assert!(OutputDir::create(&out, &TEST, "test", false, &[]).is_err());
            assert_eq!(fs::read_to_string(root.path().join("thesis.txt")).unwrap(), "t");
        }
    }
}
