//! Progress bars (indicatif) for long solves: on stderr, only when stderr is a terminal and
//! `--quiet` is not given, so pipes and CI logs stay clean.

use super::Context;
use crate::error::Result;
use crate::predict::{predict, Inputs, Prediction};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// A bar of `len` steps, or None when output is quiet or not a terminal.
pub(crate) fn bar(len: u64, what: &str, ctx: &Context) -> Option<ProgressBar> {
    if ctx.quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b.set_prefix(what.to_string());
    Some(b)
}

/// Run a prediction with a spinner that shows the Newton iterations and the gradient.
/// The bar appears only after a second, so quick solves print nothing.
pub(crate) fn solve_with_bar(inputs: &Inputs, ctx: &Context) -> Result<Prediction> {
    if ctx.quiet || !std::io::stderr().is_terminal() {
        return predict(inputs, None);
    }
    let b = ProgressBar::new_spinner();
    b.set_style(
        ProgressStyle::with_template("{spinner} {prefix}: {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    b.set_prefix(format!("solving {}", inputs.name));
    b.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    let start = std::time::Instant::now();
    let shown = std::sync::atomic::AtomicBool::new(false);
    let cb = |p: crate::shell::Progress| {
        if start.elapsed().as_secs_f64() > 1.0
            && !shown.swap(true, std::sync::atomic::Ordering::SeqCst)
        {
            b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        b.set_message(format!(
            "iteration {}, U = {:.6e}, |g|/|g0| = {:.1e}",
            p.iteration, p.energy, p.gradient_norm
        ));
        b.tick();
    };
    let r = predict(inputs, Some(&cb));
    b.finish_and_clear();
    r
}
