//! Reading configuration: a TOML file, then `--set path.to.field=value` overrides (as Hydra
//! does), then typed deserialisation that rejects unknown keys and names the field at fault.
//!
//! Generic over the configuration type, so every crate's settings load the same way.

use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a configuration could not be loaded.
#[derive(Debug, Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("cannot read config file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("config file {path} is not valid TOML: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A `--set` argument is malformed or cannot be applied.
    #[error("--set {arg}: {reason}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
    /// A value has the wrong type, or a key is unknown.
    #[error("{origin}: {field}: {message}")]
    Field {
        /// The file (and `with --set overrides` when there were any).
        origin: String,
        /// The dotted path of the field, e.g. `game.width`.
        field: String,
        /// The deserialiser's message.
        message: String,
    },
}

/// Applies one `path.to.field=value` override to `table`. The value is read as a TOML value
/// (`12`, `true`, `"semi"`, `[1, 2]`, `{ x = 1 }`), or taken as a bare string if it is not one
/// (`--set game.boundary=semi`).
pub fn apply_override(table: &mut toml::Table, arg: &str) -> Result<(), LoadError> {
    let err =
        |reason: &str| LoadError::Override { arg: pursuit_io::files::short(arg), reason: reason.to_owned() };
    let (path, raw) = arg.split_once('=').ok_or_else(|| err("expected path.to.field=value"))?;
    let path = path.trim();
    if path.is_empty() || path.split('.').any(|k| k.trim().is_empty()) {
        return Err(err("the path must be dot-separated keys, e.g. game.width"));
    }
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").expect("parsed table has key v"),
        // What looks like a number but is not one TOML reads (1e400, 1_000_) is refused with
        // the reason, rather than passed on as a string.
        Err(e) if raw.trim().starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+') => {
            return Err(err(&format!(
                "'{}' is not a valid value: {}",
                pursuit_io::files::short(raw.trim()),
                e.message()
            )));
        }
        Err(_) => toml::Value::String(raw.to_owned()),
    };
    let keys: Vec<&str> = path.split('.').map(str::trim).collect();
    let mut here = table;
    for (i, key) in keys[..keys.len() - 1].iter().enumerate() {
        let entry = here.entry((*key).to_owned()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(err(&format!("{} is not a table", keys[..=i].join("."))));
            }
        };
    }
    here.insert(keys[keys.len() - 1].to_owned(), value);
    Ok(())
}

/// Deserialises `table` into `T`, naming the field at fault on error.
pub fn from_table<T: DeserializeOwned>(table: toml::Table, source: &str) -> Result<T, LoadError> {
    let value = toml::Value::Table(table);
    serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        let message = one_line(&e.into_inner().to_string());
        // The deserialiser ends with "in `game.width`", which the error names already.
        let message = match message.rfind(" in `") {
            Some(at) if message.ends_with('`') => message[..at].to_owned(),
            _ => message,
        };
        let message = pursuit_io::files::short(message.trim());
        LoadError::Field { origin: source.to_owned(), field, message }
    })
}

/// A message on one line: its lines joined by spaces.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The message of a TOML error in `text`, on one line, with the line it is on: `invalid
/// floating-point number (line 4)`.
pub fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    pursuit_io::files::short(&one_line(e.message()))
        + &line.map(|l| format!(" (line {l})")).unwrap_or_default()
}

/// Parses TOML `text` (named `source` in errors), applies `overrides`, and deserialises.
pub fn parse<T: DeserializeOwned>(text: &str, source: &Path, overrides: &[String]) -> Result<T, LoadError> {
    let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| LoadError::Syntax {
        path: source.to_owned(),
        message: toml_message(text, &e),
    })?;
    for arg in overrides {
        apply_override(&mut table, arg)?;
    }
    let name = if overrides.is_empty() {
        source.display().to_string()
    } else {
        format!("{} with --set overrides", source.display())
    };
    from_table(table, &name)
}

/// Reads the TOML file `path` (at most [`pursuit_io::files::CONFIG_LIMIT`] bytes), applies
/// `overrides`, and deserialises.
pub fn load<T: DeserializeOwned>(path: &Path, overrides: &[String]) -> Result<T, LoadError> {
    let text = pursuit_io::files::read_text(path, pursuit_io::files::CONFIG_LIMIT)
        .map_err(|source| LoadError::Read { path: path.to_owned(), source })?;
    parse(&text, path, overrides)
}

/// The first setting in which two configurations differ, as `(path, first value, second
/// value)`, comparing their serialised forms field by field in order: `game.width`, `6`, `5`.
/// `None` when they are equal. Values are shown as JSON, shortened.
pub fn first_difference<T: serde::Serialize>(a: &T, b: &T, prefix: &str) -> Option<(String, String, String)> {
    let (a, b) = (serde_json::to_value(a).ok()?, serde_json::to_value(b).ok()?);
    diff_values(&a, &b, prefix)
}

