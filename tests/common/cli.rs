//! Running the program as a user runs it, for the command-line tests: the binary with
//! arguments (an environment and standard input where a test needs them), its output as text,
//! and a temporary folder of the test binary's own.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// Runs `talking-head` with `args`; standard input is closed.
pub fn talking_head(args: &[&str]) -> Output {
    talking_head_with(args, &[], None)
}

/// Runs `talking-head` with `args`, the variables `env` set, and `stdin` (when given) as its
/// standard input.
pub fn talking_head_with(args: &[&str], env: &[(&str, &str)], stdin: Option<&str>) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_talking-head"));
    command.args(args);
    for (k, v) in env {
        command.env(k, v);
    }
    let Some(text) = stdin else {
        return command.output().expect("the binary runs");
    };
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(text.as_bytes())
        .expect("writes");
    child.wait_with_output().expect("finishes")
}

/// What it wrote to standard output.
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// What it wrote to standard error.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `name` in a temporary folder of this test binary's own (made on first use).
pub fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "th-{}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}
