//! Bad trajectory files are reported with the file, the line and what was expected; bad data
//! is refused before a byte is written.

use std::path::Path;

use trajeto_io::FileError;
use trajeto_plan::PlanError;
use trajeto_plan::trajectory::{Header, RefStyle, SpatialTrace, Trajectory, TrajectoryFileError};

const GOOD: &str = "\
---   TRAJETORIA   ---
=====
nome da trajetoria      : pppppppp
trajetoria precedente   : PXYZ0000
correcao posicionamento : NULO____
modulo de atuacao       : NULO____
painel                  : NULO____
arquivo obstaculos      : NULO____
nome da ferramenta      : NULO____
base movel              : NULO____
---   PONTOS   )   ---
=====
R1      R2      R3      R4      R5      R6
0.0000  0.0000  0.0000  0.0000  0.0000  0.0000
-0.0573 0.0149  0.0496  0.0560  -0.0193 0.0560
";

fn parse(text: &str) -> Result<Trajectory, TrajectoryFileError> {
    Trajectory::parse_ref(text, Path::new("bad.ref")).map_err(layout)
}

/// The layout problem behind an error.
fn layout(e: PlanError) -> TrajectoryFileError {
    match e {
        PlanError::TrajectoryFile(e) => e,
        other => panic!("expected a file layout error, got {other:?}"),
    }
}

/// `GOOD` with line `n` (1-based) replaced.
fn with_line(n: usize, line: &str) -> String {
    GOOD.lines().enumerate().map(|(i, l)| if i + 1 == n { line } else { l }).map(|l| format!("{l}\n")).collect()
}

#[test]
fn the_good_text_parses() {
    assert_eq!(parse(GOOD).unwrap().len(), 2);
}

#[test]
fn a_wrong_column_count_names_the_line() {
    let err = parse(&with_line(15, "-0.0573 0.0149  0.0496  0.0560  -0.0193")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::ColumnCount { line: 15, expected: 6, found: 5, .. }), "{err:?}");
    assert_eq!(err.to_string(), "bad.ref:15: 5 values where 6 were expected");
    let err = parse(&with_line(14, "1 2 3 4 5 6 7")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::ColumnCount { line: 14, found: 7, .. }), "{err:?}");
}

#[test]
fn a_short_header_names_the_line_and_what_was_expected() {
    let short: String = GOOD.lines().take(5).map(|l| format!("{l}\n")).collect();
    let err = parse(&short).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Truncated { line: 6, expected: "modulo de atuacao", .. }), "{err:?}");
    assert_eq!(err.to_string(), "bad.ref:6: the file ends where `modulo de atuacao` was expected");
    let err = parse("").unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Truncated { line: 1, .. }), "{err:?}");
    let no_columns: String = GOOD.lines().take(12).map(|l| format!("{l}\n")).collect();
    let err = parse(&no_columns).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Truncated { line: 13, .. }), "{err:?}");
}

#[test]
fn a_wrong_label_names_the_line_and_the_label_expected() {
    let err = parse(&with_line(7, "painel de controle      : NULO____")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Header { line: 7, expected: "painel", .. }), "{err:?}");
    assert_eq!(err.to_string(), "bad.ref:7: expected `painel`, found `painel de controle      : NULO____`");
    let err = parse(&with_line(11, "---   PONTOS   ---")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Header { line: 11, .. }), "{err:?}");
    let err = parse(&with_line(2, "-----")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Header { line: 2, expected: "=====", .. }), "{err:?}");
    let err = parse(&with_line(4, "trajetoria precedente     PXYZ0000")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Header { line: 4, .. }), "{err:?}");
}

#[test]
fn an_esp_is_not_a_ref() {
    let esp = with_line(13, "X       Y       Z       -       -       -");
    let err = parse(&esp).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::Header { line: 13, .. }), "{err:?}");
    assert!(SpatialTrace::parse_esp(&esp, Path::new("a.esp")).is_ok());
    assert!(SpatialTrace::parse_esp(GOOD, Path::new("a.esp")).is_err());
}

