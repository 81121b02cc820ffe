//! Machine profiles (`docs/programs.md`, "Machine profiles"): the shipped
//! ones load with their templates; a missing or contradictory field is
//! refused with its name and its line; `--machine` takes a name or a path.

mod machine_common;
use machine_common::*;
use timplan::gcode::canon::Timing;
use timplan::machine::{Profile, ProfileError};

fn example_text() -> String {
    std::fs::read_to_string(repo().join("machines/example.toml")).unwrap()
}

/// The 1-based line of the first line of `text` that starts with `start`.
fn line_of(text: &str, start: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(start))
        .unwrap()
        + 1
}

/// The example with one line replaced, and the error it gets.
fn refused(from: &str, to: &str) -> (String, ProfileError) {
    let text = example_text();
    assert!(text.contains(from), "{from:?}");
    let text = text.replacen(from, to, 1);
    let err = Profile::from_toml_str(&text, "example.toml").expect_err("accepted");
    (text, err)
}

fn problem_at(err: &ProfileError, field: &str) -> (Option<usize>, String) {
    match err {
        ProfileError::Invalid { problems, .. } => problems
            .iter()
            .find(|p| p.problem.field == field)
            .map(|p| (p.line, p.problem.message.clone()))
            .unwrap_or_else(|| panic!("no problem with {field}: {err}")),
        other => panic!("expected a field problem, got {other}"),
    }
}

#[test]
fn shipped_profiles_and_the_example_load_with_their_templates() {
    for name in SHIPPED.iter().chain(&["example"]) {
        let p = profile(name);
        assert_eq!(p.name, *name);
        let template = p
            .template
            .path
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        // The dialect's template, unless the profile names its own.
        assert!(
            template == p.dialect || p.template_file.is_some(),
            "{name}: {template}"
        );
        assert!(!p.template.text.is_empty());
    }
    let gantry = profile("linuxcnc-gantry");
    assert_eq!(gantry.dispenser.on.as_deref(), Some("M64 P0"));
    assert_eq!(gantry.dispenser.on_timing, Timing::Immediate);
    assert_eq!(gantry.dispenser.off_timing, Timing::NextMotion);
    assert_eq!(gantry.motion.max_feed_mm_per_min, 15000.0);
    assert_eq!(profile("fanuc-cell").program.line_number_step, Some(10));
}

#[test]
fn machine_takes_a_shipped_name_or_a_path() {
    let by_name = Profile::load_arg("grbl-desktop").unwrap();
    assert!(
        by_name.source.ends_with("machines/grbl-desktop.toml"),
        "{:?}",
        by_name.source
    );
    let path = repo().join("machines/marlin-dispenser.toml");
    let by_path = Profile::load_arg(path.to_str().unwrap()).unwrap();
    assert_eq!(by_path.name, "marlin-dispenser");
    let err = Profile::load_arg("haas-vf2").unwrap_err().to_string();
    assert!(
        err.contains("no machine profile named \"haas-vf2\""),
        "{err}"
    );
    assert!(
        err.contains("linuxcnc-gantry"),
        "lists what there is: {err}"
    );
    assert!(
        err.contains("machines/haas-vf2.toml"),
        "says where it looked: {err}"
    );
}

#[test]
fn contradictory_fields_are_refused_with_name_and_line() {
    let (text, err) = refused("rate_min = 5.0", "rate_min = 250.0");
    let (line, message) = problem_at(&err, "dispenser.rate_min");
    assert_eq!(line, Some(line_of(&text, "rate_min =")));
    assert!(message.contains("above rate_max = 200"), "{message}");
    assert!(
        err.to_string()
            .contains(&format!("line {}: dispenser.rate_min", line.unwrap()))
    );

    let (text, err) = refused("rate = 60.0", "rate = 300.0");
    let (line, message) = problem_at(&err, "dispenser.rate");
    assert_eq!(line, Some(line_of(&text, "rate =")));
    assert!(
        message.contains("outside the window rate_min..rate_max = 5..200"),
        "{message}"
    );

    let (text, err) = refused("dispense_z = 0.8", "dispense_z = 12.0");
    let (line, message) = problem_at(&err, "heights.dispense_z");
    assert_eq!(line, Some(line_of(&text, "dispense_z =")));
    assert!(message.contains("not below safe_z = 10"), "{message}");

    // Part surface at 40 + safe_z 120 = 160, above the envelope's 150.
    let (text, err) = refused("safe_z = 10.0", "safe_z = 120.0");
    let (line, message) = problem_at(&err, "heights.safe_z");
    assert_eq!(line, Some(line_of(&text, "safe_z =")));
    assert!(message.contains("machine Z 160"), "{message}");
    assert!(message.contains("[0.0, 150.0]"), "{message}");

    let (_, err) = refused("z = [0.0, 150.0]", "z = [150.0, 0.0]");
    problem_at(&err, "envelope.z");
}

