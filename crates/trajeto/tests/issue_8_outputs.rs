//! Issue 8, outputs: a file is never overwritten by its own output, devices, FIFOs and links
//! are written in place, a set of outputs is written whole or not at all, temporaries of a
//! killed writer are cleaned, and the legacy files keep the thesis's six columns.

mod common;

use std::path::Path;

use common::{assert_fails_with, assert_usage_error, example, files_in, run_in, stderr, stdout};

const KRAFT_TASK: &str = "robot = \"kraft\"\nstart_deg = [0, 60, -100, 40, 0, 0]\n\n[[segment]]\nto = [700.0, -48.06, 600.0, 90, 0, 0]\npath = \"linear\"\n";

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).expect("the file")
}

#[test]
fn an_output_that_would_overwrite_an_input_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.toml"), KRAFT_TASK).unwrap();
    std::fs::copy(example("cells/thesis/PAINEL_1.DEF"), d.join("p.def")).unwrap();
    assert!(run_in(d, &["plan", "t.toml", "-o", "v.ref"], "").status.success());
    let before: Vec<Vec<u8>> = ["t.toml", "p.def", "v.ref"].iter().map(|f| read(&d.join(f))).collect();
    let cases: [(&[&str], &[&str]); 5] = [
        (&["plan", "t.toml", "-o", "t.toml"], &["t.toml", "the trajectory would overwrite the task"]),
        (&["plan", "t.toml", "-o", "./sub/../t.toml"], &["would overwrite the task"]),
        (&["plan", "t.toml", "-o", "same.out", "--report", "same.out"], &["the report would overwrite the trajectory"]),
        (&["scene", "compile", "p.def", "-o", "p.def"], &["the compiled cell would overwrite the input"]),
        (&["spatial", "v.ref", "-o", "v.ref"], &["the spatial trace would overwrite the trajectory"]),
    ];
    std::fs::create_dir(d.join("sub")).unwrap();
    for (args, pieces) in cases {
        let o = run_in(d, args, "");
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_fails_with(&o, pieces);
        assert_eq!(stdout(&o), "", "{args:?}: no work was done");
    }
    let after: Vec<Vec<u8>> = ["t.toml", "p.def", "v.ref"].iter().map(|f| read(&d.join(f))).collect();
    assert_eq!(before, after);
    assert!(!d.join("same.out").exists());
    assert!(run_in(d, &["info", "v.ref"], "").status.success());
}

#[cfg(unix)]
#[test]
fn devices_fifos_and_links_are_written_in_place_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.toml"), KRAFT_TASK).unwrap();
    let o = run_in(d, &["plan", "t.toml", "-o", "/dev/null", "--report", "/dev/null"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    #[cfg(target_os = "linux")]
    {
        let o = run_in(d, &["plan", "t.toml", "-o", "/dev/full"], "");
        assert_fails_with(&o, &["/dev/full: cannot write", "No space left on device"]);
        assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device(), "/dev/full is still a device");
    }
    // A FIFO gets the trajectory and stays a FIFO.
    let fifo = d.join("out.fifo");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = run_in(d, &["plan", "t.toml", "-o", "out.fifo"], "");
    if !o.status.success() {
        std::fs::write(&fifo, "").unwrap(); // lets the reader go
        panic!("{}", stderr(&o));
    }
    assert!(reader.join().unwrap().starts_with("---   TRAJETORIA   ---\n"));
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    // A link to a file: the file is replaced, the link kept.
    std::fs::write(d.join("target.ref"), "old").unwrap();
    std::os::unix::fs::symlink("target.ref", d.join("link.ref")).unwrap();
    assert!(run_in(d, &["plan", "t.toml", "-o", "link.ref"], "").status.success());
    assert!(std::fs::symlink_metadata(d.join("link.ref")).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(d.join("target.ref")).unwrap().starts_with("---   TRAJETORIA"));
}

#[test]
fn a_set_of_outputs_is_written_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.toml"), KRAFT_TASK).unwrap();
    std::fs::write(d.join("q.ref"), "old trajectory").unwrap();
    std::fs::write(d.join("q.json"), "old report").unwrap();
    let o = run_in(d, &["plan", "t.toml", "-o", "q.ref", "--esp", "nodir/q.esp", "--report", "q.json"], "");
    assert_fails_with(&o, &["nodir/q.esp", "no such directory"]);
    assert_eq!(stdout(&o), "", "refused before planning");
    assert_eq!(std::fs::read_to_string(d.join("q.ref")).unwrap(), "old trajectory");
    assert_eq!(std::fs::read_to_string(d.join("q.json")).unwrap(), "old report");
    assert_eq!(files_in(d), ["q.json", "q.ref", "t.toml"], "no temporary left");
}

