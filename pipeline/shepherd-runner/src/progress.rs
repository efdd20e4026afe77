//! Progress of a run: on a terminal, an indicatif overall bar (episodes, ETA) and one line
//! per running cell with its episodes/s; otherwise plain lines, one per cell event.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Where progress goes.
pub struct Reporter {
    bars: Option<(MultiProgress, ProgressBar)>,
}

impl Reporter {
    /// Bars when stdout is a terminal, plain lines otherwise; `total` episodes expected.
    pub fn new(total: u64) -> Self {
        if !std::io::stdout().is_terminal() {
            return Reporter { bars: None };
        }
        let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stdout());
        let overall = multi.add(ProgressBar::new(total));
        overall.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{wide_bar}] {pos}/{len} episodes, ETA {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        overall.enable_steady_tick(Duration::from_millis(250));
        Reporter {
            bars: Some((multi, overall)),
        }
    }

    /// A line above the bars (or on stdout).
    pub fn note(&self, line: &str) {
        match &self.bars {
            Some((multi, _)) => multi.println(line).unwrap_or(()),
            None => println!("{line}"),
        }
    }

    /// A cell that needs no work: its episodes leave the overall total.
    pub fn skipped(&self, episodes: u64) {
        if let Some((_, overall)) = &self.bars {
            let len = overall.length().unwrap_or(0);
            overall.set_length(len.saturating_sub(episodes));
        }
    }

    /// A cell starts.
    pub fn start_cell(&self, id: &str, episodes: u64) -> CellProgress {
        let bar = self.bars.as_ref().map(|(multi, overall)| {
            let bar = multi.add(ProgressBar::new(episodes));
            bar.set_style(
                ProgressStyle::with_template("  {prefix:40} {pos:>7}/{len:<7} {msg}")
                    .expect("valid template"),
            );
            bar.set_prefix(id.to_string());
            (bar, overall.clone())
        });
        CellProgress {
            bar,
            done: AtomicU64::new(0),
            started: Instant::now(),
        }
    }

    /// A cell ended; `what` is printed with its id.
    pub fn finish_cell(&self, progress: &CellProgress, line: &str) {
        if let Some((bar, _)) = &progress.bar {
            bar.finish_and_clear();
        }
        self.note(line);
    }

    /// The run ended.
    pub fn finish(&self) {
        if let Some((_, overall)) = &self.bars {
            overall.finish_and_clear();
        }
    }
}

/// The progress of one running cell.
pub struct CellProgress {
    bar: Option<(ProgressBar, ProgressBar)>,
    done: AtomicU64,
    started: Instant,
}

impl CellProgress {
    /// A counter that shows nothing (for cells run outside a [`Reporter`]).
    pub fn hidden() -> Self {
        CellProgress {
            bar: None,
            done: AtomicU64::new(0),
            started: Instant::now(),
        }
    }

    /// `episodes` more done.
    pub fn advance(&self, episodes: u64) {
        self.done.fetch_add(episodes, Ordering::Relaxed);
        if let Some((bar, overall)) = &self.bar {
            bar.inc(episodes);
            overall.inc(episodes);
            let seconds = self.started.elapsed().as_secs_f64();
            if seconds > 0.0 {
                let rate = self.done.load(Ordering::Relaxed) as f64 / seconds;
                bar.set_message(format!("{rate:.1} episodes/s"));
            }
        }
    }

    /// Episodes done so far.
    pub fn episodes(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Time since the cell started.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
}

/// A bar over the cells a long check reads (`verify`, `status`), on stderr when it is a
/// terminal and the check has at least 1,000 cells; hidden otherwise, so output stays as it
/// was for scripts and small experiments.
pub fn checking(what: &str, cells: usize) -> ProgressBar {
    if cells < 1_000 || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(cells as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} {msg} [{wide_bar}] {pos}/{len} cells, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}
