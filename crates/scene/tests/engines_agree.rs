//! The thesis's engine against exact geometry: at safety 0 it never reports "free" for
//! primitives that intersect, on seeded random placements of every pair of kinds; and the
//! edge cases that trip such engines.
//!
//! Run with `--nocapture` to see the false-positive rate per pair.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::Pose;
use trajeto_scene::{Engine, Shape, shape_distance_mm, shapes_collide};

const PLACEMENTS: usize = 10_000;

#[derive(Debug, Clone, Copy)]
enum Kind {
    Sphere,
    Cylinder,
    Box,
    Disc,
}

fn random_shape(rng: &mut ChaCha8Rng, kind: Kind) -> Shape {
    let mut size = || rng.random_range(5.0..200.0);
    match kind {
        Kind::Sphere => Shape::Sphere { radius_mm: size() },
        Kind::Cylinder => Shape::Cylinder { radius_mm: size() / 2.0, height_mm: size() },
        Kind::Box => Shape::Box { x_mm: size(), y_mm: size(), z_mm: size() },
        Kind::Disc => Shape::Cylinder { radius_mm: size() / 2.0, height_mm: 0.0 },
    }
}

fn random_rotation(rng: &mut ChaCha8Rng) -> Pose {
    let mut a = || rng.random_range(-180.0..180.0);
    Pose::from_xyz_rpy(0.0, 0.0, 0.0, a(), a() / 2.0, a())
}

/// `a` turned at random about its envelope's centre, and `b` turned at random with its
/// envelope's centre a random distance (up to 1.3 times the sum of the radii) from `a`'s.
fn random_placements(rng: &mut ChaCha8Rng, a: &Shape, b: &Shape) -> (Pose, Pose) {
    let (ea, eb) = (a.envelope(), b.envelope());
    let (ra, rb) = (random_rotation(rng), random_rotation(rng));
    let direction = loop {
        let v = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        if v.norm() > 1e-3 && v.norm() <= 1.0 {
            break v.normalize();
        }
    };
    let centre_b = direction * rng.random_range(0.0..1.3) * (ea.radius_mm + eb.radius_mm);
    let pa = Pose::from_parts(ra.rotation, -(ra.rotation * ea.centre_mm));
    let pb = Pose::from_parts(rb.rotation, centre_b - rb.rotation * eb.centre_mm);
    (pa, pb)
}

#[test]
fn thesis_engine_never_misses_a_contact() {
    let kinds = [Kind::Sphere, Kind::Cylinder, Kind::Box, Kind::Disc];
    let mut report = Vec::new();
    for (i, &a) in kinds.iter().enumerate() {
        for (j, &b) in kinds.iter().enumerate().skip(i) {
            let mut rng = ChaCha8Rng::seed_from_u64(42 + (i * 4 + j) as u64);
            let (mut intersecting, mut apart, mut false_positives) = (0, 0, 0);
            for n in 0..PLACEMENTS {
                let (sa, sb) = (random_shape(&mut rng, a), random_shape(&mut rng, b));
                let (pa, pb) = random_placements(&mut rng, &sa, &sb);
                let exact = shape_distance_mm(&sa, &pa, &sb, &pb);
                let thesis = shapes_collide(&sa, &pa, &sb, &pb, 0.0, Engine::Thesis);
                if exact <= 0.0 {
                    intersecting += 1;
                    assert!(
                        thesis,
                        "{a:?}–{b:?} #{n}: thesis says free, exact intersects\n{sa:?} {pa:?}\n{sb:?} {pb:?}"
                    );
                } else {
                    apart += 1;
                    false_positives += usize::from(thesis);
                }
            }
            assert!(intersecting > PLACEMENTS / 10 && apart > PLACEMENTS / 10, "{a:?}–{b:?}: {intersecting} / {apart}");
            report.push(format!(
                "{:>8}–{:<8} intersecting {intersecting:>5}  apart {apart:>5}  false positives {false_positives:>5} ({:.1} % of apart)",
                format!("{a:?}"),
                format!("{b:?}"),
                100.0 * false_positives as f64 / apart as f64
            ));
        }
    }
    println!("thesis engine vs exact, {PLACEMENTS} placements per pair, safety 0:\n{}", report.join("\n"));
}

