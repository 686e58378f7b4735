//! Edits of whole trajectories (§8.2, Annex VIII.1): join, reduce, delete and insert points.
//! Each returns a new trajectory and leaves its input alone.

use std::path::{Path, PathBuf};

use trajeto_kin::DOF;

use super::{EditError, Trajectory};

/// Concatenates `parts` in order ("Unir traj."), every point kept (a part that starts where
/// the previous one ends repeats that point; the timing gives it no time). The header is the
/// first part's, `trajetoria precedente` included: the joined trajectory takes the first
/// part's place in the cell. It is incomplete if any part is.
pub fn join(parts: &[&Trajectory]) -> Result<Trajectory, EditError> {
    let (first, _) = parts.split_first().ok_or(EditError::NothingToJoin)?;
    let len = parts.iter().map(|p| p.len()).sum();
    let mut points_deg = Vec::with_capacity(len);
    let mut colliding = Vec::with_capacity(len);
    for part in parts {
        points_deg.extend_from_slice(part.points_deg());
        colliding.extend_from_slice(part.colliding());
    }
    let mut header = first.header.clone();
    header.incomplete = parts.iter().any(|p| p.header.incomplete);
    Ok(Trajectory { header, points_deg, colliding })
}

/// How to thin a trajectory out for simulation (the thesis's `…sm.ref`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduction {
    /// `--keep N`: N points evenly spaced by index, the first and the last among them.
    Keep(usize),
    /// `--every K`: points 1, 1 + K, 1 + 2K, … and the last.
    Every(usize),
}

/// Keeps fewer points ("Reduzir"). A kept point is flagged colliding if it or any point
/// dropped since the previous kept point was, so a reduced file never hides a collision.
/// A trajectory already short enough comes back whole.
pub fn reduce(trajectory: &Trajectory, reduction: Reduction) -> Result<Trajectory, EditError> {
    let len = trajectory.len();
    let kept: Vec<usize> = match reduction {
        Reduction::Keep(keep) if keep < 2 => return Err(EditError::KeepTooFew { keep }),
        Reduction::Every(0) => return Err(EditError::ZeroStride),
        Reduction::Keep(keep) if keep >= len => (0..len).collect(),
        // Exact integer spacing: index i·(len − 1)/(keep − 1), rounded to nearest.
        Reduction::Keep(keep) => (0..keep).map(|i| (2 * i * (len - 1) + keep - 1) / (2 * (keep - 1))).collect(),
        Reduction::Every(stride) => {
            let mut kept: Vec<usize> = (0..len).step_by(stride).collect();
            if kept.last().is_some_and(|&k| k + 1 < len) {
                kept.push(len - 1);
            }
            kept
        }
    };
    let colliding = trajectory.colliding();
    let mut previous = None;
    let flags = kept
        .iter()
        .map(|&k| {
            let from = previous.map_or(k, |p: usize| p + 1);
            previous = Some(k);
            colliding[from..=k].iter().any(|&c| c)
        })
        .collect();
    let points_deg = kept.iter().map(|&k| trajectory.points_deg()[k]).collect();
    Ok(Trajectory { header: trajectory.header.clone(), points_deg, colliding: flags })
}

/// Keeps points `first..=last` (1-based, as the plan report numbers them), flags included:
/// one segment of a plan, say.
pub fn keep_range(trajectory: &Trajectory, first: usize, last: usize) -> Result<Trajectory, EditError> {
    let len = trajectory.len();
    if first == 0 || first > last || last > len {
        return Err(EditError::BadRange { first, last, len });
    }
    let range = first - 1..last;
    Ok(Trajectory {
        header: trajectory.header.clone(),
        points_deg: trajectory.points_deg[range.clone()].to_vec(),
        colliding: trajectory.colliding[range].to_vec(),
    })
}

/// The thesis's name for a reduced file: `abc.ref` → `abcsm.ref`.
pub fn simula_path(path: &Path) -> PathBuf {
    let mut name = path.file_stem().unwrap_or_default().to_os_string();
    name.push("sm");
    if let Some(extension) = path.extension() {
        name.push(".");
        name.push(extension);
    }
    path.with_file_name(name)
}

/// Removes point `number` (1-based, "Destruir ponto").
pub fn delete_point(trajectory: &Trajectory, number: usize) -> Result<Trajectory, EditError> {
    let len = trajectory.len();
    if number == 0 || number > len {
        return Err(EditError::NoSuchPoint { number, len });
    }
    let mut edited = trajectory.clone();
    edited.points_deg.remove(number - 1);
    edited.colliding.remove(number - 1);
    Ok(edited)
}

