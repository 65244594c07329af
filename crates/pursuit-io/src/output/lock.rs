//! The lock that keeps a second writer out of a folder: an operating-system lock on a small
//! file (`.NAME.pursuit-lock` beside a folder, or `.pursuit-lock` inside it) naming its holder,
//! released when the process ends, even by a kill.

use super::OutputError;
use super::marker::{INNER_LOCK, Marker};
use super::names::temporary_of;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// The largest lock file: `pid N: pursuit COMMAND`.
const LOCK_LIMIT: u64 = 256;

/// Opens `path` (for writing too when `write`, creating it when `create`) without following a
/// symbolic link at its final name (`O_NOFOLLOW`): checking the name first and opening it after
/// would let a link put there in between be followed.
fn open_nofollow(path: &Path, write: bool, create: bool) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true).write(write).create(create).truncate(false);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW);
    }
    options.open(path)
}

/// Whether `file` (open) is a lock file pursuit wrote: a plain file, empty or holding `pid N:
/// pursuit COMMAND`.
fn holds_a_lock(file: &File) -> bool {
    let Ok(meta) = file.metadata() else { return false };
    if !meta.is_file() || meta.len() > LOCK_LIMIT {
        return false;
    }
    let mut text = String::new();
    if file.take(LOCK_LIMIT).read_to_string(&mut text).is_err() {
        return false;
    }
    text.is_empty() || (text.starts_with("pid ") && text.contains(": pursuit "))
}

/// Whether `path` is a lock file pursuit wrote (a symbolic link never is).
pub(crate) fn is_lock_file(path: &Path) -> bool {
    open_nofollow(path, false, false).is_ok_and(|f| holds_a_lock(&f))
}

/// Whether the hidden entry `name` of a folder listed by `marker` is pursuit's own: its lock, a
/// lock of a nested writer, a temporary or old copy of a listed file, or a temporary or old
/// folder with a pursuit marker.
pub(crate) fn is_leftover(dir: &Path, name: &str, marker: &Marker) -> bool {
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

/// An exclusive lock held on a lock file.
#[derive(Debug)]
pub(crate) struct Lock {
    path: PathBuf,
    file: File,
}

impl Lock {
    /// Locks `path` for `command`, or says who holds it (`shown` names the folder).
    pub(crate) fn acquire(path: &Path, shown: &Path, command: &str) -> Result<Self, OutputError> {
        let not_a_lock = || OutputError::NotALock(path.to_owned());
        // A writer that ends removes its lock file; one that opened the file before that and
        // locks it after would hold a lock on a removed file, so check that the locked file is
        // still the one at the path (and try again if not).
        for _ in 0..16 {
            let mut file = match open_nofollow(path, true, true) {
                Ok(f) => f,
                // ELOOP: the name is a symbolic link; a folder cannot be opened for writing.
                Err(e) if e.raw_os_error() == Some(libc::ELOOP) => return Err(not_a_lock()),
                Err(e) if e.kind() == io::ErrorKind::IsADirectory => return Err(not_a_lock()),
                Err(e) => return Err(OutputError::Io { path: path.to_owned(), source: e }),
            };
            if !holds_a_lock(&file) {
                return Err(not_a_lock());
            }
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    let mut holder = String::new();
                    let _ = io::Seek::rewind(&mut file);
                    let _ = (&file).take(LOCK_LIMIT).read_to_string(&mut holder);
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
                let io_err = |source| OutputError::Io { path: path.to_owned(), source };
                file.set_len(0).map_err(io_err)?;
                io::Seek::rewind(&mut file).map_err(io_err)?;
                file.write_all(holder.as_bytes()).map_err(io_err)?;
                return Ok(Self { path: path.to_owned(), file });
            }
        }
        Err(OutputError::Io {
            path: path.to_owned(),
            source: io::Error::other("the lock file keeps being replaced"),
        })
    }

    /// The lock's file is now at `path` (its folder was renamed): the lock itself, held on the
    /// file, moved with it.
    pub(crate) fn moved_to(&mut self, path: PathBuf) {
        self.path = path;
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
        // hold a lock on it by then; only if the file at the path is still this lock's.
        if same_file(&self.file, &self.path) {
            let _ = fs::remove_file(&self.path);
        }
    }
}
