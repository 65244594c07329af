//! Writing a folder so that a killed run leaves nothing half-written: fill a hidden temporary
//! sibling, then rename it into place. Used by every command that writes a results folder.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// A hidden sibling of `dir` for work in progress: `.{name}.{tag}-{pid}`.
pub fn sibling(dir: &Path, tag: &str) -> PathBuf {
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    dir.with_file_name(format!(".{name}.{tag}-{}", std::process::id()))
}

/// Creates a fresh, empty temporary sibling of `dir` (and `dir`'s parent if needed).
pub fn begin(dir: &Path) -> io::Result<PathBuf> {
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent)?;
    }
    let tmp = sibling(dir, "tmp");
    if tmp.exists() {
        fs::remove_dir_all(&tmp)?;
    }
    fs::create_dir(&tmp)?;
    Ok(tmp)
}

/// Moves the completed temporary folder `tmp` to `dir`, replacing an existing `dir` (which is
/// removed only once the new one is in place).
pub fn commit(tmp: &Path, dir: &Path) -> io::Result<()> {
    if dir.exists() {
        let old = sibling(dir, "old");
        fs::rename(dir, &old)?;
        fs::rename(tmp, dir)?;
        fs::remove_dir_all(&old)
    } else {
        fs::rename(tmp, dir)
    }
}

/// Writes `bytes` to `path` through a temporary sibling file and a rename, so `path` holds
/// either its old content or the new, never a part.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    let name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    fs::write(&tmp, bytes)?;
    fs::rename(&tmp, path)
}

/// Removes an abandoned temporary folder, ignoring errors (used on the failure path).
pub fn abandon(tmp: &Path) {
    let _ = fs::remove_dir_all(tmp);
}

/// Fills a fresh temporary sibling of `dir` with `fill`, then renames it to `dir` (replacing an
/// existing one); on failure the temporary folder is removed and `dir` is left as it was.
pub fn write_dir<T, E: From<io::Error>>(
    dir: &Path,
    fill: impl FnOnce(&Path) -> Result<T, E>,
) -> Result<T, E> {
    let tmp = begin(dir)?;
    match fill(&tmp) {
        Ok(value) => {
            commit(&tmp, dir)?;
            Ok(value)
        }
        Err(e) => {
            abandon(&tmp);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_fill_leaves_nothing_and_a_good_one_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let failed: Result<(), io::Error> = write_dir(&out, |tmp| {
            fs::write(tmp.join("half"), "x")?;
            Err(io::Error::other("killed"))
        });
        assert!(failed.is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0, "nothing left behind");
        for content in ["first", "second"] {
            write_dir(&out, |tmp| fs::write(tmp.join("f"), content)).unwrap();
            assert_eq!(fs::read_to_string(out.join("f")).unwrap(), content);
        }
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
