//! Golden tests of the legacy `.ref` / `.esp` layout (Annex XI): committed files read and
//! write back byte for byte, and whatever is written reads back as itself.

use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::Robot;
use trajeto_plan::timing::JointLimits;
use trajeto_plan::trajectory::{Header, RefStyle, SpatialTrace, Trajectory, TrajectoryInfo};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// The `.ref` text with the colliding marks, which legacy files do not have (so it is also
/// their text).
fn ref_bytes(t: &Trajectory) -> Vec<u8> {
    let mut out = Vec::new();
    t.ref_file(Path::new("<memory>"), RefStyle::Marked).expect("valid").write(&mut out).expect("write");
    out
}

fn esp_bytes(t: &SpatialTrace) -> Vec<u8> {
    let mut out = Vec::new();
    t.esp_file(Path::new("<memory>"), RefStyle::Marked).expect("valid").write(&mut out).expect("write");
    out
}

#[test]
fn annex_xi_ref_reads_and_writes_back_byte_for_byte() {
    let path = data("annex_xi.ref");
    let t = Trajectory::read_ref(&path).unwrap();
    assert_eq!(t.header.name.as_deref(), Some("pppppppp"));
    assert_eq!(t.header.previous.as_deref(), Some("PXYZ0000"));
    assert_eq!(t.header.panel, None);
    assert!(!t.header.incomplete);
    assert_eq!(t.len(), 4);
    assert_eq!(t.points_deg()[2], [-0.1170, 0.0297, 0.0993, -38.7493, -0.0386, 38.9755]);
    assert_eq!(t.colliding(), [false; 4]);
    assert_eq!(ref_bytes(&t), std::fs::read(&path).unwrap());
}

#[test]
fn annex_xi_esp_reads_and_writes_back_byte_for_byte() {
    let path = data("annex_xi.esp");
    let t = SpatialTrace::read_esp(&path).unwrap();
    assert_eq!(t.points_mm()[1], [500.9004, -0.5010, 1494.8695]);
    assert_eq!(esp_bytes(&t), std::fs::read(&path).unwrap());
}

#[test]
fn colliding_marks_and_the_incomplete_name_round_trip() {
    let path = data("flagged.ref");
    let t = Trajectory::read_ref(&path).unwrap();
    assert_eq!(t.header.name.as_deref(), Some("pino03"));
    assert!(t.header.incomplete);
    assert_eq!(t.header.positioning_correction.as_deref(), Some("rta_cell.cor"));
    assert_eq!(t.header.tool.as_deref(), Some("PINO"));
    assert_eq!(t.header.obstacles, None);
    assert_eq!(t.colliding(), [false, true, true, false]);
    // "-0.0000" is negative zero and stays so.
    assert!(t.points_deg()[1][0] == 0.0 && t.points_deg()[1][0].is_sign_negative());
    assert_eq!(ref_bytes(&t), std::fs::read(&path).unwrap());
}

#[test]
fn a_dos_file_with_tabs_reads_like_the_canonical_one() {
    let dos = Trajectory::read_ref(&data("dos_tabs.ref")).unwrap();
    let canonical = Trajectory::read_ref(&data("annex_xi.ref")).unwrap();
    assert_eq!(dos, canonical);
    assert_eq!(ref_bytes(&dos), std::fs::read(data("annex_xi.ref")).unwrap());
}

fn random_trajectory(rng: &mut ChaCha8Rng, len: usize) -> Trajectory {
    let points = (0..len)
        .map(|_| std::array::from_fn(|_| rng.random_range(-400.0..400.0) * 10f64.powi(rng.random_range(-5..1))))
        .collect::<Vec<[f64; 6]>>();
    let colliding = (0..len).map(|_| rng.random_bool(0.1)).collect();
    let mut header = Header::named("rand0001");
    header.previous = Some("prev0001".into());
    header.mobile_base = Some("BASE 2.OBS".into());
    header.incomplete = rng.random_bool(0.5);
    Trajectory::with_colliding(header, points, colliding).expect("one flag per point")
}

#[test]
fn write_read_write_is_byte_identical_and_keeps_four_decimals() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for len in [0, 1, 2, 17, 1000] {
        let t = random_trajectory(&mut rng, len);
        let first = ref_bytes(&t);
        let back = Trajectory::parse_ref(std::str::from_utf8(&first).unwrap(), Path::new("<memory>")).unwrap();
        assert_eq!(ref_bytes(&back), first);
        assert_eq!(back.header, t.header);
        assert_eq!(back.colliding(), t.colliding());
        for (a, b) in t.points_deg().iter().zip(back.points_deg()) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() <= 0.5e-4 + 1e-12, "{x} read back as {y}");
            }
        }
    }
}

