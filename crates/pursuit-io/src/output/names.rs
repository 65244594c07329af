//! Names: paths resolved the way the operating system sees them, the folders never replaced,
//! and the hidden names beside a folder (`.NAME.tmp-PID`, `.NAME.old-PID`) that pursuit's
//! writers use and that the next writer recognises as a killed one's leftovers.

use std::io;
use std::path::{Component, Path, PathBuf};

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
pub(crate) fn resolve_output(path: &Path) -> io::Result<PathBuf> {
    match path.components().next_back() {
        Some(Component::Normal(name)) => {
            let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Ok(resolve(parent)?.join(name))
        }
        _ => resolve(path),
    }
}

/// Why `dir` (resolved) may never be replaced, if it may not.
pub(crate) fn protected(dir: &Path) -> Option<&'static str> {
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
pub(crate) fn temporary_of(name: &str) -> Option<(String, &'static str)> {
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

/// The parent folder and the final name of a resolved path.
pub(crate) fn split(dir: &Path) -> (&Path, String) {
    let parent = dir.parent().unwrap_or(Path::new("/"));
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    (parent, name)
}

/// `.NAME.TAG-PID` beside `dir`, for this process.
pub(crate) fn sibling(dir: &Path, tag: &str) -> PathBuf {
    let (parent, name) = split(dir);
    parent.join(format!(".{name}.{tag}-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