#[test]
fn missing_and_unknown_fields_are_refused_with_their_line() {
    let (text, err) = refused("max_accel = 1500.0\n", "");
    match &err {
        ProfileError::Syntax { line, message, .. } => {
            assert!(message.contains("missing field `max_accel`"), "{message}");
            // The table that lacks it.
            assert_eq!(*line, line_of(&text, "[motion]"));
        }
        other => panic!("{other}"),
    }
    let (text, err) = refused("min_segment = 0.2", "min_segment = 0.2\nmax_jerk = 5.0");
    match &err {
        ProfileError::Syntax { line, message, .. } => {
            assert!(message.contains("unknown field `max_jerk`"), "{message}");
            assert_eq!(*line, line_of(&text, "max_jerk"));
        }
        other => panic!("{other}"),
    }
}

#[test]
fn command_strings_must_be_single_inert_blocks() {
    for bad in [
        r#"on = "M64 P0\nG0 Z-50""#,
        r#"on = "M64 P0 (open)""#,
        r#"on = "M64 P0 ; open""#,
        r#"on = "%""#,
        r#"on = "M64 P#1""#,
        r#"on = "M64 P0 Z-5""#,
    ] {
        let (_, err) = refused(r#"on = "M64 P0""#, bad);
        let (_, message) = problem_at(&err, "dispenser.on");
        assert!(!message.is_empty(), "{bad}");
    }
}

#[test]
fn a_synchronised_on_with_a_pre_flow_dwell_is_refused() {
    // The pre-flow would run with the valve closed (spec, the timing fact).
    let text = std::fs::read_to_string(repo().join("machines/marlin-dispenser.toml")).unwrap();
    let text = text.replace("pre_flow = 0.0", "pre_flow = 0.2");
    let err = Profile::from_toml_str(&text, "marlin.toml").unwrap_err();
    let (line, message) = problem_at(&err, "dispenser.pre_flow");
    assert_eq!(line, Some(line_of(&text, "pre_flow =")));
    assert!(message.contains("next-motion"), "{message}");
}

#[test]
fn the_declared_timing_must_be_the_one_the_importer_reads() {
    // Remove the pre-flow so that only the timing itself is wrong.
    let text = example_text()
        .replace("pre_flow = 0.15", "pre_flow = 0.0")
        .replace(r#"on_timing = "immediate""#, r#"on_timing = "next-motion""#);
    let err = Profile::from_toml_str(&text, "example.toml").unwrap_err();
    let (line, message) = problem_at(&err, "dispenser.on_timing");
    assert_eq!(line, Some(line_of(&text, "on_timing =")));
    assert!(
        message.contains("\"M64 P0\" acts \"immediate\""),
        "{message}"
    );
}

#[test]
fn unknown_dwell_syntax_and_missing_templates_are_refused() {
    let (_, err) = refused(r#"dwell_word = "P""#, r#"dwell_word = "Q""#);
    problem_at(&err, "dispenser.dwell_word");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mine.toml");
    std::fs::write(
        &file,
        example_text().replace(
            "dialect = \"linuxcnc\"",
            "dialect = \"linuxcnc\"\ntemplate = \"missing.ngc\"",
        ),
    )
    .unwrap();
    let err = Profile::load(&file).unwrap_err().to_string();
    assert!(err.contains("missing.ngc"), "{err}");
    // Without a template of its own, a profile anywhere finds the shipped one.
    std::fs::write(&file, example_text()).unwrap();
    let p = Profile::load(&file).unwrap();
    assert!(
        p.template.path.ends_with("templates/linuxcnc.ngc"),
        "{:?}",
        p.template.path
    );
}

#[test]
fn a_negative_max_feed_is_one_problem_not_also_one_about_min_feed() {
    // issue 28: the default min_feed (0) was "above max_feed = -5", a key
    // the user never wrote.
    let line = example_text()
        .lines()
        .find(|l| l.starts_with("max_feed ="))
        .expect("example has max_feed")
        .to_string();
    let (_, err) = refused(&line, "max_feed = -5.0");
    let (_, message) = problem_at(&err, "motion.max_feed");
    assert!(message.contains("positive"), "{message}");
    let ProfileError::Invalid { problems, .. } = &err else {
        panic!("{err}");
    };
    let fields: Vec<&str> = problems.iter().map(|p| p.problem.field.as_str()).collect();
    assert!(!fields.contains(&"motion.min_feed"), "{fields:?}");
    assert!(!fields.contains(&"motion.approach_feed"), "{fields:?}");
}