/// Inserts `q_deg` after point `number` (1-based; 0 puts it first), unflagged — Simula's
/// "insert a point after the current one".
pub fn insert_after(trajectory: &Trajectory, number: usize, q_deg: [f64; DOF]) -> Result<Trajectory, EditError> {
    let len = trajectory.len();
    if number > len {
        return Err(EditError::InsertOutOfRange { number, len });
    }
    if let Some(j) = q_deg.iter().position(|v| !v.is_finite()) {
        return Err(EditError::NonFiniteJoint { joint: j + 1, value: q_deg[j] });
    }
    let mut edited = trajectory.clone();
    edited.points_deg.insert(number, q_deg);
    edited.colliding.insert(number, false);
    Ok(edited)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Header;

    /// Point k has every joint equal to k.
    fn numbered(len: usize) -> Trajectory {
        Trajectory::new(Header::named("t"), (0..len).map(|k| [k as f64; DOF]).collect())
    }

    fn firsts(t: &Trajectory) -> Vec<usize> {
        t.points_deg().iter().map(|q| q[0] as usize).collect()
    }

    #[test]
    fn keep_spaces_evenly_and_keeps_the_ends() {
        assert_eq!(firsts(&reduce(&numbered(11), Reduction::Keep(3)).unwrap()), [0, 5, 10]);
        assert_eq!(firsts(&reduce(&numbered(10), Reduction::Keep(4)).unwrap()), [0, 3, 6, 9]);
        assert_eq!(firsts(&reduce(&numbered(5), Reduction::Keep(2)).unwrap()), [0, 4]);
        assert_eq!(firsts(&reduce(&numbered(3), Reduction::Keep(7)).unwrap()), [0, 1, 2]);
        let many = reduce(&numbered(1000), Reduction::Keep(7)).unwrap();
        assert_eq!(firsts(&many), [0, 167, 333, 500, 666, 833, 999]);
    }

    #[test]
    fn every_keeps_the_last_point() {
        assert_eq!(firsts(&reduce(&numbered(10), Reduction::Every(4)).unwrap()), [0, 4, 8, 9]);
        assert_eq!(firsts(&reduce(&numbered(9), Reduction::Every(4)).unwrap()), [0, 4, 8]);
        assert_eq!(firsts(&reduce(&numbered(1), Reduction::Every(4)).unwrap()), [0]);
        assert!(reduce(&numbered(0), Reduction::Every(4)).unwrap().is_empty());
    }

    #[test]
    fn reduction_errors() {
        assert_eq!(reduce(&numbered(5), Reduction::Keep(1)), Err(EditError::KeepTooFew { keep: 1 }));
        assert_eq!(reduce(&numbered(5), Reduction::Every(0)), Err(EditError::ZeroStride));
    }

    #[test]
    fn reduction_never_hides_a_collision() {
        let mut t = numbered(10);
        t.colliding_mut()[2] = true;
        let reduced = reduce(&t, Reduction::Every(4)).unwrap();
        assert_eq!(reduced.colliding(), [false, true, false, false]);
    }

    #[test]
    fn join_keeps_the_first_header_and_every_point() {
        let mut a = numbered(3);
        a.header.previous = Some("PREV0000".into());
        let mut b = numbered(2);
        b.header = Header::named("other");
        b.header.incomplete = true;
        b.colliding_mut()[1] = true;
        let joined = join(&[&a, &b]).unwrap();
        assert_eq!(firsts(&joined), [0, 1, 2, 0, 1]);
        assert_eq!(joined.colliding(), [false, false, false, false, true]);
        assert_eq!(joined.header.name.as_deref(), Some("t"));
        assert_eq!(joined.header.previous.as_deref(), Some("PREV0000"));
        assert!(joined.header.incomplete);
        assert_eq!(join(&[]), Err(EditError::NothingToJoin));
    }

    #[test]
    fn delete_and_insert_count_from_one() {
        let t = numbered(3);
        assert_eq!(firsts(&delete_point(&t, 1).unwrap()), [1, 2]);
        assert_eq!(firsts(&delete_point(&t, 3).unwrap()), [0, 1]);
        assert_eq!(delete_point(&t, 0), Err(EditError::NoSuchPoint { number: 0, len: 3 }));
        assert_eq!(delete_point(&t, 4), Err(EditError::NoSuchPoint { number: 4, len: 3 }));
        assert_eq!(firsts(&insert_after(&t, 1, [9.0; DOF]).unwrap()), [0, 9, 1, 2]);
        assert_eq!(firsts(&insert_after(&t, 0, [9.0; DOF]).unwrap()), [9, 0, 1, 2]);
        assert_eq!(firsts(&insert_after(&t, 3, [9.0; DOF]).unwrap()), [0, 1, 2, 9]);
        assert_eq!(insert_after(&t, 4, [9.0; DOF]), Err(EditError::InsertOutOfRange { number: 4, len: 3 }));
        let mut bad = [0.0; DOF];
        bad[2] = f64::NAN;
        assert!(matches!(insert_after(&t, 1, bad), Err(EditError::NonFiniteJoint { joint: 3, .. })));
    }

    #[test]
    fn a_range_keeps_its_points_and_flags() {
        let mut t = numbered(10);
        t.colliding_mut()[4] = true;
        let kept = keep_range(&t, 3, 6).unwrap();
        assert_eq!(firsts(&kept), [2, 3, 4, 5]);
        assert_eq!(kept.colliding(), [false, false, true, false]);
        assert_eq!(keep_range(&t, 3, 11), Err(EditError::BadRange { first: 3, last: 11, len: 10 }));
        assert!(keep_range(&t, 0, 2).is_err() && keep_range(&t, 5, 4).is_err());
    }

    #[test]
    fn reduced_file_names() {
        assert_eq!(simula_path(Path::new("cells/abc.ref")), Path::new("cells/abcsm.ref"));
        assert_eq!(simula_path(Path::new("abc")), Path::new("abcsm"));
        assert_eq!(simula_path(Path::new("a.b.ref")), Path::new("a.bsm.ref"));
    }
}
