//! `ww bench budget` and `ww bench pipeline` as a user runs them: every column they print,
//! checked against how it is made (the stages' sum, the floor over the cores, the machine's
//! CPU a frame).

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::process::Command;

use support::free_ports;

/// `ww ARGS` from the repository's root.
fn ww(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ww")).args(args).current_dir(support::root()).output().expect("ww runs")
}

/// What a run that must succeed printed, and its table's header line.
fn printed(out: &std::process::Output) -> (String, String) {
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    let header = text.lines().find(|l| l.contains("particles")).unwrap_or_else(|| panic!("no header in:\n{text}"));
    (header.to_owned(), text)
}

/// The numbers of `ww bench budget`'s row for `particles`: features, the rounds' columns,
/// tracker, total, p50, p90, floor.
fn budget_row(text: &str, particles: usize) -> Vec<f64> {
    let line = text
        .lines()
        .find(|l| l.split_whitespace().next() == Some(&particles.to_string()))
        .unwrap_or_else(|| panic!("no row for {particles} in:\n{text}"));
    line.split(|c: char| c.is_whitespace() || "()/".contains(c))
        .filter(|s| !s.is_empty())
        .skip(1)
        .map(|s| s.parse().unwrap_or_else(|_| panic!("{s:?} in {line:?}")))
        .collect()
}

#[test]
fn bench_budget_prints_each_stage_and_the_floor_for_each_count() {
    let args = ["bench", "budget", "--scenario", "tai-chi", "--particles", "100,400", "--frames", "14", "--skip", "4"];
    let (header, text) = printed(&ww(&args));
    let columns: Vec<&str> = header.split_whitespace().collect();
    assert_eq!(&columns[..3], ["particles", "features", "root"], "{header}");
    assert!(text.contains("frames 5 to 14"), "{text}");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let mut rounds = Vec::new();
    for n in [100, 400] {
        let row = budget_row(&text, n);
        // features, root, probe, arms, tracker, total, p50, p90, floor.
        assert_eq!(row.len(), 9, "{row:?}");
        assert!(row[..5].iter().all(|&ms| ms > 0.0), "every stage took CPU: {row:?}");
        let sum: f64 = row[..5].iter().sum();
        assert!((sum - row[5]).abs() <= 0.3, "the total is the stages' sum: {row:?}");
        assert!(row[6] <= row[7], "p50 at most p90: {row:?}");
        assert!((row[5] / cores - row[8]).abs() <= 0.1, "the floor is the total over {cores} cores: {row:?}");
        rounds.push(row[1] + row[3]);
    }
    // Four times the particles: the root's and the arms' rounds score four times the parts.
    assert!(rounds[1] > 2.0 * rounds[0], "rounds at 100 and 400 particles: {rounds:?} ms");

    let bad = ww(&["bench", "budget", "--scenario", "tai-chi", "--frames", "10", "--skip", "10"]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--skip 10 leaves none of the 10 frames"), "{err}");
}

#[test]
fn bench_pipeline_prints_the_machines_cpu_a_frame() {
    let [port, rest, ws] = free_ports();
    let (port, rest, ws) = (port.to_string(), format!("127.0.0.1:{rest}"), format!("127.0.0.1:{ws}"));
    let args = ["bench", "pipeline", "--particles", "150", "--seconds", "6", "--scenario", "tai-chi", "--port", &port];
    let (header, text) = printed(&ww(&[&args[..], &["--rest", &rest, "--websocket", &ws]].concat()));
    assert!(header.ends_with("CPU busy   CPU ms a frame"), "{header}");
    let row = text.lines().find(|l| l.split_whitespace().next() == Some("150")).unwrap();
    let v: Vec<&str> = row.split_whitespace().collect();
    // particles frames fps p50 p90 p99 error busy % ms
    let (frames, fps): (f64, f64) = (v[1].parse().unwrap(), v[2].parse().unwrap());
    assert!(frames > 10.0 && fps > 1.0, "{row}");
    assert_eq!(v[8], "%", "{row}");
    let (busy, ms): (f64, f64) = (v[7].parse().unwrap(), v[9].parse().unwrap());
    assert!((1.0..=100.0).contains(&busy), "busy {busy} % in {row}");
    // All cores' busy time a frame: at most the cores' whole time a frame, and some of it.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    assert!(ms > 1.0 && ms <= 1.25 * cores * 1000.0 / fps, "{ms} ms a frame at {fps} fps on {cores} cores: {row}");
    assert!(text.contains("30 fps leaves"), "{text}");
}
