//! Reading and writing single files safely: a file is replaced atomically (written to a
//! temporary sibling and renamed), and a file is read only up to a size limit, so that a path
//! such as `/dev/zero` or a huge file given by mistake ends in a clear error, not in memory
//! running out. A file written is synced to the disk before it is renamed into place, and the
//! rename after, so "the old content or the new, never a part" holds after a power cut too, not
//! only after a kill. Folders are [`crate::output`]'s.

use std::fs;
use std::io::{self, Read, Write};
use std::path::Path;

/// The largest configuration file read (TOML or JSON settings): 16 MiB.
pub const CONFIG_LIMIT: u64 = 16 << 20;

/// Writes `bytes` to `path` through a temporary sibling file, synced, and a rename, so `path`
/// holds either its old content or the new, never a part.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    write_with(path, |file| file.write_all(bytes.as_ref()))
}

/// Writes `path` as [`write_file`] does, its content written by `fill` into the temporary file.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut io::BufWriter<fs::File>) -> io::Result<()>,
) -> io::Result<()> {
    let name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = (|| {
        let mut out = io::BufWriter::new(fs::File::create(&tmp)?);
        fill(&mut out)?;
        out.into_inner().map_err(io::IntoInnerError::into_error)?.sync_all()?;
        fs::rename(&tmp, path)?;
        sync_dir(path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")))
    })();
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written
}

/// Syncs the folder `dir` itself (its entries: a file renamed into it, or out of it).
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    fs::File::open(dir)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Syncs every file and folder under `dir`, `dir` included, before the folder is renamed into
/// place: a rename is only as durable as what it names.
pub fn sync_tree(dir: &Path) -> io::Result<()> {
    let mut stack = vec![dir.to_owned()];
    while let Some(here) = stack.pop() {
        for entry in fs::read_dir(&here)? {
            let entry = entry?;
            let kind = entry.file_type()?;
            if kind.is_dir() {
                stack.push(entry.path());
            } else if kind.is_file() {
                fs::File::open(entry.path())?.sync_all()?;
            }
        }
        sync_dir(&here)?;
    }
    Ok(())
}

/// Reads at most `limit` bytes of `path`; a longer file (or an endless one) is an error that
/// says so.
pub fn read_bytes(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let file = fs::File::open(path)?;
    if file.metadata()?.is_dir() {
        return Err(io::Error::new(io::ErrorKind::IsADirectory, "is a folder, not a file"));
    }
    let mut buf = Vec::new();
    file.take(limit + 1).read_to_end(&mut buf)?;
    if buf.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::FileTooLarge,
            format!("is larger than {} (the limit for this kind of file)", bytes_text(limit)),
        ));
    }
    Ok(buf)
}

/// [`read_bytes`] as UTF-8 text.
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_bytes(path, limit)?).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// An output file (JSON or a CSV table) that could not be read as the type it should hold:
/// the one error of every typed reader of the stages' outputs.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: io::Error,
    },
    /// The file is not that type's (a missing or misspelt field or column, a wrong value).
    #[error("{path} line {line}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// Line of the error, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

impl FileError {
    /// `path` could not be read.
    pub fn io(path: &Path, source: io::Error) -> Self {
        Self::Io { path: path.display().to_string(), source }
    }

    /// Line `line` of `path` is not what it should be.
    pub fn invalid(path: &Path, line: usize, message: impl Into<String>) -> Self {
        Self::Invalid { path: path.display().to_string(), line, message: message.into() }
    }
}

/// Reads the JSON file `path` (at most [`CONFIG_LIMIT`] bytes) as a `T`: every output file
/// that one stage writes and another reads is a typed struct, read with this.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, FileError> {
    let text = read_text(path, CONFIG_LIMIT).map_err(|source| FileError::io(path, source))?;
    serde_json::from_str(&text).map_err(|e| FileError::invalid(path, e.line(), e.to_string()))
}

/// `text` cut to at most 100 characters and kept on one line, for messages that quote what a
/// file or an argument holds (a 50 MB field is not echoed back, a quoted field spanning lines
/// does not break the message).
pub fn short(text: &str) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == 100 {
            out.push_str("...");
            break;
        }
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

/// A byte count in words: `16 MiB`.
pub fn bytes_text(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u < UNITS.len() - 1 {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} bytes")
    } else if v.fract() == 0.0 {
        format!("{v:.0} {}", UNITS[u])
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_are_replaced_whole_and_read_within_a_limit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.json");
        write_file(&path, "first").unwrap();
        write_file(&path, "second").unwrap();
        assert_eq!(read_text(&path, 6).unwrap(), "second");
        let err = read_text(&path, 5).unwrap_err();
        assert!(err.to_string().contains("larger than 5 bytes"), "{err}");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left");
        let err = read_text(Path::new("/dev/zero"), 1 << 10).unwrap_err();
        assert!(err.to_string().contains("larger than 1 KiB"), "{err}");
        assert_eq!(bytes_text(16 << 20), "16 MiB");
    }
}