#[test]
fn none_is_written_as_nulo_and_the_layout_is_fixed() {
    let mut t = Trajectory::new(Header::default(), vec![[0.0, -0.00001, 12.34565, -1234.5, 100000.0, 1.0]]);
    t.header.incomplete = true;
    let text = String::from_utf8(ref_bytes(&t)).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[2], "nome da trajetoria      : NULO____ [INCOMPLETA]");
    assert_eq!(lines[9], "base movel              : NULO____");
    assert_eq!(lines[12], "R1      R2      R3      R4      R5      R6");
    assert_eq!(lines[13], format!("0.0000  -0.0000 {:<7} -1234.5000 100000.0000 1.0000", format!("{:.4}", 12.34565)));
    assert!(text.ends_with("1.0000\n"));
    let back = Trajectory::parse_ref(&text, Path::new("<memory>")).unwrap();
    assert_eq!(back.header.name, None);
    assert!(back.header.incomplete);
}

/// By default a `.ref` has the thesis's six columns on every row, flagged points or not
/// (a reader that scans six numbers per row reads every point).
#[test]
fn legacy_files_have_six_columns_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plain.ref");
    let t = Trajectory::read_ref(&data("flagged.ref")).unwrap();
    assert!(t.colliding().iter().any(|&c| c));
    t.write_ref(&path, RefStyle::Legacy).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let rows: Vec<&str> = text.lines().skip(13).collect();
    assert_eq!(rows.len(), t.len());
    for row in rows {
        assert_eq!(row.split_ascii_whitespace().count(), 6, "{row}");
        assert!(row.split_ascii_whitespace().all(|v| v.parse::<f64>().is_ok()), "{row}");
    }
}

#[test]
fn files_are_written_whole_and_nothing_is_left_behind() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("copy.ref");
    let t = Trajectory::read_ref(&data("flagged.ref")).unwrap();
    t.write_ref(&path, RefStyle::Marked).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), std::fs::read(data("flagged.ref")).unwrap());
    let esp = dir.path().join("copy.esp");
    SpatialTrace::read_esp(&data("annex_xi.esp")).unwrap().write_esp(&esp, RefStyle::Legacy).unwrap();
    let mut names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    assert_eq!(names, ["copy.esp", "copy.ref"]);
}

/// The Annex XI.2 `.esp` sample is the trace of the Annex XI.1 `.ref` sample by the
/// Manutec's forward kinematics, to the last printed digit.
#[test]
fn the_annex_xi_esp_is_the_trace_of_the_annex_xi_ref() {
    let robot = Robot::builtin("manutec-r3").unwrap();
    let t = Trajectory::read_ref(&data("annex_xi.ref")).unwrap();
    let trace = SpatialTrace::of(&t, &robot);
    assert_eq!(esp_bytes(&trace), std::fs::read(data("annex_xi.esp")).unwrap());
}

#[test]
fn the_spatial_trace_keeps_the_header_and_the_flags() {
    let robot = Robot::builtin("manutec-r3").unwrap();
    let mut t = Trajectory::read_ref(&data("annex_xi.ref")).unwrap();
    t.colliding_mut()[3] = true;
    let trace = SpatialTrace::of(&t, &robot);
    assert_eq!(trace.header, t.header);
    assert_eq!(trace.colliding(), [false, false, false, true]);
    for (p, q) in trace.points_mm().iter().zip(t.points_rad()) {
        assert_eq!(*p, robot.tcp_pose(&q).xyz());
    }
    let text = String::from_utf8(esp_bytes(&trace)).unwrap();
    assert!(text.ends_with("0.0000  0.0000  0.0000 *\n"), "{text}");
}

#[test]
fn info_summarises_the_header_points_ranges_and_duration() {
    let t = Trajectory::read_ref(&data("flagged.ref")).unwrap();
    let robot = Robot::builtin("manutec-r3").unwrap();
    let limits = JointLimits::of(&robot);
    let info = TrajectoryInfo::of(&t, Some(&limits)).unwrap();
    assert_eq!(info.points, 4);
    assert_eq!(info.colliding_points, 2);
    assert_eq!(info.header.name.as_deref(), Some("pino03"));
    assert_eq!(info.ranges[2].min_deg, -135.0);
    assert_eq!(info.ranges[2].max_deg, 100.0001);
    assert_eq!(info.ranges[5].min_deg, -0.0001);
    assert_eq!(info.ranges[5].max_deg, 265.0);
    assert!(info.duration_s.unwrap() > 0.0);
    assert_eq!(TrajectoryInfo::of(&t, None).unwrap().duration_s, None);
    let json = serde_json::to_value(&info).unwrap();
    assert_eq!(json["header"]["panel"], "PAINEL31");
    assert_eq!(json["points"], 4);
}
