//! A run with its progress shown on stderr and Ctrl-C handled: the first interrupt asks the run
//! to finish its journal and outputs, a second ends the program at once.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use protocell::study::request::PreparedRun;
use protocell::study::run::RunSummary;

/// Runs `prepared`, showing its progress unless `quiet`.
pub fn run(prepared: &PreparedRun, quiet: bool) -> anyhow::Result<RunSummary> {
    let stop = prepared.progress.clone();
    ctrlc::set_handler(move || {
        if stop.stop.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: finishing the journal and the outputs (again to quit at once)");
    })
    .context("cannot install the interrupt handler")?;
    let done = AtomicBool::new(false);
    let result = std::thread::scope(|scope| {
        if !quiet {
            scope.spawn(|| show(prepared, &done));
        }
        let r = prepared.execute();
        done.store(true, Ordering::Relaxed);
        r
    });
    result.with_context(|| format!("scenario `{}`", prepared.scenario.meta.name))
}

/// A progress bar on a terminal (model time; cells, divisions and the time left); plain lines
/// every 10 s otherwise. Once a cell has divided and finished, the time left is a rough estimate:
/// the wall time per finished cell so far times the cells still expected
/// ([`PreparedRun::expected_lives`] at the share of finished cells that divided and their mean
/// cycle time); none for a resumed run.
fn show(prepared: &PreparedRun, done: &AtomicBool) {
    let (p, t_end) = (&prepared.progress, prepared.scenario.meta.t_end_s);
    let start = Instant::now();
    let load = |a: &std::sync::atomic::AtomicU64| a.load(Ordering::Relaxed);
    let status = || {
        let (started, finished, divisions) =
            (load(&p.started), load(&p.finished), load(&p.divisions));
        // The share that divided: divisions are counted before their parents finish.
        let divided = (divisions as f64 / finished.max(1) as f64).min(1.0);
        let cycle_s = load(&p.lived_ms) as f64 / 1e3 / divisions.max(1) as f64;
        let left = match prepared.expected_lives(divided, cycle_s) {
            Some(expected) if finished > 0 && divisions > 0 => {
                let per_cell = start.elapsed().as_secs_f64() / finished as f64;
                let secs = (per_cell * (expected - finished as f64).max(0.0)).round() as u64;
                format!(", about {} left", humantime::format_duration(Duration::from_secs(secs)))
            }
            _ => String::new(),
        };
        format!(
            "{} cells running, {finished} finished, {divisions} divisions{left}",
            started - finished
        )
    };
    let total_ms = (t_end * 1e3) as u64;
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total_ms);
        let style =
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% of model time  {msg}")
                .expect("a valid template");
        bar.set_style(style);
        while !done.load(Ordering::Relaxed) {
            bar.set_position(load(&p.frontier_ms).min(total_ms));
            bar.set_message(status());
            std::thread::sleep(Duration::from_millis(200));
        }
        bar.finish_and_clear();
    } else {
        let mut last = Instant::now();
        while !done.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(100));
            if last.elapsed() >= Duration::from_secs(10) {
                eprintln!(
                    "t = {:.0} / {t_end:.0} s: {}",
                    load(&p.frontier_ms) as f64 / 1e3,
                    status()
                );
                last = Instant::now();
            }
        }
    }
}
