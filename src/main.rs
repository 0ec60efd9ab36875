//! The `talking-head` program: the desktop app and its command-line tools.

// No function over the length `clippy.toml` sets (`too-many-lines-threshold`).
#![warn(clippy::too_many_lines)]

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