/// Issue 17: a report on a full device left the trajectory and the trace replaced; devices
/// are now written before any file is renamed (the rename that fails late, as over a
/// `chattr +i` file, is `trajeto-io`'s unit test).
#[cfg(target_os = "linux")]
#[test]
fn a_set_whose_last_member_fails_late_is_put_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.toml"), KRAFT_TASK).unwrap();
    std::fs::write(d.join("q.ref"), "old trajectory").unwrap();
    std::fs::write(d.join("q.esp"), "old trace").unwrap();
    let o = run_in(d, &["plan", "t.toml", "-o", "q.ref", "--esp", "q.esp", "--report", "/dev/full"], "");
    assert_fails_with(&o, &["/dev/full: cannot write", "No space left on device"]);
    assert_eq!(std::fs::read_to_string(d.join("q.ref")).unwrap(), "old trajectory");
    assert_eq!(std::fs::read_to_string(d.join("q.esp")).unwrap(), "old trace");
    assert_eq!(files_in(d), ["q.esp", "q.ref", "t.toml"], "no temporary left");
}

#[cfg(target_os = "linux")]
#[test]
fn a_temporary_left_by_a_killed_writer_is_removed_at_the_next_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.toml"), KRAFT_TASK).unwrap();
    // What a writer killed mid-write leaves: its pid (above Linux's pid_max, so dead) in the
    // name. A file of another program, or of a live writer, is left alone.
    let stale = ".pin.ref.trajeto-4194304-XyZabc.tmp";
    let live = format!(".other.ref.trajeto-{}-XyZabc.tmp", std::process::id());
    for name in [stale, live.as_str(), ".pin.ref.tmp"] {
        std::fs::write(d.join(name), vec![b'7'; 1 << 16]).unwrap();
    }
    assert!(run_in(d, &["plan", "t.toml", "-o", "new.ref"], "").status.success());
    let left = files_in(d);
    assert!(!left.contains(&stale.to_string()), "{left:?}");
    assert!(left.contains(&live) && left.contains(&".pin.ref.tmp".to_string()), "{left:?}");
    assert!(left.iter().filter(|n| n.contains(".trajeto-")).all(|n| *n == live), "{left:?}");
}

#[cfg(target_os = "linux")]
#[test]
fn an_unwritable_output_is_reported_once_under_its_own_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.toml"), KRAFT_TASK).unwrap();
    // sysfs refuses new files even to root; a file is not a directory.
    for (output, cause) in [("/sys/x.ref", "Permission denied"), ("t.toml/x.ref", "Not a directory")] {
        let o = run_in(d, &["plan", "t.toml", "-o", output], "");
        assert_fails_with(&o, &[output, cause]);
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert_eq!(err.matches(output).count(), 1, "{err}");
        assert!(!err.contains(".tmp") && !err.contains(".trajeto-"), "{err}");
    }
}

#[test]
fn scene_render_refuses_an_image_it_cannot_write() {
    let dir = tempfile::tempdir().unwrap();
    let cell = example("cells/simulation3.toml");
    for name in ["cell.png", "cell.PNG", "cell"] {
        assert_usage_error(
            &run_in(dir.path(), &["scene", "render", cell.to_str().unwrap(), "-o", name], ""),
            &[name, ".svg"],
        );
    }
    assert!(files_in(dir.path()).is_empty());
    assert!(run_in(dir.path(), &["scene", "render", cell.to_str().unwrap(), "-o", "cell.SVG"], "").status.success());
}

/// The points a C reader gets from a `.ref`: the 13 header lines skipped, then
/// `while (fscanf(f, "%lf %lf %lf %lf %lf %lf", …) == 6)`, which stops at the first token that
/// is not a number.
fn fscanf_points(text: &str) -> usize {
    let body: Vec<&str> = text.lines().skip(13).collect();
    let mut numbers = body.iter().flat_map(|l| l.split_whitespace()).map(|t| t.parse::<f64>());
    let mut points = 0;
    while (0..6).all(|_| matches!(numbers.next(), Some(Ok(_)))) {
        points += 1;
    }
    points
}

#[test]
fn legacy_files_have_six_columns_unless_marks_are_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let task = example("chapter8/pin_insertion.toml");
    let o =
        run_in(d, &["plan", task.to_str().unwrap(), "-o", "pin.ref", "--esp", "pin.esp", "--report", "pin.json"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("pin.json")).unwrap()).unwrap();
    let points = report["points"].as_u64().unwrap() as usize;
    assert!(report["segments"].as_array().unwrap().iter().any(|s| !s["collisions"].as_array().unwrap().is_empty()));
    for file in ["pin.ref", "pin.esp"] {
        let text = std::fs::read_to_string(d.join(file)).unwrap();
        assert!(!text.contains('*'), "{file} has no marks");
        assert!(text.lines().skip(13).all(|l| l.split_whitespace().count() == 6), "{file}: six columns");
    }
    assert_eq!(fscanf_points(&std::fs::read_to_string(d.join("pin.ref")).unwrap()), points);
    // `--mark` is the extension: colliding rows end with ` *`, where a six-number reader stops.
    let o = run_in(d, &["plan", task.to_str().unwrap(), "-o", "marked.ref", "--mark"], "");
    assert!(o.status.success());
    let marked = std::fs::read_to_string(d.join("marked.ref")).unwrap();
    let flagged = marked.lines().filter(|l| l.ends_with(" *")).count();
    assert!(flagged > 0 && fscanf_points(&marked) < points, "{flagged} flagged");
    let info: serde_json::Value =
        serde_json::from_str(stdout(&run_in(d, &["info", "marked.ref", "--json"], "")).trim()).unwrap();
    assert_eq!(info["colliding_points"].as_u64().unwrap() as usize, flagged);
}
