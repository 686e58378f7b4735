//! Sistema, the home page: what the console runs on and the files it can open.

use axum::Json;
use axum::extract::State;
use serde::Serialize;

use crate::api::blocking;
use crate::error::ApiError;
use crate::files::{Listed, list};
use crate::state::{App, Opened};

#[derive(Debug, Serialize)]
pub struct Info {
    pub version: &'static str,
    /// The root directory's own name (its place on the machine is not the page's business).
    pub root: String,
    pub robot: String,
    /// The cell file of the starting session, relative to the root.
    pub cell: Option<String>,
    /// The starting session's trajectory: its name and point count.
    pub trajectory: Option<String>,
    pub points: usize,
    pub opened: Vec<Opened>,
    /// Tabs with a session now.
    pub sessions: usize,
    /// The supervisor's I/O, when the console runs the CMK pages.
    pub cmk: Option<String>,
}

/// `GET /api/info`.
pub async fn info(State(app): State<App>) -> Json<Info> {
    let session = app.fresh_session();
    let project = session.project();
    Json(Info {
        version: env!("CARGO_PKG_VERSION"),
        root: app.root().file_name().map_or_else(|| "/".into(), |n| n.to_string_lossy().into_owned()),
        robot: project.robot().name().to_string(),
        cell: project.cell_file().map(|p| app.shown(p)),
        trajectory: session.trajectory().header.name.clone(),
        points: session.trajectory().len(),
        opened: app.opened().to_vec(),
        sessions: app.tabs().len(),
        cmk: app.cmk().ok().map(|c| c.io_name().to_string()),
    })
}

/// `GET /api/files`: trajectories, tasks, cells and definitions under the root, and the
/// built-in ones the root does not have.
pub async fn files(State(app): State<App>) -> Result<Json<Vec<Listed>>, ApiError> {
    let shared = app.clone();
    Ok(Json(blocking(&app, move || Ok(list(shared.source().as_ref(), shared.root(), &shared.built_in()))).await?))
}
