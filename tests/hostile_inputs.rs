//! The hostile-input corpus (`tests/data/hostile/cases.toml`): every input that once crashed,
//! hung, exhausted memory or wrote a non-finite number, run through the program with the
//! outcome it must get now. The rules every case obeys are written at the top of the corpus.

use serde::Deserialize;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_talking-head");
/// The longest line a message may have on standard error.
const MAX_LINE: usize = 300;

#[derive(Debug, Deserialize)]
struct Corpus {
    case: Vec<Case>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    args: Vec<String>,
    #[serde(default)]
    stdin: Option<String>,
    #[serde(default)]
    stdin_file: Option<String>,
    #[serde(default)]
    stdin_parts: Option<Vec<(String, usize)>>,
    outcome: String,
    #[serde(default)]
    stderr: Option<String>,
    #[serde(default)]
    stdout: Option<String>,
    #[serde(default)]
    no_file: Option<String>,
    #[serde(default)]
    head_bytes: Option<usize>,
    #[serde(default)]
    timeout_s: Option<u64>,
}

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hostile")
}

/// `{data}`, `{tmp}` and `{repeat:TEXT:COUNT}` filled in.
fn expand(arg: &str, tmp: &Path) -> String {
    let mut s = arg
        .replace("{data}", &data().display().to_string())
        .replace("{tmp}", &tmp.display().to_string());
    while let Some(start) = s.find("{repeat:") {
        let end = s[start..]
            .find('}')
            .map(|e| start + e)
            .expect("closed {repeat}");
        let inner = &s[start + "{repeat:".len()..end];
        let (text, count) = inner.rsplit_once(':').expect("{repeat:TEXT:COUNT}");
        let n: usize = count.parse().expect("a count");
        s = format!("{}{}{}", &s[..start], text.repeat(n), &s[end + 1..]);
    }
    s
}

enum Input {
    None,
    Bytes(Vec<u8>),
    File(PathBuf),
}

fn input_of(case: &Case) -> Input {
    if let Some(t) = &case.stdin {
        return Input::Bytes(t.clone().into_bytes());
    }
    if let Some(parts) = &case.stdin_parts {
        let mut v = Vec::new();
        for (text, n) in parts {
            v.extend(text.repeat(*n).into_bytes());
        }
        return Input::Bytes(v);
    }
    if let Some(f) = &case.stdin_file {
        let p = if f.starts_with('/') {
            PathBuf::from(f)
        } else {
            data().join(f)
        };
        return Input::File(p);
    }
    Input::None
}

struct Run {
    status: Option<i32>,
    stdout: Vec<u8>,
    stderr: String,
    timed_out: bool,
}

fn run(case: &Case, tmp: &Path) -> Run {
    let args: Vec<String> = case.args.iter().map(|a| expand(a, tmp)).collect();
    let input = input_of(case);
    let mut cmd = Command::new(BIN);
    cmd.args(&args)
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    match &input {
        Input::None => cmd.stdin(Stdio::null()),
        Input::Bytes(_) => cmd.stdin(Stdio::piped()),
        Input::File(p) => cmd.stdin(std::fs::File::open(p).expect("the input file")),
    };
    let mut child = cmd.spawn().expect("the program starts");
    if let Input::Bytes(bytes) = input {
        let mut pipe = child.stdin.take().expect("stdin");
        // The program may stop reading early (a refused input): a failed write is fine.
        std::thread::spawn(move || {
            let _ = pipe.write_all(&bytes);
        });
    }
    let mut out = child.stdout.take().expect("stdout");
    let head = case.head_bytes;
    let stdout_reader = std::thread::spawn(move || {
        let mut buf = Vec::new();
        match head {
            // Read a little, then close the pipe, as `| head -c N` does.
            Some(n) => {
                let mut part = vec![0u8; n];
                let _ = out.read_exact(&mut part);
                buf = part;
            }
            None => {
                let _ = out.read_to_end(&mut buf);
            }
        }
        buf
    });
    let mut err = child.stderr.take().expect("stderr");
    let stderr_reader = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = err.read_to_end(&mut buf);
        String::from_utf8_lossy(&buf).into_owned()
    });
    let limit = Duration::from_secs(case.timeout_s.unwrap_or(60));
    let started = Instant::now();
    let (status, timed_out) = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break (s.code(), false);
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break (None, true);
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Run {
        status,
        stdout: stdout_reader.join().expect("stdout thread"),
        stderr: stderr_reader.join().expect("stderr thread"),
        timed_out,
    }
}

