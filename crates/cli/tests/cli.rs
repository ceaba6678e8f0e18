//! End-to-end tests of the `siams` binary: arguments in, stdout/stderr/exit status out.

use std::process::{Command, Output};

use serde_json::{Value, json};

fn siams(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_siams"))
        .args(args)
        .output()
        .expect("the siams binary runs")
}

fn stdout(output: &Output) -> &str {
    std::str::from_utf8(&output.stdout).expect("stdout is UTF-8")
}

fn stderr(output: &Output) -> &str {
    std::str::from_utf8(&output.stderr).expect("stderr is UTF-8")
}

/// Runs `args`, expects success, and parses stdout as one JSON value.
fn json(args: &[&str]) -> Value {
    let output = siams(args);
    assert!(
        output.status.success(),
        "{args:?} failed: {}",
        stderr(&output)
    );
    serde_json::from_str(stdout(&output)).expect("stdout is one JSON value")
}

/// Runs `args` and expects exit status 2 with an `error: ` message on stderr.
fn bad_input(args: &[&str]) -> Output {
    let output = siams(args);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {output:?}");
    assert!(
        stderr(&output).starts_with("error: "),
        "{args:?}: {}",
        stderr(&output)
    );
    output
}

#[test]
fn parse_describes_the_formula() {
    let v = json(&["ltl", "parse", "<>(b && F a)"]);
    assert_eq!(v["formula"], "F(b & F a)");
    // The prefix form's text, which reads back (the page shows the same report).
    assert_eq!(
        v["prefix"],
        r#"["eventually", ["and", "b", ["eventually", "a"]]]"#
    );
    assert_eq!(v["co_safe"], true);
    assert!(
        v["co_safe_reason"]
            .as_str()
            .unwrap()
            .starts_with("syntactically co-safe")
    );
    assert_eq!(v["size"], 5);
    assert_eq!(v["depth"], 3);
    assert_eq!(v["propositions"], serde_json::json!(["b", "a"]));
}

#[test]
fn parse_reads_the_prefix_form_and_explains_non_co_safety() {
    let v = json(&["ltl", "parse", r#"["and", ["always", "a"], "b"]"#]);
    assert_eq!(v["formula"], "b & G a");
    assert_eq!(v["co_safe"], false);
    let reason = v["co_safe_reason"].as_str().unwrap();
    assert!(reason.contains("`G`"), "{reason}");
}

#[test]
fn parse_error_is_json_with_a_span_and_exit_status_2() {
    let output = bad_input(&["ltl", "parse", "F (a U"]);
    let v: Value = serde_json::from_str(stdout(&output)).unwrap();
    let error = &v["error"];
    assert_eq!(error["start"], 6);
    assert_eq!(error["end"], 6);
    assert!(error["message"].as_str().unwrap().contains("`U`"), "{v}");
    // stderr shows the input with a caret under the end of it.
    let err = stderr(&output);
    let lines: Vec<&str> = err.lines().collect();
    assert!(lines.contains(&"1 | F (a U"), "{err}");
    assert!(lines.contains(&"  |       ^"), "{err}");
}

#[test]
fn progress_to_true() {
    let v = json(&["ltl", "progress", "F(a & F b)", "--trace", "a;b"]);
    assert_eq!(v["formula"], "F(a & F b)");
    assert_eq!(v["status"], "true");
    assert_eq!(v["stopped_at"], 2);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2);
    assert_eq!(steps[0]["step"], 1);
    assert_eq!(steps[0]["true"], serde_json::json!(["a"]));
    assert_eq!(steps[0]["formula"], "F b");
    assert_eq!(steps[0]["status"], "pending");
    assert_eq!(steps[1]["status"], "true");
    assert_eq!(v["unknown_propositions"], serde_json::json!([]));
}

#[test]
fn progress_stops_at_the_deciding_step() {
    let v = json(&["ltl", "progress", "!a U b", "--trace", "c ; a ; b"]);
    assert_eq!(v["status"], "false");
    assert_eq!(v["stopped_at"], 2);
    assert_eq!(v["steps"].as_array().unwrap().len(), 2);
    assert_eq!(v["trace_steps"], 3);
    assert_eq!(v["unknown_propositions"], serde_json::json!(["c"]));
}

#[test]
fn progress_json_trace() {
    let v = json(&[
        "ltl",
        "progress",
        "F(a & F b)",
        "--trace",
        r#"[["typo", "a"], [], ["typo"], ["b"]]"#,
    ]);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps[0]["true"], serde_json::json!(["a", "typo"]));
    assert_eq!(steps[1]["true"], serde_json::json!([]));
    assert_eq!(v["status"], "true");
    assert_eq!(v["stopped_at"], 4);
    assert_eq!(v["unknown_propositions"], serde_json::json!(["typo"]));
}

#[test]
fn progress_empty_traces() {
    // `[]`: no step at all.
    let v = json(&["ltl", "progress", "X a", "--trace", "[]"]);
    assert_eq!(v["steps"], serde_json::json!([]));
    assert_eq!(v["status"], "pending");
    assert_eq!(v["stopped_at"], Value::Null);
    assert_eq!(v["trace_steps"], 0);
    // `[[]]`: one step where nothing holds.
    let v = json(&["ltl", "progress", "X a", "--trace", "[[]]"]);
    assert_eq!(v["steps"].as_array().unwrap().len(), 1);
    assert_eq!(v["steps"][0]["formula"], "a");
    assert_eq!(v["trace_steps"], 1);
    // The text form: "" is no step, ";" two empty steps.
    let v = json(&["ltl", "progress", "X a", "--trace", ""]);
    assert_eq!(v["trace_steps"], 0);
    let v = json(&["ltl", "progress", "X X a", "--trace", ";"]);
    assert_eq!(v["trace_steps"], 2);
    assert_eq!(v["steps"][1]["formula"], "a");
}

