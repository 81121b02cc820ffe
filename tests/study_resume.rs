//! Resuming a stopped study (`docs/optimizer.md`, "Study"): stopped with
//! SIGINT or SIGKILL part-way, or left with a half-written last line, and
//! started again with the same arguments, it ends with the same files as a
//! study that was never stopped.

mod study_support;
use std::process::Stdio;
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use study_support::*;

/// Long enough runs (9 × 4 000 evaluations, one thread, about 1 s each)
/// that a stop lands between the first finished runs and the last.
const SLOW: [&str; 4] = ["--evals", "4000", "--threads", "1"];

/// A study's output files and its runs without timings.
type Reference = (Vec<(String, Vec<u8>)>, Vec<serde_json::Value>);

/// The outputs and runs of the uninterrupted study, computed once.
fn uninterrupted() -> &'static Reference {
    static REFERENCE: OnceLock<Reference> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let s = Setup::new();
        ok(s.study("ref", &SLOW));
        (outputs(&s, "ref"), runs_without_times(&s, "ref"))
    })
}

fn assert_matches_uninterrupted(s: &Setup, dir: &str) {
    let (files, runs) = uninterrupted();
    for ((name, want), (_, got)) in files.iter().zip(outputs(s, dir)) {
        assert!(*want == got, "{name} differs from the uninterrupted study");
    }
    assert_eq!(*runs, runs_without_times(s, dir));
}

/// Starts the study, waits until `lines` runs are journalled, sends
/// `signal`, and returns how many lines the stopped study left.
fn stop_mid_way(s: &Setup, signal: &str, lines: usize) -> usize {
    use std::os::unix::process::CommandExt;
    let mut command = s.study_command("out", &SLOW);
    command.stdout(Stdio::null()).stderr(Stdio::null());
    // A test run started in the background (`cmd &` in a script) inherits
    // SIGINT ignored, and so would the study: it then ran to its end and
    // exited 0. The study gets SIGINT's default action, as in a terminal.
    // SAFETY: between fork and exec only signal(2), which is
    // async-signal-safe, is called.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    let mut child = command.spawn().unwrap();
    let journal = s.path("out/runs.jsonl");
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        let done = std::fs::read(&journal)
            .map(|t| t.iter().filter(|&&b| b == b'\n').count())
            .unwrap_or(0);
        if done >= lines {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the study ended before it could be stopped"
        );
        assert!(Instant::now() < deadline, "no run finished in 300 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = std::process::Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    assert!(
        !exit.success(),
        "the study was stopped, not finished: {exit:?}"
    );
    let left = s.lines("out/runs.jsonl").len();
    assert!(left < 9, "the stop came after the last run");
    assert!(!exists(&s.path("out/study.csv")));
    left
}

#[test]
fn sigint_part_way_then_resume_equals_the_uninterrupted_study() {
    let s = Setup::new();
    let left = stop_mid_way(&s, "-INT", 2);
    let out = ok(s.study("out", &SLOW));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!("{} run now, {left} found done", 9 - left)),
        "{text}"
    );
    assert_matches_uninterrupted(&s, "out");
}

#[test]
fn sigkill_part_way_then_resume_equals_the_uninterrupted_study() {
    let s = Setup::new();
    let left = stop_mid_way(&s, "-KILL", 3);
    assert!(left >= 3);
    ok(s.study("out", &SLOW));
    assert_matches_uninterrupted(&s, "out");
}

#[test]
fn a_half_written_last_line_is_dropped_and_its_run_redone() {
    let s = Setup::new();
    ok(s.study("out", &SLOW));
    // Keep four whole lines and half of the fifth, as a stop mid-write would.
    let text = s.read("out/runs.jsonl");
    let ends: Vec<usize> = text
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .map(|(i, _)| i)
        .collect();
    let cut = ends[3] + 1 + (ends[4] - ends[3]) / 2;
    std::fs::write(s.path("out/runs.jsonl"), &text[..cut]).unwrap();
    for f in ["study.csv", "study.md", "study.svg"] {
        std::fs::remove_file(s.path(&format!("out/{f}"))).unwrap();
    }
    let out = ok(s.study("out", &SLOW));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("dropped a half-written line 5 of runs.jsonl"),
        "{stdout}"
    );
    assert!(stdout.contains("5 run now, 4 found done"), "{stdout}");
    assert_matches_uninterrupted(&s, "out");
}

#[test]
fn a_damaged_line_before_the_last_is_an_error_naming_it() {
    let s = Setup::new();
    ok(s.study("out", &["--runs", "2"]));
    let mut lines = s.lines("out/runs.jsonl");
    lines[1] = lines[1].replace("\"coverage\"", "\"coverrage\"");
    std::fs::write(s.path("out/runs.jsonl"), lines.join("\n") + "\n").unwrap();
    let err = refused(s.study("out", &["--runs", "2"]));
    assert!(err.contains("runs.jsonl:2: not a run record"), "{err}");
    assert!(err.contains("coverrage"), "{err}");
}

#[test]
fn a_line_from_another_seed_is_refused() {
    let s = Setup::new();
    ok(s.study("out", &["--runs", "2"]));
    let mut lines = s.lines("out/runs.jsonl");
    let mut v: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
    v["seed"] = serde_json::json!(12345);
    lines[0] = v.to_string();
    std::fs::write(s.path("out/runs.jsonl"), lines.join("\n") + "\n").unwrap();
    let err = refused(s.study("out", &["--runs", "2"]));
    assert!(err.contains("runs.jsonl:1: run 0 has seed 12345"), "{err}");
}

/// A folder scored by model version 1 (its `study.json` predates the
/// `model_version` field) is another study: its objectives gave lost paste
/// for free. Resuming it is refused, and the message says why.
#[test]
fn a_study_of_model_version_1_is_refused_on_resume() {
    let s = Setup::new();
    ok(s.study("out", &["--runs", "2"]));
    let header = String::from_utf8(s.read("out/study.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&header).unwrap();
    let identity = v["identity"]
        .as_object_mut()
        .expect("identity in study.json");
    assert_eq!(identity.remove("model_version"), Some(serde_json::json!(2)));
    std::fs::write(s.path("out/study.json"), v.to_string()).unwrap();
    let before = s.read("out/runs.jsonl");
    let err = refused(s.study("out", &["--runs", "2"]));
    assert!(err.contains("model version 1 vs 2"), "{err}");
    assert!(err.contains("leaves the grid counts as overflow"), "{err}");
    assert_eq!(
        s.read("out/runs.jsonl"),
        before,
        "the refused folder is left as it was"
    );
}