/// What is wrong with a case's run, if anything.
fn check(case: &Case, r: &Run, tmp: &Path) -> Vec<String> {
    let mut bad = Vec::new();
    if r.timed_out {
        bad.push("did not finish in time (a hang)".to_string());
        return bad;
    }
    for needle in [
        "panicked",
        "stack overflow",
        "RUST_BACKTRACE",
        "fatal runtime error",
    ] {
        if r.stderr.contains(needle) {
            bad.push(format!("standard error shows a crash ({needle})"));
        }
    }
    if let Some(line) = r.stderr.lines().find(|l| l.len() > MAX_LINE) {
        bad.push(format!(
            "a line of {} bytes on standard error: {}…",
            line.len(),
            line.chars().take(120).collect::<String>()
        ));
    }
    let stdout = String::from_utf8_lossy(&r.stdout);
    for word in ["NaN", "=\"inf\"", "=\"-inf\"", ",inf)", "(inf,", ",-inf)"] {
        if stdout.contains(word) {
            bad.push(format!(
                "standard output holds a non-finite number ({word})"
            ));
        }
    }
    let want = match case.outcome.as_str() {
        "ok" => Some(0),
        "error" => Some(1),
        "pipe" => Some(141),
        other => {
            bad.push(format!("unknown outcome `{other}`"));
            None
        }
    };
    // A short output may fit in the pipe before the reader closes it: a normal end then.
    let pipe_ok = case.outcome == "pipe" && r.status == Some(0);
    if r.status != want && !pipe_ok {
        bad.push(format!("exit status {:?}, wanted {want:?}", r.status));
    }
    if case.outcome == "error" && !r.stderr.lines().any(|l| l.starts_with("error: ")) {
        bad.push("no `error:` line".into());
    }
    if case.outcome == "pipe" && r.stderr.lines().any(|l| l.starts_with("error")) {
        bad.push("a closed pipe is reported as an error".into());
    }
    if let Some(s) = &case.stderr {
        if !r.stderr.contains(s.as_str()) {
            bad.push(format!("standard error does not say `{s}`"));
        }
    }
    if let Some(s) = &case.stdout {
        if !stdout.contains(s.as_str()) {
            bad.push(format!("standard output does not hold `{s}`"));
        }
    }
    if let Some(f) = &case.no_file {
        let p = PathBuf::from(expand(f, tmp));
        if p.exists() {
            bad.push(format!("{} was left behind", p.display()));
        }
    }
    // No partial files of any name either.
    if let Ok(entries) = std::fs::read_dir(tmp) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.contains(".partial") {
                bad.push(format!("a partial file {name} was left behind"));
            }
        }
    }
    if !bad.is_empty() {
        bad.push(format!(
            "standard error was: {}",
            r.stderr.chars().take(600).collect::<String>()
        ));
    }
    bad
}

#[test]
fn every_hostile_input_gets_its_outcome() {
    let text = std::fs::read_to_string(data().join("cases.toml")).expect("the corpus");
    let corpus: Corpus = toml::from_str(&text).expect("the corpus parses");
    assert!(corpus.case.len() >= 40, "{} cases", corpus.case.len());
    let root = std::env::temp_dir().join(format!("talking-head-hostile-{}", std::process::id()));
    let mut failures = Vec::new();
    for case in &corpus.case {
        let tmp = root.join(&case.name);
        std::fs::create_dir_all(&tmp).expect("a temporary folder");
        let started = Instant::now();
        let r = run(case, &tmp);
        let problems = check(case, &r, &tmp);
        eprintln!(
            "{:<55} {:>6.2} s  {}",
            case.name,
            started.elapsed().as_secs_f64(),
            if problems.is_empty() { "ok" } else { "FAILED" }
        );
        if !problems.is_empty() {
            failures.push(format!("{}:\n  {}", case.name, problems.join("\n  ")));
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        corpus.case.len(),
        failures.join("\n")
    );
}
