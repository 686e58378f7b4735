//! Base identification (§3.3, the automatic initialisation): from the tool positions the model
//! gives at several recorded configurations and the world positions the arm was really at
//! there (points of the cell touched with the tool, or a measuring instrument's readings),
//! the base correction — `Rta`, `Vta`: world from robot base — by least squares (the rigid fit
//! of Kabsch and Umeyama), written into the cell file's `base`.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use toml::Spanned;
use trajeto_io::{TEXT_FILE_LIMIT, decode_utf8, write_atomically};
use trajeto_kin::{DOF, Pose, Robot};
use trajeto_scene::Cell;

use crate::ControlError;

/// One recorded configuration and where the tool centre point really was.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseObservation {
    pub q_deg: [f64; DOF],
    pub world_mm: [f64; 3],
}

/// The identified base and how well it fits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaseFit {
    /// World from robot base.
    pub base: Pose,
    /// Root mean square and largest distance between the corrected model and the
    /// observations, mm.
    pub rms_mm: f64,
    pub max_mm: f64,
}

/// The least-squares base of `robot` (its tool kept, its base ignored) from `observations`:
/// at least three, not all on one line.
pub fn identify_base(robot: &Robot, observations: &[BaseObservation]) -> Result<BaseFit, ControlError> {
    if observations.len() < 3 {
        return Err(ControlError::BaseIdentification { problem: "it needs at least three observations" });
    }
    let tool = robot.mounting().tool;
    let model: Vec<Vector3<f64>> = observations
        .iter()
        .map(|o| Ok(robot.base_from_flange(&robot.joints_from_deg(&o.q_deg)?).compose(&tool).position_mm))
        .collect::<Result<_, ControlError>>()?;
    let world: Vec<Vector3<f64>> = observations.iter().map(|o| Vector3::from(o.world_mm)).collect();
    if world.iter().flat_map(|w| w.iter()).any(|v| !v.is_finite()) {
        return Err(ControlError::BaseIdentification { problem: "a world position is not a finite number" });
    }
    let n = observations.len() as f64;
    let model_mean = model.iter().sum::<Vector3<f64>>() / n;
    let world_mean = world.iter().sum::<Vector3<f64>>() / n;
    let h: Matrix3<f64> = model.iter().zip(&world).map(|(p, w)| (p - model_mean) * (w - world_mean).transpose()).sum();
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(ControlError::BaseIdentification { problem: "the decomposition failed" });
    };
    let mut singular: Vec<f64> = svd.singular_values.iter().copied().collect();
    singular.sort_by(|a, b| b.total_cmp(a));
    if singular[1] <= 1e-9 * singular[0].max(1.0) {
        return Err(ControlError::BaseIdentification { problem: "the observations lie on one line (or one point)" });
    }
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let rotation = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let base = Pose::from_parts(rotation, world_mean - rotation * model_mean);
    let errors: Vec<f64> = model.iter().zip(&world).map(|(p, w)| (base.transform_point(p) - w).norm()).collect();
    let rms_mm = (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let max_mm = errors.iter().copied().fold(0.0, f64::max);
    Ok(BaseFit { base, rms_mm, max_mm })
}

/// Where a cell file's `robot` and `base` are.
#[derive(Deserialize)]
struct Spans {
    robot: Spanned<String>,
    base: Option<Spanned<toml::Value>>,
}

