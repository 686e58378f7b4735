//! The HTTP API: JSON in, JSON out, every error through [`ApiError`].

pub mod cmk;
pub mod obstaculo;
pub mod simula;
pub mod sistema;
pub mod trajeto;

use std::sync::Arc;

use axum::extract::ws::{Message, Utf8Bytes, WebSocket};
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderMap, header};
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
            Err(rejection) => Err(app.fail(ConsoleError::BadJson { detail: rejection.body_text() })),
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

/// True when a WebSocket is opened from the console's own page: the origin's host is the one
/// asked for (or, behind a proxy, the one the proxy was asked for).
pub fn same_origin(headers: &HeaderMap) -> bool {
    let origin_host = headers.get(header::ORIGIN).map(|o| o.to_str().ok().and_then(|o| o.split_once("://")));
    let hosts = [headers.get(header::HOST), headers.get("x-forwarded-host")];
    match origin_host {
        None => true,
        Some(None) => false,
        Some(Some((_, host))) => hosts.iter().flatten().any(|h| h.to_str().ok() == Some(host)),
    }
}

/// Sends `text` (nothing when empty); false once the page is gone.
pub async fn send(socket: &mut WebSocket, text: &Arc<str>) -> bool {
    text.is_empty() || socket.send(Message::Text(Utf8Bytes::from(text.as_ref()))).await.is_ok()
}
