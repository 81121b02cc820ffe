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

/// Every command and nested subcommand (`product from-dxf`) the binary has.
fn all_commands() -> Vec<Vec<String>> {
    let mut commands: Vec<Vec<String>> = Vec::new();
    let top = Command::new(env!("CARGO_BIN_EXE_timplan"))
        .arg("--help")
        .output()
        .unwrap();
    for line in String::from_utf8(top.stdout)
        .unwrap()
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
    {
        let name = line.split_whitespace().next().unwrap().to_string();
        if name == "help" {
            continue;
        }
        let subs = subcommands_of(&name);
        if subs.is_empty() {
            commands.push(vec![name]);
        } else {
            for sub in subs.into_iter().filter(|s| s != "help") {
                commands.push(vec![name.clone(), sub]);
            }
        }
    }
    commands
}

/// Every argument and flag of every command says in `--help` what it is.
#[test]
fn every_argument_and_flag_has_a_line_of_help() {
    let commands = all_commands();
    assert!(commands.len() >= 12, "{commands:?}");
    let mut bare = Vec::new();
    for command in &commands {
        let out = Command::new(env!("CARGO_BIN_EXE_timplan"))
            .args(command)
            .arg("--help")
            .output()
            .unwrap();
        let help = String::from_utf8(out.stdout).unwrap();
        let lines: Vec<&str> = help.lines().collect();
        for (k, line) in lines.iter().enumerate() {
            let item = line.trim_start();
            let is_item =
                line.starts_with("  ") && (item.starts_with('-') || item.starts_with('<'));
            if !is_item || line.starts_with("          ") {
                continue;
            }
            // The flag and its value name, then two spaces and the help; or
            // the help on the next, deeper-indented line (clap's long help).
            let described = item
                .split_once("  ")
                .is_some_and(|(_, h)| !h.trim().is_empty())
                || lines
                    .get(k + 1)
                    .is_some_and(|n| n.starts_with("          "));
            if !described {
                bare.push(format!("timplan {}: {}", command.join(" "), item));
            }
        }
    }
    assert!(bare.is_empty(), "without help:\n{}", bare.join("\n"));
}

/// `-o`, `--out` and `--output` are one flag wherever a command writes
/// (README, "Commands").
#[test]
fn every_command_that_writes_takes_o_out_and_output() {
    let mut writers = 0;
    for command in all_commands() {
        let flags = flags_of(&command.iter().map(String::as_str).collect::<Vec<_>>());
        if flags.contains("-o") {
            writers += 1;
            for long in ["--out", "--output"] {
                assert!(
                    flags.contains(long),
                    "timplan {} lacks {long}",
                    command.join(" ")
                );
            }
        }
    }
    assert!(writers >= 9, "{writers} commands take -o");
}
