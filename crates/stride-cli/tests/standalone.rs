//! The repository stands alone: no text file cites the internal brief the project was written
//! from. Its statements live in `README.md` and `docs/`; a reference to the brief by name
//! (the upper-case word built in `marker`) fails this test.

#![allow(clippy::unwrap_used)]

use std::fs;
use std::path::{Path, PathBuf};

/// The forbidden word, built so that this file does not contain it.
fn marker() -> String {
    concat!("SP", "EC").to_owned()
}

/// Directories not walked, relative to the repository root.
const SKIPPED: [&str; 4] = ["target", ".git", "fuzz/target", "fuzz/corpus"];

/// File endings that are checked.
const CHECKED: [&str; 5] = ["rs", "md", "toml", "json", "sh"];

fn walk(root: &Path, dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let relative = path.strip_prefix(root).unwrap();
        if path.is_dir() {
            if !SKIPPED.iter().any(|s| relative == Path::new(s)) {
                walk(root, &path, found);
            }
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| CHECKED.contains(&e))
        {
            found.push(path);
        }
    }
}

#[test]
fn no_text_file_cites_the_internal_brief() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let root = root.canonicalize().unwrap();
    let mut files = Vec::new();
    walk(&root, &root, &mut files);
    assert!(
        files.iter().any(|f| f.ends_with("README.md")),
        "the walk did not reach the repository root {}",
        root.display()
    );
    let marker = marker();
    let mut offending = Vec::new();
    for file in &files {
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        for (number, line) in text.lines().enumerate() {
            if line.contains(&marker) {
                offending.push(format!(
                    "{}:{}: {}",
                    file.display(),
                    number + 1,
                    line.trim()
                ));
            }
        }
    }
    assert!(
        offending.is_empty(),
        "references to the internal brief (state the fact or link to README.md or docs/):\n{}",
        offending.join("\n")
    );
}