/// [`first_difference`] on JSON values.
pub fn diff_values(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    let join = |k: &str| if path.is_empty() { k.to_owned() } else { format!("{path}.{k}") };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                match y.get(k) {
                    Some(w) => {
                        if let Some(d) = diff_values(v, w, &join(k)) {
                            return Some(d);
                        }
                    }
                    None => return Some((join(k), show(v), "(absent)".into())),
                }
            }
            y.iter().find(|(k, _)| !x.contains_key(*k)).map(|(k, w)| (join(k), "(absent)".into(), show(w)))
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            x.iter().zip(y).enumerate().find_map(|(i, (v, w))| diff_values(v, w, &format!("{path}[{i}]")))
        }
        _ if a == b => None,
        _ => Some((path.to_owned(), show(a), show(b))),
    }
}

fn show(v: &serde_json::Value) -> String {
    // A single-precision setting comes out of `serde_json::to_value` widened to f64
    // (0.01 as 0.009999999776482582): shown as the f32 it is when it is one.
    if let Some(x) = v.as_f64().filter(|_| v.is_f64())
        && (x as f32) as f64 == x
    {
        return format!("{}", x as f32);
    }
    pursuit_io::files::short(&v.to_string())
}

/// A 64-bit FNV-1a hash of `bytes`, as 16 hex digits: a stable fingerprint of a configuration
/// (its canonical JSON) or of a file's content, for telling whether it changed.
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GameConfig;

    #[test]
    fn a_single_precision_setting_is_shown_as_written() {
        #[derive(serde::Serialize)]
        struct S {
            lr: f32,
        }
        let d = first_difference(&S { lr: 0.01 }, &S { lr: 0.02 }, "train").unwrap();
        assert_eq!(d, ("train.lr".to_owned(), "0.01".to_owned(), "0.02".to_owned()));
        let v = serde_json::json!(0.1);
        assert_eq!(show(&v), "0.1", "an f64 that is not an f32 prints as itself");
    }
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        #[serde(default)]
        game: GameConfig,
    }

    fn parse_with(text: &str, sets: &[&str]) -> Result<File, LoadError> {
        let sets: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
        parse(text, Path::new("test.toml"), &sets)
    }

    #[test]
    fn overrides_replace_values_and_create_tables() {
        let f = parse_with("[game]\nwidth = 8\n", &["game.width=12", "game.boundary=semi"]).unwrap();
        assert_eq!(f.game.width, 12);
        assert_eq!(f.game.boundary, crate::Boundary::Semi);
        let f = parse_with("", &["game.height=7"]).unwrap();
        assert_eq!(f.game.height, 7);
    }

    #[test]
    fn unknown_key_names_the_field() {
        let err = parse_with("[game]\nwidht = 8\n", &[]).unwrap_err().to_string();
        assert!(err.contains("game.widht") && err.contains("unknown field"), "{err}");
        let err = parse_with("", &["game.speed=2"]).unwrap_err().to_string();
        assert!(err.contains("game.speed") && err.contains("--set"), "{err}");
    }

    #[test]
    fn wrong_type_names_the_field() {
        let err = parse_with("[game]\nwidth = -3\n", &[]).unwrap_err().to_string();
        assert!(err.contains("game.width"), "{err}");
    }

    #[test]
    fn malformed_override_is_refused() {
        for bad in ["game.width", "=3", "game..width=3"] {
            assert!(matches!(parse_with("", &[bad]), Err(LoadError::Override { .. })), "{bad}");
        }
        let err = parse_with("[game]\nwidth = 8\n", &["game.width.x=1"]).unwrap_err().to_string();
        assert!(err.contains("game.width is not a table"), "{err}");
    }

    #[test]
    fn the_first_difference_is_named() {
        let a = GameConfig::default();
        let b = GameConfig { height: 6, obstacles: vec![crate::Rect::new(0, 0, 1, 1)], ..a.clone() };
        assert_eq!(first_difference(&a, &a, "game"), None);
        assert_eq!(first_difference(&a, &b, "game"), Some(("game.height".into(), "10".into(), "6".into())));
        let c = GameConfig { obstacles: b.obstacles.clone(), ..a.clone() };
        assert_eq!(first_difference(&a, &c, "game").unwrap().0, "game.obstacles");
        assert_ne!(fingerprint(b"a"), fingerprint(b"b"));
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
    }

    #[test]
    fn syntax_error_names_the_file() {
        let err = parse_with("[game\n", &[]).unwrap_err().to_string();
        assert!(err.contains("test.toml") && err.contains("not valid TOML"), "{err}");
    }
}
