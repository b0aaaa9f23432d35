//! `cargo xtask doc-commands`: every shell command of the README and the crate READMEs,
//! extracted from their `sh` blocks and run as written from the repository's root, each
//! with the small budget of [`BUDGETS`] where the documented one takes long. Fails when any
//! command fails, naming it.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;

/// `cargo xtask doc-commands`.
#[derive(Args, Debug)]
#[command(
    after_help = "Budgets: the robustness suite runs 20 cases instead of 10000, the fuzzer \
                  10 s instead of 300 s, the benchmarks criterion's shortest sampling \
                  (--warm-up-time 0.01 --measurement-time 0.02, 10 samples). Commands run in the order \
                  of the documents, each with `bash -c` from the repository's root."
)]
pub struct DocCommandsTask {
    /// List the commands (with their budgets) without running them.
    #[arg(long)]
    pub list: bool,
    /// Skip the command that reads exactly this (may be repeated), e.g. one CI has just
    /// run itself.
    #[arg(long, value_name = "COMMAND")]
    pub skip: Vec<String>,
}

/// The documents whose commands are run: the README, then each crate's.
fn documents(root: &Path) -> Result<Vec<PathBuf>> {
    let mut docs = vec![root.join("README.md")];
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .context("cannot list crates/")?
        .filter_map(|e| e.ok().map(|e| e.path().join("README.md")))
        .filter(|p| p.is_file())
        .collect();
    crates.sort();
    docs.extend(crates);
    Ok(docs)
}

/// A command of a document: where it is and what it says.
#[derive(Debug, Clone, PartialEq)]
pub struct DocCommand {
    /// The document and line, `README.md:12`.
    pub at: String,
    /// The command as documented (comment and continuation lines joined).
    pub text: String,
}

/// The commands of the `sh` blocks of `markdown`: one per line, `\` continuations joined,
/// trailing `# comments` and blank lines dropped.
pub fn commands(markdown: &str, name: &str) -> Vec<DocCommand> {
    let mut out = Vec::new();
    let mut in_block = false;
    let mut pending: Option<DocCommand> = None;
    for (i, line) in markdown.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        match (in_block, fence) {
            (false, Some(info)) => in_block = matches!(info.trim(), "sh" | "bash" | "shell"),
            (true, Some(_)) => in_block = false,
            (true, None) => {
                let code = strip_comment(line);
                let (code, continues) = match code.strip_suffix('\\') {
                    Some(c) => (c.trim_end(), true),
                    None => (code, false),
                };
                let cmd = pending.get_or_insert_with(|| DocCommand {
                    at: format!("{name}:{}", i + 1),
                    text: String::new(),
                });
                if !code.is_empty() {
                    if !cmd.text.is_empty() {
                        cmd.text.push(' ');
                    }
                    cmd.text.push_str(code.trim());
                }
                if !continues {
                    if let Some(done) = pending.take().filter(|c| !c.text.is_empty()) {
                        out.push(done);
                    }
                }
            }
            (false, None) => {}
        }
    }
    out
}

/// `line` without a trailing `# comment` (a `#` at the start or after a space, outside
/// quotes), trimmed at the end.
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    let mut prev = ' ';
    for (i, ch) in line.char_indices() {
        match (quote, ch) {
            (None, '\'' | '"') => quote = Some(ch),
            (Some(q), c) if c == q => quote = None,
            (None, '#') if prev.is_whitespace() => return line[..i].trim_end(),
            _ => {}
        }
        prev = ch;
    }
    line.trim_end()
}

/// The small budgets of the commands that take long as documented: each documented text
/// and what runs instead.
pub const BUDGETS: [(&str, &str); 3] = [
    (
        "STRIDE_ROBUSTNESS_CASES=10000",
        "STRIDE_ROBUSTNESS_CASES=20",
    ),
    ("-max_total_time=300", "-max_total_time=10"),
    (
        "cargo xtask bench",
        "cargo xtask bench --warm-up-time 0.01 --measurement-time 0.02 --toppra-rounds 2 -- --sample-size 10",
    ),
];

/// `text` with its budget applied.
pub fn budgeted(text: &str) -> String {
    BUDGETS
        .iter()
        .fold(text.to_string(), |t, (from, to)| t.replace(from, to))
}

/// Run every documented command; fail with the list of those that failed.
pub fn run(task: &DocCommandsTask, root: &Path) -> Result<()> {
    let mut all = Vec::new();
    for doc in documents(root)? {
        let text = std::fs::read_to_string(&doc)
            .with_context(|| format!("cannot read {}", doc.display()))?;
        let name = doc.strip_prefix(root).unwrap_or(&doc).display().to_string();
        all.extend(commands(&text, &name));
    }
    let chosen: Vec<&DocCommand> = all
        .iter()
        .filter(|c| !task.skip.contains(&c.text))
        .collect();
    let mut failed = Vec::new();
    for (k, cmd) in chosen.iter().enumerate() {
        let line = budgeted(&cmd.text);
        eprintln!("[{}/{}] {}: {line}", k + 1, chosen.len(), cmd.at);
        if task.list {
            continue;
        }
        let started = Instant::now();
        let status = Command::new("bash")
            .arg("-c")
            .arg(&line)
            .current_dir(root)
            .status()
            .with_context(|| format!("cannot start bash for {line}"))?;
        let secs = started.elapsed().as_secs_f64();
        if status.success() {
            eprintln!("    ok in {secs:.1} s");
        } else {
            eprintln!("    FAILED ({status}) in {secs:.1} s");
            failed.push(format!("{}: {line}", cmd.at));
        }
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} documented commands failed:\n  {}",
            failed.len(),
            chosen.len(),
            failed.join("\n  ")
        );
    }
    if !task.list {
        eprintln!("{} documented commands ran and passed", chosen.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_are_read_from_sh_blocks_only() {
        let md = "text\n```sh\ncargo a   # why\n\ncargo b \\\n  --x 1\n```\n```rust\nlet x = 1;\n```\n```toml\n[dependencies]\n```\n";
        let cmds = commands(md, "R.md");
        let texts: Vec<&str> = cmds.iter().map(|c| c.text.as_str()).collect();
        assert_eq!(texts, ["cargo a", "cargo b --x 1"]);
        assert_eq!(cmds[0].at, "R.md:3");
        assert_eq!(cmds[1].at, "R.md:5");
    }

    #[test]
    fn a_hash_inside_quotes_or_a_word_is_no_comment() {
        assert_eq!(strip_comment("echo '# x' a#b # c"), "echo '# x' a#b");
        assert_eq!(strip_comment("--bench '*'"), "--bench '*'");
    }

    #[test]
    fn budgets_replace_only_their_text() {
        assert_eq!(
            budgeted("STRIDE_ROBUSTNESS_CASES=10000 cargo test"),
            "STRIDE_ROBUSTNESS_CASES=20 cargo test"
        );
        assert_eq!(budgeted("cargo xtask sweep"), "cargo xtask sweep");
    }
}
