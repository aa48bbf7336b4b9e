//! Kills at seeded random moments: SIGKILL and SIGINT anywhere in a run, during its final write of
//! the outputs, and during a resume, each followed by `--resume`: every output present reads, the
//! resume removes the temporary files the kill left, and the outputs are the uninterrupted run's.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use protocell::population::splitmix::unit_hash;

use crate::crash_resume::{reference, same_results, scenario_file, start, status, units};
use crate::disk_full::{no_temporaries, outputs_read};

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

/// Sends `signal` to `child` and waits for it; whether it was still running.
fn signal(child: &mut Child, signal: libc::c_int) -> bool {
    let running = child.try_wait().unwrap().is_none();
    // SAFETY: signalling a child process we own, not yet reaped.
    unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    let end = child.wait().unwrap();
    if signal == libc::SIGINT && running {
        assert!(matches!(end.code(), Some(0 | 130)), "after SIGINT: {end:?}");
    }
    running
}

fn resumption(dir: &Path) -> Child {
    Command::new(BIN)
        .args(["run", "--resume", dir.to_str().unwrap(), "--quiet", "--threads", "1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Finishes the run in `dir`: resumed if it wrote a manifest, else started again (it was killed
/// before its first file).
fn finish(dir: &Path, scenario: &Path) {
    let end = if dir.join("manifest.json").exists() {
        resumption(dir).wait_with_output().unwrap()
    } else {
        Command::new(BIN)
            .args(["run", scenario.to_str().unwrap(), "--out", dir.to_str().unwrap()])
            .args(["--quiet", "--threads", "1", "--force"])
            .output()
            .unwrap()
    };
    assert!(end.status.success(), "{}", String::from_utf8_lossy(&end.stderr));
    assert_eq!(status(dir), "complete");
}

#[test]
fn kills_at_random_moments_resume_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = scenario_file(tmp.path());
    let clock = Instant::now();
    let whole = reference(tmp.path(), &scenario);
    let (took, total) = (clock.elapsed(), units(&whole));
    let draw = |k: u64| unit_hash(2026, k);
    let (mut killed, mut after_end, mut in_final_write, mut in_resume) = (0, 0, 0, 0);
    for k in 0..18u64 {
        let out = tmp.path().join(format!("kill{k}"));
        let sig = if k % 3 == 2 { libc::SIGINT } else { libc::SIGKILL };
        let mut child = start(&scenario, &out);
        if k % 6 == 5 {
            // Once every cell is in the journal: the final write of the outputs.
            while units(&out) < total && child.try_wait().unwrap().is_none() {
                std::thread::sleep(Duration::from_millis(1));
            }
            std::thread::sleep(took.mul_f64(0.2 * draw(k)));
            in_final_write += 1;
        } else {
            std::thread::sleep(took.mul_f64(1.1 * draw(k)));
        }
        if signal(&mut child, sig) {
            killed += 1;
        } else {
            after_end += 1;
        }
        if out.exists() {
            // A killed write leaves its temporary file; the outputs beside it are whole.
            outputs_read(&out);
        }
        if k % 4 == 3 && out.join("manifest.json").exists() {
            // Kill the resume too, at a random moment of it.
            let mut again = resumption(&out);
            std::thread::sleep(took.mul_f64(0.8 * draw(k + 1000)));
            if signal(&mut again, libc::SIGKILL) {
                in_resume += 1;
            }
            outputs_read(&out);
        }
        finish(&out, &scenario);
        no_temporaries(&out);
        same_results(&whole, &out);
    }
    println!(
        "18 runs of {:.1} s: {killed} killed while running ({in_final_write} aimed at the final \
         write), {after_end} ended before the signal, {in_resume} resumes killed; every one \
         resumed to the uninterrupted outputs",
        took.as_secs_f64()
    );
    assert!(killed >= 12, "most signals land while the run goes on: {killed} of 18");
}
