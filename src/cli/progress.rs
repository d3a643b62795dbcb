//! Progress bars on stderr for the long runs (`simulate`, `golden`, `plot --simulate`).
//!
//! Drawn only when stderr is a terminal: [`ProgressDrawTarget::stderr`] hides itself
//! when stderr is a pipe or a file (and for `TERM=dumb`), so scripts, tests and CI see no
//! progress output. The bar is cleared when it finishes.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar of `len` units of `unit` (e.g. `"steps"`), with `message` before it.
pub fn bar(len: u64, unit: &str, message: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template =
        format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}}, ETA {{eta}})");
    // The template is fixed above (only `unit`, the caller's constant, varies); indicatif
    // rejects only malformed templates.
    let style = ProgressStyle::with_template(&template)
        .expect("a well-formed progress template")
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(message.to_string());
    bar
}