#[test]
fn progress_bad_trace_is_exit_status_2() {
    let output = bad_input(&["ltl", "progress", "F a", "--trace", "a,,b"]);
    assert!(stderr(&output).contains("step 1"), "{}", stderr(&output));
    assert!(output.stdout.is_empty());
    bad_input(&["ltl", "progress", "F a", "--trace", r#"[["a"], "b"]"#]);
    bad_input(&["ltl", "progress", "F a", "--trace", "[[\"a\"]"]);
    // A formula that does not parse.
    let output = bad_input(&["ltl", "progress", "F (a U", "--trace", "a"]);
    assert!(stderr(&output).contains("invalid formula"));
}

#[test]
fn dfa_json_lists_the_states() {
    let v = json(&["ltl", "dfa", "F(a & F b)"]);
    let states: Vec<&str> = v["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["formula"].as_str().unwrap())
        .collect();
    assert_eq!(states.len(), 3);
    for expected in ["F(a & F b)", "F b", "true"] {
        assert!(states.contains(&expected), "{states:?}");
    }
    assert_eq!(v["initial"], 0);
    assert_eq!(v["propositions"], serde_json::json!(["a", "b"]));
    assert!(!v["edges"].as_array().unwrap().is_empty());
}

#[test]
fn dfa_dot_names_the_states() {
    let output = siams(&["ltl", "dfa", "F(a & F b)", "--dot"]);
    assert!(output.status.success());
    let dot = stdout(&output);
    assert!(dot.starts_with("digraph"), "{dot}");
    for label in ["label=\"F(a & F b)\"", "label=\"F b\"", "label=\"true\""] {
        assert!(dot.contains(label), "{dot}");
    }
}

#[test]
fn dfa_over_the_limit_is_exit_status_2_naming_it() {
    let output = bad_input(&["ltl", "dfa", "F(a & F(b & F c))", "--max-states", "2"]);
    let err = stderr(&output);
    assert!(err.contains("more than 2 states"), "{err}");
    assert!(err.contains("--max-states"), "{err}");
    let output = bad_input(&["ltl", "dfa", "F(a & F(b & F c))", "--max-props", "2"]);
    assert!(stderr(&output).contains("--max-props"));
}

#[test]
fn dfa_of_32_propositions_is_refused_not_printed_as_a_true_loop() {
    let conj: Vec<String> = (0..32).map(|i| format!("p{i}")).collect();
    let formula = format!("F({})", conj.join(" & "));
    let output = bad_input(&["ltl", "dfa", &formula, "--max-props", "32"]);
    assert!(
        stderr(&output).contains("--max-props is 32; it may be at most 20"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn dfa_of_twenty_eventualities_is_refused_at_once() {
    let each: Vec<String> = (0..20).map(|i| format!("F p{i}")).collect();
    let output = bad_input(&["ltl", "dfa", &each.join(" & "), "--max-props", "20"]);
    assert!(
        stderr(&output).contains("--max-transitions"),
        "{}",
        stderr(&output)
    );
    let each: Vec<String> = (0..12).map(|i| format!("F p{i}")).collect();
    let output = bad_input(&["ltl", "dfa", &each.join(" & "), "--max-states", "100000"]);
    assert!(stderr(&output).contains("--max-transitions"));
}

#[test]
fn parse_prints_the_prefix_form_of_wide_and_deep_formulas() {
    // Once an internal error: the prefix form nests deeper than a JSON reader's default limit.
    let wide: Vec<String> = (0..129).map(|i| format!("p{i}")).collect();
    let deep = format!("{}a", "X ".repeat(128));
    for formula in [wide.join(" & "), deep] {
        let output = siams(&["ltl", "parse", &formula]);
        assert!(output.status.success(), "{}", stderr(&output));
        // The prefix form is a string, so a JSON reader's recursion limit never meets it.
        let parsed: Value = serde_json::from_str(stdout(&output)).unwrap();
        // The prefix form reads back to the same formula.
        let again = siams(&["ltl", "parse", parsed["prefix"].as_str().unwrap()]);
        assert!(again.status.success(), "{}", stderr(&again));
        let again: Value = serde_json::from_str(stdout(&again)).unwrap();
        assert_eq!(again["formula"], parsed["formula"]);
    }
}

#[test]
fn a_reader_that_goes_away_ends_the_command_quietly() {
    // `siams … | head -c1` once said "error: Broken pipe" (exit 1), and panicked (101) with
    // `2>&1`: stdout and stderr both closed.
    for both in [false, true] {
        let (mut reader, writer) = std::io::pipe().unwrap();
        let mut command = Command::new(env!("CARGO_BIN_EXE_siams"));
        command.args([
            "ltl",
            "sample",
            "--sampler",
            "Eventually_1_5_1_4",
            "--props",
            "a,b,c,d",
            "--n",
            "200000",
        ]);
        command.stdin(std::process::Stdio::null());
        command.stdout(writer.try_clone().unwrap());
        if both {
            command.stderr(writer);
        } else {
            drop(writer);
            command.stderr(std::process::Stdio::piped());
        }
        let child = command.spawn().unwrap();
        // Only the child holds the pipe's writing end now.
        drop(command);
        let mut first = [0u8; 1];
        std::io::Read::read_exact(&mut reader, &mut first).unwrap();
        drop(reader);
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(0), "both={both}: {output:?}");
        assert!(output.stderr.is_empty(), "both={both}: {output:?}");
    }
}

/// Regression: control characters in a formula reached the terminal raw.
#[test]
fn errors_escape_the_control_characters_a_user_typed() {
    let output = bad_input(&["ltl", "parse", "F \u{1b}[31mred"]);
    let err = stderr(&output);
    assert!(!err.contains('\u{1b}'), "{err:?}");
    assert!(err.contains("\\u{1b}"), "{err}");
}

#[test]
fn an_unknown_scenario_is_named_with_the_known_ones() {
    let output = bad_input(&["env", "obs", "--scenario", "moon"]);
    let err = stderr(&output);
    assert!(err.contains("moon") && err.contains("nav1"), "{err}");
}

#[test]
fn sample_is_deterministic() {
    let run = |seed: &str, prefix: bool| {
        let mut args = vec![
            "ltl",
            "sample",
            "--sampler",
            "Eventually_1_5_1_4",
            "--props",
            "a,b,c,d",
            "--n",
            "10",
            "--seed",
            seed,
        ];
        if prefix {
            args.push("--prefix");
        }
        let output = siams(&args);
        assert!(output.status.success(), "{}", stderr(&output));
        stdout(&output).to_owned()
    };
    let first = run("1", false);
    assert_eq!(first.lines().count(), 10);
    assert_eq!(first, run("1", false));
    assert_ne!(first, run("2", false));
    // Every line re-parses, and the prefix form is the same formulas.
    let prefix = run("1", true);
    for (spot, prefix) in first.lines().zip(prefix.lines()) {
        let a = json(&["ltl", "parse", spot]);
        let b = json(&["ltl", "parse", prefix]);
        assert_eq!(a["formula"], b["formula"]);
        assert_eq!(a["co_safe"], true);
    }
}

#[test]
fn sample_bad_arguments() {
    let output = siams(&["ltl", "sample", "--sampler", "Eventually_5_1_1_1"]);
    assert_eq!(output.status.code(), Some(2));
    bad_input(&[
        "ltl",
        "sample",
        "--sampler",
        "Until_1_3_1_2",
        "--props",
        "a,b",
    ]);
    bad_input(&[
        "ltl",
        "sample",
        "--sampler",
        "Sequence_2_4",
        "--props",
        "a,b,a",
    ]);
    let output = bad_input(&[
        "ltl",
        "sample",
        "--sampler",
        "Sequence_2_4",
        "--props",
        "a,True",
    ]);
    assert!(stderr(&output).contains("constant"));
}

#[test]
fn bench_json_lines_cover_every_sampler_and_mode() {
    let output = siams(&["bench", "ltl", "--json", "--seconds", "0.001"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let lines: Vec<Value> = stdout(&output)
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect();
    assert_eq!(lines.len(), 12);
    let mut seen = Vec::new();
    for v in &lines {
        let object = v.as_object().unwrap();
        for key in ["bench", "sampler", "mode", "per_s"] {
            assert!(object.contains_key(key), "{v}");
        }
        assert_eq!(v["bench"], "ltl");
        assert!(v["per_s"].as_u64().unwrap() > 0, "{v}");
        seen.push((
            v["sampler"].as_str().unwrap().to_owned(),
            v["mode"].as_str().unwrap().to_owned(),
        ));
    }
    for sampler in ["Eventually_1_5_1_4", "Until_1_3_1_2", "Sequence_2_4"] {
        for mode in ["sample", "single", "episode", "episode_memo"] {
            assert!(
                seen.contains(&(sampler.to_owned(), mode.to_owned())),
                "{sampler} {mode} missing: {seen:?}"
            );
        }
    }
}

#[test]
fn bench_table_and_bad_seconds() {
    let output = siams(&["bench", "ltl", "--seconds", "0.001"]);
    assert!(output.status.success());
    assert_eq!(stdout(&output).lines().count(), 13);
    bad_input(&["bench", "ltl", "--seconds", "0"]);
}

#[test]
fn help_documents_the_trace_syntax() {
    let output = siams(&["ltl", "progress", "--help"]);
    assert!(output.status.success());
    let help = stdout(&output);
    assert!(help.contains("\"[[]]\" one"), "{help}");
    assert!(help.contains("stopped_at"), "{help}");
}

/// Decodes a PNG file into (width, height, RGB bytes).
fn read_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(path).expect("the PNG exists"),
    ));
    let mut reader = decoder.read_info().expect("a valid PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut buf).expect("one frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn env_render_writes_the_observation_and_the_top_view() {
    let dir = std::env::temp_dir().join(format!("siams-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let agent = dir.join("agent.png");
    let v = json(&[
        "env",
        "render",
        "--scenario",
        "nav1",
        "--seed",
        "3",
        "--out",
        agent.to_str().unwrap(),
    ]);
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(80), Some(60))
    );
    assert_eq!(v["view"], "agent");
    assert_eq!(v["scenario"], "nav1");
    let (w, h, pixels) = read_png(&agent);
    assert_eq!((w, h, pixels.len()), (80, 60, 80 * 60 * 3));
    let distinct: std::collections::BTreeSet<&[u8]> = pixels.chunks(3).collect();
    assert!(distinct.len() > 3, "the image shows a room, not one colour");
    // The same seed gives the same picture; another seed another one.
    let again = json(&[
        "env",
        "render",
        "--seed",
        "3",
        "--out",
        agent.to_str().unwrap(),
    ]);
    assert_eq!(again["checksum"], v["checksum"]);
    let other = json(&[
        "env",
        "render",
        "--seed",
        "4",
        "--out",
        agent.to_str().unwrap(),
    ]);
    assert_ne!(other["checksum"], v["checksum"]);

    let top = dir.join("top.png");
    let v = json(&[
        "env",
        "render",
        "--scenario",
        "arm",
        "--view",
        "top",
        "--width",
        "120",
        "--height",
        "100",
        "--formula",
        "F check_rust_valve",
        "--out",
        top.to_str().unwrap(),
    ]);
    assert_eq!(v["formula"], "F check_rust_valve");
    assert_eq!(v["pose"]["position"].as_array().unwrap().len(), 3);
    let (w, h, _) = read_png(&top);
    assert_eq!((w, h), (120, 100));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn env_render_refuses_bad_input() {
    let out = std::env::temp_dir().join("siams-never-written.png");
    let out = out.to_str().unwrap();
    let output = bad_input(&["env", "render", "--scenario", "maze", "--out", out]);
    assert!(stderr(&output).contains("maze"), "{}", stderr(&output));
    let output = bad_input(&["env", "render", "--formula", "F read_meter", "--out", out]);
    assert!(stderr(&output).contains("read_meter"));
    bad_input(&["env", "render", "--formula", "F (", "--out", out]);
    bad_input(&[
        "env", "render", "--width", "0", "--height", "5", "--out", out,
    ]);
    bad_input(&["env", "render", "--view", "side", "--out", out]);
    // The world follows from the scenario: there is no --env any more.
    bad_input(&["env", "render", "--env", "nav", "--out", out]);
    let output = bad_input(&[
        "env",
        "render",
        "--spec",
        "check_letter_left=9,0,1",
        "--out",
        out,
    ]);
    assert!(
        stderr(&output).contains("d = 9 is outside"),
        "{}",
        stderr(&output)
    );
    assert!(!std::path::Path::new(out).exists());
}

/// The page's "Copy as command" gives `env render` the specs it shows: the top view draws them.
#[test]
fn env_render_draws_the_specs_it_is_given() {
    let dir = std::env::temp_dir().join(format!("siams-render-specs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let render = |name: &str, specs: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "env",
            "render",
            "--view",
            "top",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in specs {
            args.extend(["--spec", s]);
        }
        json(&args)["checksum"].as_str().unwrap().to_owned()
    };
    let default = render("default.png", &[]);
    let moved = render("moved.png", &["check_letter_left=3,-45,1"]);
    assert_ne!(default, moved);
    assert_eq!(render("again.png", &["check_letter_left=3,-45,1"]), moved);

    // The page's "Download specs" file says the same.
    let file = dir.join("specs.json");
    let write = |text: &str| std::fs::write(&file, text).unwrap();
    write(
        r#"{"scenario": "nav1", "specs": {"check_letter_left": {"kind": "area", "d": 3, "theta_deg": -45, "r_d": 1}}}"#,
    );
    let out = dir.join("file.png");
    let from_file = json(&[
        "env",
        "render",
        "--view",
        "top",
        "--specs",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(from_file["checksum"], moved.as_str());
    for (text, says) in [
        (
            r#"{"scenario": "arm", "specs": {}}"#,
            "the specs are for scenario arm, not nav1",
        ),
        (
            r#"{"specs": {"check_letter_left": {"kind": "reach", "distance": 1}}}"#,
            "needs a spec of kind area, not reach",
        ),
        (
            r#"{"specs": {"check_letter_left": {"kind": "area", "d": 9, "theta_deg": 0, "r_d": 1}}}"#,
            "`check_letter_left`: d = 9 is outside [1, 4]",
        ),
        (r#"{"spec": {}}"#, "unknown field `spec`"),
        (
            r#"{"specs": {"check_letter_left": {"kind": "area", "d": 3, "theta_deg": 0, "r_d": 1, "r": 2}}}"#,
            "at specs.check_letter_left: unknown field `r`",
        ),
    ] {
        write(text);
        let output = bad_input(&[
            "env",
            "render",
            "--specs",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            stderr(&output).contains(says),
            "{text}: {}",
            stderr(&output)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bench_env_json_lines_cover_every_world_and_mode() {
    let output = siams(&["bench", "env", "--json", "--seconds", "0.001"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let lines: Vec<Value> = stdout(&output)
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect();
    assert!(lines.len() >= 8, "{lines:?}");
    for env in ["nav", "arm"] {
        for obs in ["pixels", "state"] {
            let single = lines
                .iter()
                .find(|v| v["env"] == env && v["obs"] == obs && v["envs"] == 1)
                .unwrap_or_else(|| panic!("{env} {obs} missing"));
            assert_eq!(single["bench"], "env");
            assert_eq!(single["threads"], 1);
            assert!(single["steps_per_s"].as_u64().unwrap() > 0);
            assert!(
                lines
                    .iter()
                    .any(|v| v["env"] == env && v["obs"] == obs && v["envs"] == 16)
            );
        }
    }
}

/// A small training config for tests: 2 environments × 32 steps, one epoch, a test of one
/// episode per task after every update.
const TINY_CONFIG: &str = r#"{
  "ppo": {"envs": 2, "steps": 32, "epochs": 1, "minibatch_size": 32},
  "test": {"episodes_per_task": 1, "every_updates": 1}
}"#;

#[test]
fn train_eval_and_table_run_end_to_end() {
    let dir = std::env::temp_dir().join(format!("siams-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("tiny.json");
    std::fs::write(&config, TINY_CONFIG).unwrap();
    let run = dir.join("runs").join("siams-state");
    let args = |steps: &str| {
        vec![
            "train".to_owned(),
            "--obs".into(),
            "state".into(),
            "--steps".into(),
            steps.into(),
            "--seed".into(),
            "3".into(),
            "--quiet".into(),
            "--config".into(),
            config.display().to_string(),
            "--out".into(),
            run.display().to_string(),
        ]
    };
    let first = args("128");
    let first: Vec<&str> = first.iter().map(String::as_str).collect();
    let v = json(&first);
    assert_eq!(v["updates"], 2);
    assert_eq!(v["env_steps"], 128);
    let metrics = std::fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    let lines: Vec<Value> = metrics
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    for key in [
        "update",
        "env_steps",
        "level",
        "test_success",
        "sps",
        "policy_loss",
        "value_loss",
        "entropy",
        "approx_kl",
        "clip_frac",
        "explained_variance",
        "tests",
    ] {
        assert!(lines[1].get(key).is_some(), "{key} missing: {}", lines[1]);
    }
    assert_eq!(
        lines[1]["tests"].as_array().unwrap().len(),
        4,
        "the level-1 tasks"
    );

    // The folder holds a run: a second start is refused, --resume continues it.
    let output = bad_input(&first);
    assert!(stderr(&output).contains("--resume"), "{}", stderr(&output));
    // Regression: --resume ignored the config flags without a word.
    let mut conflicting = first.clone();
    conflicting.push("--resume");
    let output = bad_input(&conflicting);
    assert!(
        stderr(&output).contains("--config, --obs, --seed would change nothing"),
        "{}",
        stderr(&output)
    );
    let out = run.display().to_string();
    let resume = |steps: &str| {
        json(&[
            "train", "--resume", "--steps", steps, "--quiet", "--out", &out,
        ])
    };
    let v = resume("128");
    assert_eq!(v["updates"], 2, "the budget was reached already");
    let v = resume("192");
    assert_eq!(
        (v["updates"].as_u64(), v["env_steps"].as_u64()),
        (Some(3), Some(192))
    );
    let metrics = std::fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    assert_eq!(metrics.lines().count(), 3, "resumed runs append");
    // Regression: a budget below the steps done was taken without a word.
    let output = bad_input(&["train", "--resume", "--steps", "64", "--out", &out]);
    assert!(
        stderr(&output).contains("below the 192 steps"),
        "{}",
        stderr(&output)
    );

    let checkpoint = run.join("checkpoint.bin");
    let eval_out = run.join("eval.json");
    let report = json(&[
        "eval",
        "--checkpoint",
        checkpoint.to_str().unwrap(),
        "--tasks",
        "F reach_redbox;F check_letter_left",
        "--episodes",
        "2",
        "--out",
        eval_out.to_str().unwrap(),
    ]);
    assert_eq!(report["tasks"].as_array().unwrap().len(), 2);
    assert_eq!(report["tasks"][0]["task"], "F reach_redbox");
    assert_eq!(report["region"], "training");
    assert!(eval_out.exists());
    // Fixed specs, a spec seed of its own and the held-out region.
    let held = json(&[
        "eval",
        "--checkpoint",
        checkpoint.to_str().unwrap(),
        "--tasks",
        "F check_letter_left",
        "--episodes",
        "2",
        "--spec",
        "check_letter_right=2.5,30,1",
        "--spec-seed",
        "9",
        "--holdout",
    ]);
    assert_eq!(held["region"], "holdout");
    assert_eq!(held["seeds"], json!([1, 9]));
    let output = bad_input(&[
        "eval",
        "--checkpoint",
        checkpoint.to_str().unwrap(),
        "--spec",
        "read_meter=0.4,0,0,0.15",
    ]);
    assert!(
        stderr(&output).contains("read_meter"),
        "{}",
        stderr(&output)
    );

    // The policy alone, with its evaluations: smaller, and it evaluates as the checkpoint does.
    let policy = dir.join("policy.bin");
    let exported = json(&[
        "export-policy",
        "--checkpoint",
        checkpoint.to_str().unwrap(),
        "--episodes",
        "2",
        "--out",
        policy.to_str().unwrap(),
    ]);
    let size = std::fs::metadata(&policy).unwrap().len();
    assert_eq!(exported["bytes"], size);
    assert!(size < std::fs::metadata(&checkpoint).unwrap().len() / 2);
    assert_eq!(exported["about"]["updates"], 3);
    assert_eq!(exported["about"]["fresh"]["region"], "training");
    assert_eq!(exported["about"]["holdout"]["region"], "holdout");
    assert_eq!(exported["about"]["fresh"]["episodes_per_task"], 2);
    let of = |file: &std::path::Path| {
        json(&[
            "eval",
            "--checkpoint",
            file.to_str().unwrap(),
            "--episodes",
            "2",
        ])
    };
    let from_policy = of(&policy);
    assert_eq!(from_policy, of(&checkpoint));
    assert_eq!(
        from_policy["mean_success"],
        exported["about"]["fresh"]["mean_success"]
    );
    let output = bad_input(&[
        "export-policy",
        "--checkpoint",
        eval_out.to_str().unwrap(),
        "--out",
        policy.to_str().unwrap(),
    ]);
    assert!(
        stderr(&output).contains("neither `SIAMSCKP` nor `SIAMSPOL`"),
        "{}",
        stderr(&output)
    );

    // Regression: a huge --episodes panicked ("capacity overflow"); 0 was named `eval.episodes`.
    let path = checkpoint.to_str().unwrap();
    for (episodes, says) in [
        ("18446744073709551615", "--episodes must be at most 10000"),
        ("0", "--episodes must be at least 1"),
    ] {
        let output = bad_input(&["eval", "--checkpoint", path, "--episodes", episodes]);
        assert!(stderr(&output).contains(says), "{}", stderr(&output));
    }

    // An evaluation of two tasks is not the run's Table 1 evaluation: skipped, with why.
    let output = siams(&["table", "--runs", dir.join("runs").to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("not each of the nav1 curriculum's 64 once"),
        "{}",
        stderr(&output)
    );
    // Every curriculum task once is.
    let report = json(&[
        "eval",
        "--checkpoint",
        path,
        "--episodes",
        "1",
        "--out",
        eval_out.to_str().unwrap(),
    ]);
    assert_eq!(report["tasks"].as_array().unwrap().len(), 64);

    // A folder with a run's files but no config is named, not silently skipped.
    let orphan = dir.join("runs").join("orphan");
    std::fs::create_dir_all(&orphan).unwrap();
    std::fs::copy(&eval_out, orphan.join("eval.json")).unwrap();
    let output = siams(&["table", "--runs", dir.join("runs").to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("orphan: it holds eval.json but no config.json"),
        "{}",
        stderr(&output)
    );
    std::fs::remove_dir_all(&orphan).unwrap();
    // One run's own folder is a table of that run.
    let one = json(&["table", "--runs", &out, "--json"]);
    assert_eq!(one["rows"][0]["cells"]["nav1"]["training"]["n"], 1);
    // Regression: an evaluation claiming a success of 5.0 made a table.
    let lying = dir.join("lying");
    std::fs::create_dir_all(&lying).unwrap();
    std::fs::copy(run.join("config.json"), lying.join("config.json")).unwrap();
    let mut claim: Value =
        serde_json::from_str(&std::fs::read_to_string(&eval_out).unwrap()).unwrap();
    claim["mean_success"] = json!(5.0);
    std::fs::write(lying.join("eval.json"), claim.to_string()).unwrap();
    let output = siams(&["table", "--runs", lying.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("mean_success 5 is not a success rate in [0, 1]"),
        "{}",
        stderr(&output)
    );

    let output = siams(&["table", "--runs", dir.join("runs").to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    // One run: one row; its evaluation is the nav1 cell (no held-out evaluation yet).
    let table = stdout(&output);
    assert!(table.starts_with("| method | nav1 |\n"), "{table}");
    let mean = report["mean_success"].as_f64().unwrap();
    assert!(
        table.contains(&format!("| siams | {mean:.2} ± 0.00 (n=1) |")),
        "{table}"
    );
    let v = json(&[
        "table",
        "--runs",
        dir.join("runs").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["rows"][0]["cells"]["nav1"]["training"]["n"], 1);

    // A corrupt checkpoint is an error that says so.
    let corrupt = dir.join("corrupt.bin");
    std::fs::write(&corrupt, b"not a checkpoint").unwrap();
    let output = bad_input(&["eval", "--checkpoint", corrupt.to_str().unwrap()]);
    assert!(
        stderr(&output).contains("corrupt.bin"),
        "{}",
        stderr(&output)
    );
    bad_input(&[
        "train",
        "--scenario",
        "nav9",
        "--out",
        run.to_str().unwrap(),
    ]);
    let output = bad_input(&["train", "--obs", "features", "--out", run.to_str().unwrap()]);
    assert!(
        stderr(&output).contains("was removed"),
        "{}",
        stderr(&output)
    );

    // Regression: a learning rate of 1e6 turned every loss NaN and the run exited 0.
    let wild = dir.join("wild.json");
    std::fs::write(
        &wild,
        TINY_CONFIG.replace("\"epochs\": 1", "\"epochs\": 1, \"lr\": 1e6"),
    )
    .unwrap();
    let diverged = dir.join("diverged");
    let output = siams(&[
        "train",
        "--obs",
        "state",
        "--steps",
        "6400",
        "--quiet",
        "--config",
        wild.to_str().unwrap(),
        "--out",
        diverged.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    assert!(
        stderr(&output).contains("training diverged at update"),
        "{}",
        stderr(&output)
    );
    let metrics = std::fs::read_to_string(diverged.join("metrics.jsonl")).unwrap_or_default();
    for line in metrics.lines() {
        let line: Value = serde_json::from_str(line).unwrap();
        assert!(line["policy_loss"].is_number(), "a NaN was logged: {line}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Regression: clap's defaults used to overwrite the config file's method, curriculum,
/// observation, seed, threads and step budget even when no flag was given.
#[test]
fn train_keeps_the_config_files_values_unless_a_flag_is_given() {
    let dir = std::env::temp_dir().join(format!("siams-config-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("naive.json");
    std::fs::write(
        &config,
        r#"{"obs": "state", "seed": 42, "method": "naive", "curriculum": "none",
            "total_steps": 64, "scenario": "nav2",
            "ppo": {"envs": 2, "steps": 32, "epochs": 1, "minibatch_size": 32},
            "test": {"every_updates": 0}}"#,
    )
    .unwrap();
    let written = |run: &std::path::Path| -> Value {
        serde_json::from_str(&std::fs::read_to_string(run.join("config.json")).unwrap()).unwrap()
    };
    let run = dir.join("from-file");
    let v = json(&[
        "train",
        "--quiet",
        "--config",
        config.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(v["env_steps"], 64);
    let c = written(&run);
    assert_eq!(
        (
            &c["obs"],
            &c["seed"],
            &c["method"],
            &c["curriculum"],
            &c["scenario"]
        ),
        (
            &json!("state"),
            &json!(42),
            &json!("naive"),
            &json!("none"),
            &json!("nav2")
        )
    );
    // A flag given wins over the file.
    let run = dir.join("flag");
    json(&[
        "train",
        "--quiet",
        "--config",
        config.to_str().unwrap(),
        "--seed",
        "7",
        "--method",
        "siams",
        "--out",
        run.to_str().unwrap(),
    ]);
    let c = written(&run);
    assert_eq!((&c["seed"], &c["method"]), (&json!(7), &json!("siams")));
    assert_eq!(c["curriculum"], "none", "the file's value stays");
    // A misspelt or repeated field deep in the file is refused, naming its path.
    for (text, says) in [
        (
            r#"{"ppo": {"envs": 2, "epoch": 1}}"#,
            "at ppo.epoch: unknown field `epoch`",
        ),
        (
            r#"{"test": {"every_updates": 1, "every_updates": 2}}"#,
            "at test: duplicate field `every_updates`",
        ),
        (
            r#"{"holdout": {"area_theta_deg": {"min": -90, "max": 0, "maxx": 3}}}"#,
            "at holdout.area_theta_deg.maxx: unknown field `maxx`",
        ),
    ] {
        std::fs::write(&config, text).unwrap();
        let output = bad_input(&[
            "train",
            "--quiet",
            "--config",
            config.to_str().unwrap(),
            "--out",
            dir.join("refused").to_str().unwrap(),
        ]);
        assert!(
            stderr(&output).contains(says),
            "{text}: {}",
            stderr(&output)
        );
        assert!(!dir.join("refused").exists(), "{text}: nothing is written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Regression: a fresh run appended to the metrics a run killed before its first checkpoint
/// left, and two runs could train into one folder at once.
#[test]
fn a_run_folder_is_locked_and_leftovers_are_refused() {
    let dir = std::env::temp_dir().join(format!("siams-lock-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let train = |out: &std::path::Path| {
        bad_input(&[
            "train",
            "--obs",
            "state",
            "--steps",
            "64",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let stale = dir.join("stale");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("metrics.jsonl"), "{\"update\":1}\n").unwrap();
    let output = train(&stale);
    assert!(
        stderr(&output).contains("metrics.jsonl"),
        "{}",
        stderr(&output)
    );
    assert_eq!(
        std::fs::read_to_string(stale.join("metrics.jsonl")).unwrap(),
        "{\"update\":1}\n",
        "nothing is changed"
    );
    let busy = dir.join("busy");
    std::fs::create_dir_all(&busy).unwrap();
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(busy.join(".lock"))
        .unwrap();
    lock.lock().unwrap();
    let output = train(&busy);
    assert!(stderr(&output).contains("in use"), "{}", stderr(&output));
    assert!(!busy.join("config.json").exists());
    drop(lock);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn env_obs_shows_a_state_that_no_spec_changes() {
    let obs = |specs: &[&str]| {
        let mut args = vec!["env", "obs", "--scenario", "nav1", "--seed", "5"];
        args.extend(["--formula", "F check_letter_left"]);
        for spec in specs {
            args.extend(["--spec", spec]);
        }
        json(&args)
    };
    let a = obs(&["check_letter_left=1.5,-40,1"]);
    let b = obs(&["check_letter_left=3.5,50,1"]);
    assert_eq!(a["next_symbol"], "check_letter_left");
    assert_eq!(a["state"].as_array().unwrap().len(), 24);
    assert_eq!(a["state"], b["state"], "the state holds no spec");
    assert_ne!(
        a["next_spec"], b["next_spec"],
        "the spec reaches the spec encoder"
    );
    assert_eq!(a["specs"]["check_letter_left"]["theta_deg"], -40.0);
    // Another start pose gives another state.
    let other = json(&["env", "obs", "--scenario", "nav1", "--seed", "6"]);
    assert_ne!(a["state"], other["state"]);
    let arm = json(&["env", "obs", "--scenario", "arm", "--obs", "pixels"]);
    assert!(arm["checksum"].as_str().is_some_and(|c| c.len() == 16));
    let output = bad_input(&["env", "obs", "--spec", "check_letter_left=1,2"]);
    assert!(stderr(&output).contains("3 values"), "{}", stderr(&output));
    bad_input(&["env", "obs", "--obs", "features"]);
}

/// `--device`'s probe, which the GPU devices run in a child process, passes on the CPU.
#[test]
fn the_device_probe_subcommand_passes_on_the_cpu() {
    let output = siams(&["probe-device", "cpu"]);
    assert!(output.status.success(), "{}", stderr(&output));
}

/// Without the `gpu` feature a GPU device is refused with the build command, before anything
/// is written.
#[cfg(not(feature = "gpu"))]
#[test]
fn a_gpu_device_without_the_gpu_feature_says_how_to_build_it() {
    let out = std::env::temp_dir().join(format!("siams-no-gpu-{}", std::process::id()));
    let out_s = out.to_str().unwrap();
    for args in [
        vec![
            "train", "--obs", "state", "--steps", "16", "--out", out_s, "--device", "wgpu",
        ],
        vec![
            "eval",
            "--checkpoint",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../web/policies/nav1.bin"),
            "--device",
            "vulkan",
        ],
        vec![
            "bench",
            "train",
            "--seconds",
            "0.01",
            "--device",
            "lavapipe",
        ],
        vec!["probe-device", "wgpu"],
    ] {
        let output = bad_input(&args);
        assert!(
            stderr(&output).contains("--features gpu"),
            "{args:?}: {}",
            stderr(&output)
        );
    }
    assert!(!out.join("checkpoint.bin").exists());
    let _ = std::fs::remove_dir_all(&out);
}

/// Regressions: `export-policy --out` and `eval --out` at the checkpoint they read overwrote
/// it; `--out` on a symbolic link replaced the link, on a FIFO or device replaced the node
/// with a file; `eval --out DIR` ran the whole evaluation, then failed. Each is now refused
/// before any work, and the file there is untouched.
#[test]
fn out_never_writes_over_an_input_a_link_a_node_or_a_folder() {
    let dir = std::env::temp_dir().join(format!("siams-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("tiny.json");
    std::fs::write(&config, TINY_CONFIG).unwrap();
    let run = dir.join("run");
    let (config_path, run_path) = (config.display().to_string(), run.display().to_string());
    json(&[
        "train",
        "--obs",
        "state",
        "--steps",
        "64",
        "--quiet",
        "--config",
        &config_path,
        "--out",
        &run_path,
    ]);
    let checkpoint = run.join("checkpoint.bin");
    let ckpt = checkpoint.to_str().unwrap();
    let original = std::fs::read(&checkpoint).unwrap();

    let target = dir.join("target.json");
    std::fs::write(&target, "kept").unwrap();
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let fifo = dir.join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    // The checkpoint by another spelling is the same file.
    let same = run.join(".").join("checkpoint.bin");
    for (out, says) in [
        (checkpoint.clone(), "is the file this command reads"),
        (same, "is the file this command reads"),
        (link.clone(), "is a symbolic link"),
        (fifo.clone(), "is a device, FIFO or socket"),
        (run.clone(), "is a folder"),
        (dir.join("nowhere").join("eval.json"), "does not exist"),
    ] {
        let out = out.display().to_string();
        for args in [
            vec![
                "eval",
                "--checkpoint",
                ckpt,
                "--episodes",
                "1",
                "--out",
                &out,
            ],
            vec![
                "export-policy",
                "--checkpoint",
                ckpt,
                "--episodes",
                "1",
                "--out",
                &out,
            ],
        ] {
            let output = bad_input(&args);
            assert!(
                stderr(&output).contains(says),
                "{args:?}: {}",
                stderr(&output)
            );
            assert!(stdout(&output).is_empty(), "no evaluation ran: {args:?}");
        }
    }
    let render = bad_input(&["env", "render", "--out", link.to_str().unwrap()]);
    assert!(
        stderr(&render).contains("is a symbolic link"),
        "{}",
        stderr(&render)
    );
    let plot = bad_input(&[
        "plot",
        "--runs",
        &run_path,
        "--out",
        target.to_str().unwrap(),
    ]);
    assert!(
        stderr(&plot).contains("is not a folder"),
        "{}",
        stderr(&plot)
    );
    let embed = bad_input(&[
        "embed",
        "--checkpoint",
        ckpt,
        "--out",
        target.to_str().unwrap(),
    ]);
    assert!(
        stderr(&embed).contains("is not a folder"),
        "{}",
        stderr(&embed)
    );

    assert_eq!(std::fs::read(&checkpoint).unwrap(), original);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "kept");
    assert!(
        !std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_file()
    );
    // A regular file is replaced as before.
    json(&[
        "eval",
        "--checkpoint",
        ckpt,
        "--episodes",
        "1",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .contains("mean_success")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn value_map_draws_the_critic_over_the_floor_and_writes_the_fixture_map() {
    let dir = std::env::temp_dir().join(format!("siams-value-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, map) = (dir.join("map.png"), dir.join("map.json"));
    let nav1 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../web/policies/nav1.bin");
    let line = json(&[
        "value-map",
        "--checkpoint",
        nav1,
        "--formula",
        "F check_letter_left",
        "--spec",
        "check_letter_left=3,-45,1",
        "--cells",
        "20",
        "--out",
        png.to_str().unwrap(),
        "--json",
        map.to_str().unwrap(),
    ]);
    assert_eq!(line["scenario"], "nav1");
    assert_eq!(
        (line["columns"].as_u64(), line["headings"].as_u64()),
        (Some(20), Some(12))
    );
    let (w, h, _) = read_png(&png);
    assert!(w >= 400 && h >= 300, "{w}×{h}");
    // The page's fixture is this command's map: regenerate it with the fixture's own command
    // when the policy or the computation changes.
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&map).unwrap()).unwrap();
    let fixture: Value = serde_json::from_str(include_str!(
        "../../../tests/browser/fixtures/value-map-nav1.json"
    ))
    .unwrap();
    let (got, want) = (
        written["cells"].as_array().unwrap(),
        fixture["map"]["cells"].as_array().unwrap(),
    );
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        match (g["value"].as_f64(), w["value"].as_f64()) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-5, "{g} vs {w}"),
            (a, b) => assert_eq!(a.is_some(), b.is_some(), "{g} vs {w}"),
        }
    }
    let svg = dir.join("map.svg");
    json(&[
        "value-map",
        "--checkpoint",
        nav1,
        "--formula",
        "F reach_redbox",
        "--cells",
        "4",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("value of F reach_redbox")
    );
    let jpg = dir.join("map.jpg");
    let (png, jpg) = (png.to_str().unwrap(), jpg.to_str().unwrap());
    for (args, says) in [
        (
            ["F check_letter_left", "--cells", "0", "--out", png],
            "--cells: value map: 0 columns",
        ),
        (
            ["F check_letter_left", "--cells", "3", "--out", jpg],
            "a .png or .svg file",
        ),
        (["F nowhere", "--cells", "3", "--out", png], "`nowhere`"),
    ] {
        let mut all = vec!["value-map", "--checkpoint", nav1, "--formula"];
        all.extend(args);
        let err = bad_input(&all);
        assert!(stderr(&err).contains(says), "{all:?}: {}", stderr(&err));
    }
    let missing = bad_input(&[
        "value-map",
        "--checkpoint",
        "/nonexistent.bin",
        "--formula",
        "F a",
        "--out",
        png,
    ]);
    assert!(stderr(&missing).contains("/nonexistent.bin"));
    std::fs::remove_dir_all(&dir).ok();
}
