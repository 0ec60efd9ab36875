//! The library's layers are kept: every `crate::` path in a module of `src/` names a module
//! that `src/layers.toml` allows it to use, every module of `src/lib.rs` is in that table, and
//! the table in ARCHITECTURE.md says the same.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Table = BTreeMap<String, BTreeSet<String>>;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn layers() -> Table {
    #[derive(serde::Deserialize)]
    struct File {
        may_use: BTreeMap<String, Vec<String>>,
    }
    let text = std::fs::read_to_string(root().join("src/layers.toml")).expect("src/layers.toml");
    let f: File = toml::from_str(&text).expect("src/layers.toml parses");
    f.may_use
        .into_iter()
        .map(|(k, v)| (k, v.into_iter().collect()))
        .collect()
}

/// The modules `src/lib.rs` declares.
fn lib_modules() -> BTreeSet<String> {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).expect("src/lib.rs");
    lib.lines()
        .filter_map(|l| {
            let l = l.trim();
            let rest = l
                .strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("mod "))?;
            Some(rest.trim_end_matches(';').trim().to_string())
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a Rust file without comments and the contents of string and character
/// literals (doc comments name other modules in links, which is not a use).
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let mut depth = 0;
                while i < b.len() {
                    if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                        depth += 1;
                        i += 2;
                    } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            }
            b'r' if matches!(b.get(i + 1), Some(b'"') | Some(b'#'))
                && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) =>
            {
                // Raw string: r"…" or r#"…"#.
                let mut j = i + 1;
                let mut hashes = 0;
                while b.get(j) == Some(&b'#') {
                    hashes += 1;
                    j += 1;
                }
                if b.get(j) != Some(&b'"') {
                    out.push('r');
                    i += 1;
                    continue;
                }
                j += 1;
                loop {
                    if j >= b.len() {
                        break;
                    }
                    if b[j] == b'"' && (0..hashes).all(|h| b.get(j + 1 + h) == Some(&b'#')) {
                        j += 1 + hashes;
                        break;
                    }
                    j += 1;
                }
                out.push_str("\"\"");
                i = j;
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i += 1;
                out.push_str("\"\"");
            }
            b'\'' => {
                // A character literal ('a', '\n', '\u{..}') or a lifetime ('a).
                let close = if b.get(i + 1) == Some(&b'\\') {
                    b[i + 2..]
                        .iter()
                        .position(|&c| c == b'\'')
                        .map(|p| i + 2 + p)
                } else if b.get(i + 2) == Some(&b'\'') {
                    Some(i + 2)
                } else {
                    None
                };
                match close {
                    Some(c) => {
                        out.push_str("' '");
                        i = c + 1;
                    }
                    None => {
                        out.push('\'');
                        i += 1;
                    }
                }
            }
            c => {
                out.push(c as char);
                i += 1;
            }
        }
    }
    out
}

/// The top-level modules a piece of code names through `crate::` (also in grouped imports
/// such as `use crate::{a, b::c}`).
fn crate_paths(code: &str) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    for (pos, _) in code.match_indices("crate::") {
        let before = code[..pos].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue; // e.g. `$crate::`
        }
        let rest = code[pos + "crate::".len()..].trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            // Top-level names of the group: split at commas outside nested braces.
            let mut depth = 0;
            let mut start = 0;
            let bytes = group.as_bytes();
            let mut parts = Vec::new();
            for (k, &c) in bytes.iter().enumerate() {
                match c {
                    b'{' => depth += 1,
                    b'}' if depth == 0 => {
                        parts.push(&group[start..k]);
                        break;
                    }
                    b'}' => depth -= 1,
                    b',' if depth == 0 => {
                        parts.push(&group[start..k]);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            for p in parts {
                let name = ident(p.trim());
                if !name.is_empty() {
                    used.insert(name);
                }
            }
        } else {
            let name = ident(rest);
            if !name.is_empty() {
                used.insert(name);
            }
        }
    }
    used
}

#[test]
fn every_module_uses_only_the_layers_the_table_allows() {
    let table = layers();
    let modules = lib_modules();
    let listed: BTreeSet<String> = table.keys().cloned().collect();
    assert_eq!(
        modules, listed,
        "src/lib.rs declares these modules, src/layers.toml lists those"
    );
    let mut problems = Vec::new();
    for (module, allowed) in &table {
        for name in allowed {
            if !modules.contains(name) {
                problems.push(format!("{module} may use `{name}`, which is no module"));
            }
        }
        let mut files = Vec::new();
        let dir = root().join("src").join(module);
        rust_files(&dir, &mut files);
        let single = root().join("src").join(format!("{module}.rs"));
        if single.exists() {
            files.push(single);
        }
        assert!(!files.is_empty(), "no source files for module `{module}`");
        for f in files {
            let src = std::fs::read_to_string(&f).expect("source file");
            for used in crate_paths(&code_only(&src)) {
                if used != *module && !allowed.contains(&used) && modules.contains(&used) {
                    problems.push(format!(
                        "{} uses `crate::{used}`, which src/layers.toml does not allow `{module}`",
                        f.strip_prefix(root()).unwrap_or(&f).display()
                    ));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The "may use" column of ARCHITECTURE.md's module table: the modules in backticks.
fn architecture_table() -> Table {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let start = text
        .find("## Modules and what each may use")
        .expect("ARCHITECTURE.md has its module table");
    let mut table = Table::new();
    for line in text[start..].lines().skip(1) {
        let line = line.trim();
        if line.starts_with("## ") || line.starts_with("### ") {
            break;
        }
        if !line.starts_with("| `") {
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').collect();
        let (Some(first), Some(last)) = (cells.first(), cells.last()) else {
            continue;
        };
        let name = first.trim().trim_start_matches('`');
        let Some(end) = name.find('`') else { continue };
        if first.contains("(binary)") {
            continue;
        }
        let uses: BTreeSet<String> = last
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        table.insert(name[..end].to_string(), uses);
    }
    table
}

#[test]
fn architecture_md_lists_the_same_layers() {
    assert_eq!(
        architecture_table(),
        layers(),
        "ARCHITECTURE.md's module table and src/layers.toml disagree"
    );
}

#[test]
fn the_path_scanner_sees_grouped_imports_and_skips_comments_and_strings() {
    let code = code_only(
        "use crate::{a::X, b, c::{d, e}};\n// crate::f\n/// [`crate::g`]\nlet s = \"crate::h\";\nlet c = 'x'; fn f<'a>() { crate::i::j() }",
    );
    let got = crate_paths(&code);
    let want: BTreeSet<String> = ["a", "b", "c", "i"].iter().map(|s| s.to_string()).collect();
    assert_eq!(got, want);
}
