//! A progress bar on stderr (indicatif), hidden when stderr is not a terminal.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::episode::EpisodeRecord;
use crate::run::Progress;

/// An episode progress bar with a running SR.
#[derive(Debug)]
pub struct Bar {
    bar: ProgressBar,
    sum: std::sync::Mutex<(f64, u64)>,
}

/// A bar of `len` `unit`s on stderr; `hidden` forces it off (it is also off when stderr is not a
/// terminal).
pub fn counter(len: u64, unit: &str, hidden: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if hidden || !std::io::stderr().is_terminal() {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        },
    );
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} [{{elapsed_precise}}] {{bar:32}} {{pos}}/{{len}} {unit}  {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

impl Bar {
    /// A bar; `hidden` forces it off (it is also off when stderr is not a terminal).
    pub fn new(hidden: bool) -> Bar {
        Bar {
            bar: counter(0, "episodes", hidden),
            sum: std::sync::Mutex::new((0.0, 0)),
        }
    }
}

impl Progress for Bar {
    fn start(&self, total: usize, done: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
        if done > 0 {
            self.bar
                .set_message(format!("resumed: {done} already in the journal"));
        }
    }

    fn episode(&self, r: &EpisodeRecord) {
        if let Ok(mut s) = self.sr_lock() {
            s.0 += r.sr();
            s.1 += 1;
            self.bar
                .set_message(format!("SR {:.1}%", 100.0 * s.0 / s.1 as f64));
        }
        self.bar.inc(1);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Bar {
    fn sr_lock(&self) -> Result<std::sync::MutexGuard<'_, (f64, u64)>, ()> {
        self.sum.lock().map_err(|_| ())
    }
}
