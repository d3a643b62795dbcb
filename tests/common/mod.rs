//! Shared by the integration tests that run the binary.

use std::process::Command;

/// Runs `asep-oracle` with `args`: (exit code, stdout, stderr).
pub fn oracle(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_asep-oracle"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}
