//! Trajectories made from others (Annex VIII.1): interpolated and filtered via points, joined
//! parts, written beside their sources so that they keep naming the same cell files. What
//! `trajeto interp` and `trajeto join` do, and the console's Trajeto page too.

use std::path::Path;

use trajeto_io::Outputs;
use trajeto_plan::Job;
use trajeto_plan::interp::{Filter, InterpOptions, filter, interpolate};
use trajeto_plan::trajectory::{RefStyle, Trajectory};

use crate::{AppError, rebase_links};

/// `via` interpolated at `options` and smoothed by `window` (§5.2); the result's header names
/// `via` as the trajectory before it.
pub fn interpolate_via(
    via: &Trajectory,
    options: &InterpOptions,
    window: Filter,
    job: &mut Job,
) -> Result<Trajectory, AppError> {
    let points = filter(&interpolate(via.points_deg(), options, job)?, window)?;
    let mut header = via.header.clone();
    header.previous = via.header.name.clone();
    Ok(Trajectory::new(header, points))
}

/// Writes `t` at `output` under the output's name, its header's links moved from `source`'s
/// directory, refusing an output that is one of `inputs`.
pub fn save_derived(mut t: Trajectory, output: &Path, source: &Path, inputs: &[&Path]) -> Result<(), AppError> {
    let mut outputs = Outputs::new();
    for input in inputs {
        outputs.input("input", input);
    }
    outputs.claim("output", output)?;
    if let Some(stem) = output.file_stem() {
        t.header.name = Some(stem.to_string_lossy().into_owned());
    }
    rebase_links(&mut t.header, source, output);
    let file = t.ref_file(output, RefStyle::Legacy)?;
    outputs.stage(output, |w| file.write(w))?;
    Ok(outputs.commit()?)
}
