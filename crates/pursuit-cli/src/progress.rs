//! Progress bars for long work: count, rate and ETA on standard error (hidden when it is not a
//! terminal). Every bar joins one shared [`MultiProgress`], so the bar of `pursuit reproduce`
//! and the bar of the step it runs are drawn one above the other.

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::sync::OnceLock;

/// The bars on screen.
pub fn multi() -> &'static MultiProgress {
    static MULTI: OnceLock<MultiProgress> = OnceLock::new();
    MULTI.get_or_init(MultiProgress::new)
}

/// A bar over `total` items of `unit` (e.g. `games`).
pub fn bar(total: u64, what: &str, unit: &str) -> ProgressBar {
    let bar = multi().add(ProgressBar::new(total));
    let template = format!("{what} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{per_sec}}, ETA {{eta}}) {{msg}}");
    bar.set_style(ProgressStyle::with_template(&template).expect("valid template").progress_chars("=> "));
    bar
}
