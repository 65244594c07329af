//! Reading back what a figure drew, for tests that check a figure's content rather than its
//! existence: the elements of an SVG written by plotters, and the size in a PNG's header.

use std::path::Path;

/// The attributes `(name, value)` of every `<tag ...>` element of `svg` that has
/// `attr="value"` (plotters writes one element per line, attributes quoted with `"`).
pub fn elements<'a>(svg: &'a str, tag: &str, attr: &str, value: &str) -> Vec<Vec<(&'a str, &'a str)>> {
    let want = format!("{attr}=\"{value}\"");
    svg.split(&format!("<{tag} "))
        .skip(1)
        .map(|e| e.split('>').next().unwrap_or(""))
        .filter(|e| e.contains(&want))
        .map(|e| {
            e.split("\" ")
                .filter_map(|kv| kv.split_once("=\""))
                .map(|(k, v)| (k.trim(), v.trim_end_matches(['"', '/'])))
                .collect()
        })
        .collect()
}

/// The attribute `key` of an element of [`elements`] as a number.
///
/// # Panics
/// If the element has no such attribute or it is not a number (a test's failure).
pub fn number(element: &[(&str, &str)], key: &str) -> f64 {
    element
        .iter()
        .find(|(k, _)| *k == key)
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or_else(|| panic!("no number '{key}' in {element:?}"))
}

/// The width and height in the header of the PNG file `file`.
///
/// # Panics
/// If the file cannot be read or is not a PNG (a test's failure).
pub fn png_size(file: &Path) -> (u32, u32) {
    let bytes = std::fs::read(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    assert!(bytes.len() >= 24 && &bytes[1..4] == b"PNG", "{} is not a PNG", file.display());
    let dim = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (dim(16), dim(20))
}
