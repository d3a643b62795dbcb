//! Progress bars go to stderr only when it is a terminal: with stderr piped (as in
//! scripts, tests and CI) the long runs write no bar, no carriage return and no escape
//! sequence.
#![cfg(feature = "cli")]

use std::path::PathBuf;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_asep-oracle");

/// What the bar draws (src/cli/progress.rs: `{msg} [{bar:40}] {pos}/{len} ... ETA`) and
/// how a terminal redraws it (carriage return, ANSI escapes).
fn has_progress_output(stderr: &str) -> bool {
    stderr.contains('\r')
        || stderr.contains('\u{1b}')
        || stderr.contains("ETA")
        || stderr.contains("=>")
        || stderr.contains("steps (")
}

fn tmp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cli_progress")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary with stdout and stderr piped; returns stderr after checking success.
fn piped_stderr(args: &[&str]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{args:?}: {stderr}");
    stderr
}

/// The simulate run of the tests below: 3 replicas of 5000 steps, so the bar (updated
/// every 1024 steps) would be redrawn several times per replica if it were drawn.
const SIMULATE: [&str; 13] = [
    "simulate",
    "--model",
    "parallel",
    "--L",
    "200",
    "--N",
    "60",
    "--p",
    "0.9",
    "--steps",
    "5000",
    "--replicas",
    "3",
];

#[test]
fn piped_stderr_carries_no_progress_bar() {
    let stderr = piped_stderr(&SIMULATE);
    assert!(stderr.is_empty(), "simulate wrote to stderr: {stderr:?}");

    let golden = tmp_dir("golden");
    let stderr = piped_stderr(&["golden", "--out", golden.to_str().unwrap()]);
    assert!(!has_progress_output(&stderr), "golden: {stderr:?}");
    // only the closing line
    assert_eq!(stderr.lines().count(), 1, "{stderr:?}");

    let svg = tmp_dir("plot").join("fig2.svg");
    let stderr = piped_stderr(&[
        "plot",
        "--figure",
        "2",
        "--simulate",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(!has_progress_output(&stderr), "plot --simulate: {stderr:?}");
    assert_eq!(stderr.lines().count(), 1, "{stderr:?}");
}

/// The positive control: under a pseudo-terminal (util-linux `script`) the same run does
/// draw the bar, so the check above can fail. Skipped, saying so, where `script` is not
/// installed. TERM is set because the bar also hides itself on a dumb (or unset) TERM.
#[test]
fn a_terminal_gets_the_bar() {
    let command = format!("{BIN} {} > /dev/null", SIMULATE.join(" "));
    let out = match Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .env("TERM", "xterm")
        .stdin(Stdio::null())
        .output()
    {
        Ok(out) => out,
        Err(e) => {
            eprintln!("skipped: `script` (util-linux) is not available: {e}");
            return;
        }
    };
    assert!(out.status.success(), "{out:?}");
    // `script` copies the terminal's output (the bar on the pty's stderr) to its stdout
    let tty = String::from_utf8_lossy(&out.stdout);
    assert!(tty.contains("replica "), "{tty:?}");
    assert!(tty.contains("/15000 steps"), "{tty:?}");
}
