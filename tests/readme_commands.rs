//! README.md says what the commands are and which flags they take; `--help`
//! is what the binary takes. They must agree: every command README names
//! exists, and every flag README uses with a command is one that command
//! has. Command lines are read from README's table and its code blocks.

use std::collections::BTreeSet;
use std::process::Command;

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap()
}

/// The command lines of README: table cells and code lines that start with
/// `timplan ` (after `cargo run --release --`, too), continuations joined.
fn command_lines(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut joined = String::new();
    for raw in text.lines() {
        let line = raw.trim();
        let line = line
            .strip_prefix("| `")
            .and_then(|l| l.split('`').next())
            .unwrap_or(line);
        let line = line
            .strip_prefix("cargo run --release -- ")
            .map(|l| format!("timplan {l}"))
            .unwrap_or_else(|| line.to_string());
        if joined.is_empty() && !line.starts_with("timplan ") {
            continue;
        }
        let (body, more) = match line.strip_suffix('\\') {
            Some(b) => (b.to_string(), true),
            None => (line.clone(), false),
        };
        joined += " ";
        joined += body.split('#').next().unwrap_or("");
        if !more {
            lines.push(joined.trim().to_string());
            joined.clear();
        }
    }
    lines
}

/// The subcommands `timplan CMD --help` lists (`product from-dxf`).
fn subcommands_of(command: &str) -> BTreeSet<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_timplan"))
        .args([command, "--help"])
        .output()
        .unwrap();
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .map(String::from)
        .collect()
}

/// The long and short flags `timplan CMD… --help` lists.
fn flags_of(command: &[&str]) -> BTreeSet<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_timplan"))
        .args(command)
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success(), "`timplan {command:?} --help` failed");
    let help = String::from_utf8(out.stdout).unwrap();
    let mut flags = BTreeSet::new();
    for word in help.split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']') {
        let word = word.split('=').next().unwrap_or("");
        let word = word.trim_end_matches(|c: char| !c.is_ascii_alphanumeric());
        if (word.starts_with("--") && word.len() > 2) || (word.len() == 2 && word.starts_with('-'))
        {
            flags.insert(word.to_string());
        }
    }
    flags
}

#[test]
fn every_command_and_flag_in_readme_is_one_the_binary_takes() {
    let lines = command_lines(&readme());
    assert!(lines.len() >= 15, "README's command lines: {lines:?}");
    let mut commands = BTreeSet::new();
    for line in &lines {
        let mut words = line.split_whitespace().skip(1).peekable();
        let command = words.next().expect("a command after timplan").to_string();
        let mut full = vec![command.as_str()];
        let sub = words
            .peek()
            .filter(|w| subcommands_of(&command).contains(**w))
            .map(|w| w.to_string());
        if sub.is_some() {
            words.next();
        }
        full.extend(sub.as_deref());
        let flags = flags_of(&full);
        for word in words {
            let word = word.trim_matches(|c| c == '[' || c == ']');
            let flag = word.split('=').next().unwrap_or("");
            if flag.starts_with('-') && flag != "-" && !flag.starts_with("---") {
                assert!(
                    flags.contains(flag),
                    "README uses `{flag}` with `timplan {}`, which has {flags:?}",
                    full.join(" ")
                );
            }
        }
        commands.insert(command);
    }
    // The table lists every command the binary has.
    let out = Command::new(env!("CARGO_BIN_EXE_timplan"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    let listed: BTreeSet<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect();
    let missing: Vec<&String> = listed.difference(&commands).collect();
    assert!(missing.is_empty(), "README lacks the commands {missing:?}");
}
