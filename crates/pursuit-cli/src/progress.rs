//! Progress bars for long work: count, rate and ETA on standard error (hidden when it is not a
//! terminal).

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `total` items of `unit` (e.g. `games`).
pub fn bar(total: u64, what: &str, unit: &str) -> ProgressBar {
    let bar = ProgressBar::new(total);
    let template = format!("{what} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{per_sec}}, ETA {{eta}}) {{msg}}");
    bar.set_style(ProgressStyle::with_template(&template).expect("valid template").progress_chars("=> "));
    bar
}
