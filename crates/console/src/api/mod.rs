//! The HTTP API: JSON in, JSON out, every error through [`ApiError`].

pub mod obstaculo;
pub mod simula;
pub mod sistema;
pub mod trajeto;

use axum::extract::{FromRequest, Request};
use serde::de::DeserializeOwned;

use crate::error::{ApiError, ConsoleError};
use crate::state::App;

/// A JSON body, refused with a readable message (what is wrong, and where) when it does not
/// fit.
#[derive(Debug)]
pub struct Body<T>(pub T);

impl<T: DeserializeOwned> FromRequest<App> for Body<T> {
    type Rejection = ApiError;

    async fn from_request(request: Request, app: &App) -> Result<Self, ApiError> {
        match axum::Json::<T>::from_request(request, app).await {
            Ok(axum::Json(value)) => Ok(Body(value)),
            Err(rejection) => Err(app.fail(ConsoleError::BadJson { message: rejection.body_text() })),
        }
    }
}

/// Runs `work` on a thread for blocking work (sessions compute: kinematics, collisions,
/// plans), so the server's threads keep serving.
pub async fn blocking<T: Send + 'static>(
    app: &App,
    work: impl FnOnce() -> Result<T, ConsoleError> + Send + 'static,
) -> Result<T, ApiError> {
    match tokio::task::spawn_blocking(work).await {
        Ok(result) => result.map_err(|e| app.fail(e)),
        Err(_) => Err(app.fail(ConsoleError::Internal { what: "a worker stopped" })),
    }
}