fn both(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> (bool, f64) {
    (shapes_collide(a, pa, b, pb, 0.0, Engine::Thesis), shape_distance_mm(a, pa, b, pb))
}

#[test]
fn touching_spheres_are_in_contact() {
    let s = Shape::Sphere { radius_mm: 10.0 };
    let (thesis, d) = both(&s, &Pose::IDENTITY, &s, &Pose::from_translation(20.0, 0.0, 0.0));
    assert!(thesis && d.abs() < 1e-9, "{thesis} {d}");
    let (thesis, d) = both(&s, &Pose::IDENTITY, &s, &Pose::from_translation(20.5, 0.0, 0.0));
    assert!(!thesis && (d - 0.5).abs() < 1e-9, "{thesis} {d}");
    assert!(shapes_collide(&s, &Pose::IDENTITY, &s, &Pose::from_translation(20.5, 0.0, 0.0), 0.5, Engine::Thesis));
    assert!(shapes_collide(&s, &Pose::IDENTITY, &s, &Pose::from_translation(20.5, 0.0, 0.0), 0.5, Engine::Exact));
}

#[test]
fn contained_solids_are_in_contact() {
    let big_box = Shape::Box { x_mm: 1000.0, y_mm: 1000.0, z_mm: 1000.0 };
    let small = [
        Shape::Sphere { radius_mm: 5.0 },
        Shape::Cylinder { radius_mm: 5.0, height_mm: 20.0 },
        Shape::Box { x_mm: 3.0, y_mm: 4.0, z_mm: 5.0 },
        Shape::Cylinder { radius_mm: 5.0, height_mm: 0.0 },
    ];
    let inside = Pose::from_xyz_rpy(500.0, 400.0, 600.0, 10.0, 20.0, 30.0);
    for s in small {
        assert_eq!(both(&big_box, &Pose::IDENTITY, &s, &inside), (true, 0.0), "{s:?} in a box");
        let big_cylinder = Shape::Cylinder { radius_mm: 500.0, height_mm: 1000.0 };
        assert_eq!(
            both(&big_cylinder, &Pose::from_translation(500.0, 400.0, 0.0), &s, &inside),
            (true, 0.0),
            "{s:?} in a cylinder"
        );
    }
}

#[test]
fn parallel_and_coaxial_cylinders() {
    let c = Shape::Cylinder { radius_mm: 10.0, height_mm: 100.0 };
    // Side by side, 1 mm apart and 1 mm into each other.
    let (_, d) = both(&c, &Pose::IDENTITY, &c, &Pose::from_translation(21.0, 0.0, 0.0));
    assert!((d - 1.0).abs() < 1e-9, "{d}");
    assert_eq!(both(&c, &Pose::IDENTITY, &c, &Pose::from_translation(19.0, 0.0, 30.0)), (true, 0.0));
    // On one axis, end to end with a gap of 1, then overlapping by 1.
    let (_, d) = both(&c, &Pose::IDENTITY, &c, &Pose::from_translation(0.0, 0.0, 101.0));
    assert!((d - 1.0).abs() < 1e-9, "{d}");
    assert_eq!(both(&c, &Pose::IDENTITY, &c, &Pose::from_translation(0.0, 0.0, 99.0)), (true, 0.0));
    // Coaxial and apart by far more than the cover's margin.
    assert!(!both(&c, &Pose::IDENTITY, &c, &Pose::from_translation(0.0, 0.0, 120.0)).0);
    // Crossed at right angles, just touching.
    let crossed = Pose::from_xyz_rpy(0.0, 0.0, 50.0, 90.0, 0.0, 0.0).compose(&Pose::from_translation(20.0, 0.0, -50.0));
    let (thesis, d) = both(&c, &Pose::IDENTITY, &c, &crossed);
    assert!(thesis && d.abs() < 1e-9, "{thesis} {d}");
}

#[test]
fn zero_height_discs() {
    let disc = Shape::Cylinder { radius_mm: 15.0, height_mm: 0.0 };
    // Coplanar, overlapping and apart.
    assert_eq!(both(&disc, &Pose::IDENTITY, &disc, &Pose::from_translation(29.0, 0.0, 0.0)), (true, 0.0));
    let (_, d) = both(&disc, &Pose::IDENTITY, &disc, &Pose::from_translation(31.0, 0.0, 0.0));
    assert!((d - 1.0).abs() < 1e-9, "{d}");
    // Stacked: parallel planes 2 mm apart.
    let (_, d) = both(&disc, &Pose::IDENTITY, &disc, &Pose::from_translation(5.0, 0.0, 2.0));
    assert!((d - 2.0).abs() < 1e-9, "{d}");
    // A needle through a disc.
    let needle = Shape::Cylinder { radius_mm: 0.5, height_mm: 40.0 };
    assert_eq!(both(&disc, &Pose::IDENTITY, &needle, &Pose::from_translation(3.0, 4.0, -20.0)), (true, 0.0));
    // A sphere resting on the face, and a box edge on the rim.
    let ball = Shape::Sphere { radius_mm: 4.0 };
    let (thesis, d) = both(&disc, &Pose::IDENTITY, &ball, &Pose::from_translation(0.0, 0.0, 4.0));
    assert!(thesis && d.abs() < 1e-9);
    let cube = Shape::Box { x_mm: 10.0, y_mm: 10.0, z_mm: 10.0 };
    let (thesis, d) = both(&disc, &Pose::IDENTITY, &cube, &Pose::from_translation(14.0, -5.0, -5.0));
    assert!(thesis && d == 0.0);
    let centre = Vector3::new(0.0, 0.0, 0.0);
    assert_eq!(disc.envelope().centre_mm, centre);
}
