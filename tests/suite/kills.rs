//! Kills at seeded random moments: SIGKILL and SIGINT anywhere in a run, during its final write of
//! the outputs, and during a resume, each followed by `--resume`: every output present reads, the
//! resume removes the temporary files the kill left, and the outputs are the uninterrupted run's.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use protocell::population::splitmix::unit_hash;

use crate::crash_resume::{
    reference, same_results, scenario_file, start, status, units, wait_for_units,
};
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
pub(crate) fn finish(dir: &Path, scenario: &Path) {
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
    let (mut killed, mut final_write, mut in_resume) = (0, 0, 0);
    for k in 0..18u64 {
        let out = tmp.path().join(format!("kill{k}"));
        // SIGINT every third run (k = 2, 5, ...); the final write is aimed at with SIGKILL
        // (k = 3, 9, 15) and SIGINT (k = 5, 11, 17).
        let sig = if k % 3 == 2 { libc::SIGINT } else { libc::SIGKILL };
        let at_final_write = k % 6 == 3 || k % 6 == 5;
        let mut child = start(&scenario, &out);
        if at_final_write {
            // Once every cell is in the journal, the run writes its outputs a last time.
            wait_for_units(&mut child, &out, total);
            std::thread::sleep(Duration::from_millis((20.0 * draw(k)) as u64));
        } else {
            // After a random number of finished cells, and a random part of the next one.
            wait_for_units(&mut child, &out, (draw(k) * (total - 2) as f64) as usize);
            std::thread::sleep(took.mul_f64(0.05 * draw(k + 500)));
        }
        let running = signal(&mut child, sig);
        if at_final_write {
            final_write += usize::from(running);
        } else {
            killed += usize::from(running);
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
        "18 runs of {:.1} s: {killed} signalled during the simulation, {final_write} of 6 during \
         the final write (the others had ended), {in_resume} resumes killed; every one resumed \
         to the uninterrupted outputs",
        took.as_secs_f64()
    );
    assert!(killed >= 10, "signals aimed before the last cell land while it runs: {killed} of 12");
}
