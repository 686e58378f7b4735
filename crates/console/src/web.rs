//! The front end, embedded at build time (see `build.rs`): `web/` served at `/`.

use axum::extract::{Request, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::error::ConsoleError;
use crate::state::App;

include!(concat!(env!("OUT_DIR"), "/web_files.rs"));

fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("json") => "application/json",
        _ => "text/plain; charset=utf-8",
    }
}

/// The embedded file at `path` (`web/index.html` for `/`, `web/simula.html` for `/simula`).
pub fn file(path: &str) -> Option<(&'static str, &'static [u8])> {
    let path = path.trim_start_matches('/');
    let wanted = if path.is_empty() { "index.html".to_string() } else { path.to_string() };
    let with_html = format!("{wanted}.html");
    FILES.iter().find(|(name, _)| *name == wanted || *name == with_html).map(|(name, bytes)| (*name, *bytes))
}

/// `GET /…`: a page, module or vendored library.
pub async fn serve(State(app): State<App>, request: Request) -> Response {
    let Some((name, bytes)) = file(request.uri().path()) else {
        let path = trajeto_io::excerpt(request.uri().path());
        return app.fail(ConsoleError::NoPage { path }).into_response();
    };
    let mut response = bytes.into_response();
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type(name)));
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    response
}