#[test]
fn an_empty_value_is_an_error() {
    let err = parse(&with_line(5, "correcao posicionamento :   ")).unwrap_err();
    assert!(
        matches!(err, TrajectoryFileError::MissingValue { line: 5, field: "correcao posicionamento", .. }),
        "{err:?}"
    );
}

#[test]
fn nan_inf_and_garbage_are_errors_naming_line_and_column() {
    for (text, column) in [("NaN", 3), ("inf", 1), ("-infinity", 6)] {
        let mut values = ["0.0000"; 6];
        values[column - 1] = text;
        let err = parse(&with_line(15, &values.join(" "))).unwrap_err();
        assert!(matches!(&err, TrajectoryFileError::NonFinite { line: 15, column: c, .. } if *c == column), "{err:?}");
    }
    let err = parse(&with_line(14, "0.0 0.0 1,5 0.0 0.0 0.0")).unwrap_err();
    assert!(
        matches!(&err, TrajectoryFileError::BadNumber { line: 14, column: 3, text, .. } if text == "1,5"),
        "{err:?}"
    );
    assert_eq!(err.to_string(), "bad.ref:14: column 3: `1,5` is not a number");
    let err = parse(&with_line(14, "0 0 0 0 0 0 x")).unwrap_err();
    assert!(matches!(err, TrajectoryFileError::BadMark { line: 14, .. }), "{err:?}");
}

#[test]
fn a_file_that_is_not_utf8_names_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("latin1.ref");
    // "rotação" in Latin-1 as the name, on line 3.
    let (before, after) = GOOD.split_once("pppppppp").unwrap();
    let bytes = [before.as_bytes(), b"rota\xe7\xe3o", after.as_bytes()].concat();
    std::fs::write(&path, bytes).unwrap();
    let err = Trajectory::read_ref(&path).unwrap_err();
    assert!(matches!(err, PlanError::File(FileError::NotText { line: 3, .. })), "{err:?}");
}

#[test]
fn a_missing_file_is_not_found_naming_it_once() {
    let err = Trajectory::read_ref(Path::new("/no/such/file.ref")).unwrap_err();
    assert!(
        matches!(&err, PlanError::File(FileError::NotFound { path }) if path == Path::new("/no/such/file.ref")),
        "{err:?}"
    );
    assert_eq!(trajeto_io::message_chain(&err), "/no/such/file.ref: no such file");
}

#[test]
fn a_file_that_is_not_a_trajectory_is_not_quoted() {
    let err = parse("root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1\n").unwrap_err();
    assert!(matches!(err, TrajectoryFileError::NotATrajectory { .. }), "{err:?}");
    assert!(!err.to_string().contains("root:x"), "{err}");
}

#[test]
fn unwritable_values_are_refused_and_no_file_is_made() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.ref");
    let mut points = vec![[0.0; 6]; 3];
    points[1][4] = f64::INFINITY;
    let err = layout(Trajectory::new(Header::named("x"), points).write_ref(&path, RefStyle::Legacy).unwrap_err());
    assert!(matches!(err, TrajectoryFileError::NonFiniteValue { point: 2, column: 5, .. }), "{err:?}");

    for (value, reason) in [
        ("two\nlines", "it spans several lines"),
        (" padded", "it starts or ends with blanks"),
        ("", "it is empty (use None for no file)"),
        ("nulo____", "it is the word for no file (use None)"),
        ("name [INCOMPLETA]", "it ends with the incomplete mark (set `incomplete` instead)"),
    ] {
        let err = layout(Trajectory::new(Header::named(value), vec![]).write_ref(&path, RefStyle::Legacy).unwrap_err());
        assert!(
            matches!(&err, TrajectoryFileError::BadHeaderValue { field: "nome da trajetoria", reason: r, .. } if *r == reason),
            "{value:?}: {err:?}"
        );
    }
    let mut header = Header::named("ok");
    header.tool = Some("a\rb".into());
    let err = layout(Trajectory::new(header, vec![]).write_ref(&path, RefStyle::Legacy).unwrap_err());
    assert!(matches!(err, TrajectoryFileError::BadHeaderValue { field: "nome da ferramenta", .. }), "{err:?}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
