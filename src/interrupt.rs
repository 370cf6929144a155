//! Ctrl-C as a request to stop, not a kill. The CLI installs a handler that only raises a
//! flag; long loops (Newton iterations, sweep points, scene ribbons, bench cases) ask
//! [`check`] between units of work and unwind with [`Error::Interrupted`]. Nothing is then
//! written half: every output goes through [`crate::io::write_atomic`], and what finished
//! before the signal (cached predictions, sweep rows) stays for the rerun to reuse.

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

static REQUESTED: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();

/// Route SIGINT (and SIGTERM) to the flag. Safe to call more than once; a second Ctrl-C
/// while the first is being honoured is ignored, so the unwinding is never cut short.
pub fn install() {
    INSTALL.call_once(|| {
        // Without a handler the signal's default action still stops the process, and the
        // atomic writes still leave no half file, so a failure here only loses the message.
        let _ = ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst));
    });
}

/// Whether a stop has been asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Error::Interrupted)` once a stop has been asked for.
pub fn check() -> Result<()> {
    if requested() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}
