//! The command line as a user meets it: help with an example for every command, and a closed
//! pipe that ends the program quietly.

use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

#[test]
fn every_command_has_help_with_an_example() {
    for command in
        ["run", "check", "dispersion", "stats", "render", "sweep", "merge", "reproduce", "bench"]
    {
        let out = Command::new(BIN).args(["help", command]).output().unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(out.status.success(), "{command}");
        assert!(
            text.contains("Example") && text.contains(&format!("protocell {command}")),
            "{command}: {text}"
        );
    }
}

/// `protocell check FILE | head -0`: the reader closes the pipe before the program writes; the
/// program ends by SIGPIPE's default action (status 141 in a shell), without a panic or a message.
#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/default.toml");
    let mut child = Command::new(BIN)
        .args(["check", scenario])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.is_empty(), "nothing on stderr, got: {stderr}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        const SIGPIPE: i32 = 13;
        assert!(out.status.success() || out.status.signal() == Some(SIGPIPE), "{:?}", out.status);
    }
}
