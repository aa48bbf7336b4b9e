//! A run with its progress shown on stderr and Ctrl-C handled: the first interrupt asks the run
//! to finish its journal and outputs, a second ends the program at once.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context;
use protocell::population::Progress;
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
            scope.spawn(|| show(&prepared.progress, &done, prepared.scenario.meta.t_end_s));
        }
        let r = prepared.execute();
        done.store(true, Ordering::Relaxed);
        r
    });
    result.with_context(|| format!("scenario `{}`", prepared.scenario.meta.name))
}

/// A progress bar on a terminal (cells, divisions, model time, ETA); plain lines every 10 s
/// otherwise.
fn show(p: &Progress, done: &AtomicBool, t_end: f64) {
    let load = |a: &std::sync::atomic::AtomicU64| a.load(Ordering::Relaxed);
    let status = || {
        let (started, finished) = (load(&p.started), load(&p.finished));
        format!(
            "{} cells running, {} finished, {} divisions",
            started - finished,
            finished,
            load(&p.divisions)
        )
    };
    let total_ms = (t_end * 1e3) as u64;
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total_ms);
        let style = indicatif::ProgressStyle::with_template(
            "{bar:40} {percent:>3}% of model time  {msg}  ETA {eta}",
        )
        .expect("a valid template");
        bar.set_style(style);
        while !done.load(Ordering::Relaxed) {
            bar.set_position(load(&p.frontier_ms).min(total_ms));
            bar.set_message(status());
            std::thread::sleep(Duration::from_millis(200));
        }
        bar.finish_and_clear();
    } else {
        let mut last = std::time::Instant::now();
        while !done.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(100));
            if last.elapsed() >= Duration::from_secs(10) {
                eprintln!(
                    "t = {:.0} / {t_end:.0} s: {}",
                    load(&p.frontier_ms) as f64 / 1e3,
                    status()
                );
                last = std::time::Instant::now();
            }
        }
    }
}
