//! The `protocell` command: parses the command line into a typed request of the library, runs it,
//! prints its report, and maps errors to exit codes: 0 ok, 2 bad input, 1 internal, 130
//! interrupted.

mod args;
mod progress;
mod show;

use std::process::ExitCode;

use args::{Cli, Request};
use clap::Parser;
use protocell::study::{merge, request};
use protocell::Error;

fn main() -> ExitCode {
    fix_mmap_threshold();
    show_whole_tables();
    quiet_on_closed_pipe();
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    match execute(Cli::parse().command.request(command)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let ours =
                |f: fn(&Error) -> bool| e.chain().any(|c| c.downcast_ref::<Error>().is_some_and(f));
            if ours(|e| matches!(e, Error::Interrupted)) {
                return ExitCode::from(130); // the run said where to resume
            }
            eprintln!("error: {e:#}");
            ExitCode::from(if ours(Error::is_input) { 2 } else { 1 })
        }
    }
}

fn execute(request: Request) -> anyhow::Result<()> {
    let env = |k: &str| std::env::var(k).ok();
    match request {
        Request::Run { request, quiet } => {
            let prepared = request.prepare(env)?;
            let summary = progress::run(&prepared, quiet).inspect_err(|e| {
                if e.chain().any(|c| matches!(c.downcast_ref::<Error>(), Some(Error::Interrupted))) {
                    let dir = prepared.out_dir.display();
                    eprintln!("interrupted: the finished cells are written; `protocell run --resume {dir}` finishes the run");
                }
            })?;
            if !quiet {
                show::run_summary(&prepared.scenario.meta.name, &summary)?;
            }
        }
        Request::Sweep(r) => show::sweep(&r.execute(env)?),
        Request::Stats { request, json } => show::stats(&request.execute()?, json)?,
        Request::Report(r) => println!("{}", r.execute()?.display()),
        Request::Render(r) => {
            let cell = r.cell;
            let (frames, out) = r.execute()?;
            println!("{frames} frames of cell {cell} in {}", out.display());
        }
        Request::Check(path) => show::check(&request::check(&path)?),
        Request::Dispersion { scenario, json } => {
            let d = request::dispersion(&scenario)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&d)?);
            } else {
                show::dispersion(&d);
            }
        }
        Request::Merge { dir, command } => {
            let m = merge::merge(&dir, command)?;
            println!("{}: {} shares merged, {} cells", dir.display(), m.tasks, m.cells);
        }
        Request::Reproduce(r) => {
            let dir = r.dir.clone();
            let report = r.execute()?;
            show::reproduction(&dir, &report);
            if !report.identical() {
                return Err(anyhow::anyhow!("{}: the re-run differs", dir.display()));
            }
        }
        Request::Bench { request, json } => show::bench(&request.execute()?, json)?,
    }
    Ok(())
}

/// glibc's malloc raises its mmap threshold to the size of every large block freed (up to 32 MB),
/// after which the output writer's large short-lived buffers stay resident once freed. A fixed
/// threshold (the default's starting value) keeps them mapped only while they are used
/// (docs/appendix/performance-history.md, *Memory*).
fn fix_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a tuning parameter of the allocator, before any thread starts.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

/// Tables printed with polars' display (`protocell stats` on a sweep) show every row and column,
/// where polars elides the middle ones of a larger table, unless the user set the limits.
fn show_whole_tables() {
    for limit in ["POLARS_FMT_MAX_COLS", "POLARS_FMT_MAX_ROWS"] {
        if std::env::var_os(limit).is_none() {
            // Set before any thread starts, so no other thread reads the environment meanwhile.
            std::env::set_var(limit, "-1");
        }
    }
}

/// A closed pipe ends the program quietly, as it does other Unix tools (`protocell check … |
/// head`): SIGPIPE's default action, which Rust's runtime otherwise replaces by an error that
/// panics.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal, before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