/// Writes `base` into the cell file at `path` (its `base = [x, y, z, ψ, θ, φ]`, added after
/// `robot` if missing), keeping the rest of the file as it is; the result is read back as a
/// cell before it replaces the file, atomically.
pub fn write_cell_base(path: &Path, base: &Pose) -> Result<Cell, ControlError> {
    let bytes = std::fs::read(path).map_err(|e| trajeto_io::FileError::read(path, e))?;
    if bytes.len() as u64 > TEXT_FILE_LIMIT {
        return Err(ControlError::BadFile { path: path.to_path_buf(), problem: "too large for a cell file".into() });
    }
    let text = decode_utf8(bytes, path)?;
    let spans: Spans = toml::from_str(&text)
        .map_err(|e| ControlError::BadFile { path: path.to_path_buf(), problem: e.to_string() })?;
    let values: Vec<String> =
        base.to_array().iter().map(|v| format!("{:.4}", if v.abs() < 5e-5 { 0.0 } else { *v })).collect();
    let array = format!("[{}]", values.join(", "));
    let updated = match &spans.base {
        Some(old) => format!("{}{array}{}", &text[..old.span().start], &text[old.span().end..]),
        None => {
            let line_end =
                text[spans.robot.span().end..].find('\n').map_or(text.len(), |i| spans.robot.span().end + i + 1);
            let newline = if line_end == text.len() && !text.ends_with('\n') { "\n" } else { "" };
            format!("{}{newline}base = {array}\n{}", &text[..line_end], &text[line_end..])
        }
    };
    let cell = Cell::from_toml_str(&updated, path)?;
    write_atomically(path, |w| w.write_all(updated.as_bytes()))?;
    Ok(cell)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn observations(robot: &Robot, truth: &Pose) -> Vec<BaseObservation> {
        let configurations = [
            [0.0, 60.0, -100.0, 40.0, 0.0, 0.0],
            [30.0, 40.0, -80.0, 10.0, 20.0, 0.0],
            [-40.0, 80.0, -60.0, -20.0, -30.0, 10.0],
            [10.0, 20.0, -120.0, 50.0, 40.0, -20.0],
            [-20.0, 100.0, -40.0, 0.0, 10.0, 30.0],
        ];
        configurations
            .iter()
            .enumerate()
            .map(|(k, q)| {
                let p = truth.transform_point(&robot.base_from_flange(&q.map(f64::to_radians)).position_mm);
                // A tenth of a millimetre of measuring noise.
                let noise = 0.1 * ((k as f64) * 1.7).sin();
                BaseObservation { q_deg: *q, world_mm: [p.x + noise, p.y - noise, p.z + noise] }
            })
            .collect()
    }

    #[test]
    fn recovers_a_base_correction_and_writes_it_into_a_cell() {
        let robot = Robot::builtin("kraft").unwrap();
        let truth = Pose::from_xyz_rpy(120.0, -40.0, 15.0, 1.5, -2.0, 30.0);
        let fit = identify_base(&robot, &observations(&robot, &truth)).unwrap();
        assert!(fit.rms_mm < 0.2, "{fit:?}");
        assert!((fit.base.position_mm - truth.position_mm).norm() < 0.5);
        let [.., phi] = fit.base.rpy();
        assert!((phi - 30.0).abs() < 0.05, "{phi}");

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cell.toml");
        std::fs::write(&path, "# The Kraft's cell.\nrobot = \"kraft\"\n\n[[obstacle]]\nshape = { sphere = { radius_mm = 50 } }\npose = [2000, 0, 0, 0, 0, 0]\n").unwrap();
        let cell = write_cell_base(&path, &fit.base).unwrap();
        assert!((cell.mounting.base.position_mm - fit.base.position_mm).norm() < 1e-3);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("# The Kraft's cell.\nrobot = \"kraft\"\nbase = [119.8"), "{text}");
        // Again, now replacing the line.
        write_cell_base(&path, &Pose::IDENTITY).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("base = [0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000]\n\n[[obstacle]]"), "{text}");
    }

    #[test]
    fn too_few_or_collinear_observations_are_refused() {
        let robot = Robot::builtin("kraft").unwrap();
        let obs = observations(&robot, &Pose::IDENTITY);
        assert!(identify_base(&robot, &obs[..2]).is_err());
        let same = vec![obs[0]; 4];
        let e = identify_base(&robot, &same).unwrap_err();
        assert_eq!(e.kind(), trajeto_io::ErrorKind::BadInput);
    }
}
