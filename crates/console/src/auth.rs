//! The console's token: every request must carry it, in the query (`?token=`, how the printed
//! address opens the page), an `Authorization: Bearer` header, or the cookie the server sets
//! when the page is opened with it (how the page's modules, API calls and WebSocket carry it).

use std::path::Path;

use axum::extract::{Request, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::error::{ApiError, ConsoleError};
use crate::state::App;

/// Bytes of randomness in a made token (256 bits).
const TOKEN_BYTES: usize = 32;

/// Shortest token accepted from a file.
const MIN_TOKEN_CHARS: usize = 16;

/// `bytes` random bytes from the operating system, in hex.
pub fn random_hex(bytes: usize) -> Result<String, ConsoleError> {
    let mut buffer = vec![0u8; bytes];
    getrandom::fill(&mut buffer).map_err(|_| ConsoleError::Internal { what: "the OS random source failed" })?;
    Ok(buffer.iter().map(|b| format!("{b:02x}")).collect())
}

/// A secret that opens the console.
#[derive(Clone, PartialEq, Eq)]
pub struct Token(String);

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Token(…)")
    }
}

/// Largest token file read, bytes.
const TOKEN_FILE_BYTES: u64 = 4096;

impl Token {
    /// A new token from the operating system's random source, as 64 hex digits.
    pub fn random() -> Result<Self, ConsoleError> {
        random_hex(TOKEN_BYTES).map(Self)
    }

    /// A fixed token, read from the first line of `path` (for a console behind a proxy that
    /// must keep its address across restarts). At least 16 characters of `A–Z a–z 0–9 - _ .`.
    pub fn from_file(path: &Path) -> Result<Self, ConsoleError> {
        use trajeto_io::{FileError, Source};
        let bad = |problem| ConsoleError::TokenFile { path: path.to_path_buf(), problem };
        // Through the bounded reader every other file takes: `/dev/zero` is refused at once
        // and a FIFO is never opened (opening one blocks until a writer comes).
        let bytes = trajeto_io::Disk::unbounded().read(path, TOKEN_FILE_BYTES).map_err(|e| {
            bad(match e {
                FileError::NotRegular { .. } => "the token file must be a regular file, not a device or a FIFO",
                FileError::TooLarge { .. } => "the token file holds one line: it may not exceed 4 KiB",
                _ => "cannot read the token file",
            })
        })?;
        let text = String::from_utf8(bytes).map_err(|_| bad("the token file is not text"))?;
        let token = text.lines().next().unwrap_or("").trim();
        if token.chars().count() < MIN_TOKEN_CHARS {
            return Err(bad("the token must have at least 16 characters"));
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')) {
            return Err(bad("the token may only hold letters, digits, '-', '_' and '.'"));
        }
        Ok(Self(token.to_string()))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Compares in time independent of where the strings differ.
    fn matches(&self, given: &str) -> bool {
        let (a, b) = (self.0.as_bytes(), given.as_bytes());
        a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
    }
}

/// Where a request carried a token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Carried {
    Query,
    Elsewhere,
}

fn query_token(query: &str) -> Option<&str> {
    query.split('&').find_map(|pair| pair.strip_prefix("token="))
}

fn cookie_token<'a>(headers: &'a HeaderMap, name: &str) -> Option<&'a str> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .find_map(|c| c.trim().strip_prefix(name)?.strip_prefix('='))
}

fn bearer_token(headers: &HeaderMap) -> Option<&str> {
    headers.get(header::AUTHORIZATION)?.to_str().ok()?.strip_prefix("Bearer ")
}

/// Which of the request's tokens is right, if any.
fn carried(app: &App, request: &Request) -> Option<Carried> {
    let token = &app.config().token;
    let name = app.cookie_name();
    if request.uri().query().and_then(query_token).is_some_and(|t| token.matches(t)) {
        return Some(Carried::Query);
    }
    let headers = request.headers();
    let elsewhere = [bearer_token(headers), cookie_token(headers, name)];
    elsewhere.into_iter().flatten().any(|t| token.matches(t)).then_some(Carried::Elsewhere)
}

/// Answers 401 to a request without the token; a request that brought it in the query gets
/// the cookie, so that what the page loads next carries it too.
pub async fn require_token(State(app): State<App>, request: Request, next: Next) -> Response {
    let Some(how) = carried(&app, &request) else {
        let error = ApiError::unauthorized();
        return error.into_response();
    };
    let mut response = next.run(request).await;
    if how == Carried::Query {
        let cookie =
            format!("{}={}; Path=/; HttpOnly; SameSite=Strict", app.cookie_name(), app.config().token.as_str());
        if let Ok(value) = HeaderValue::from_str(&cookie) {
            response.headers_mut().append(header::SET_COOKIE, value);
        }
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_random_and_compared_whole() {
        let (a, b) = (Token::random().unwrap(), Token::random().unwrap());
        assert_ne!(a, b);
        assert_eq!(a.as_str().len(), 64);
        assert!(a.matches(a.as_str()));
        assert!(!a.matches(&a.as_str()[..63]));
        assert!(!a.matches(b.as_str()));
        assert!(!a.matches(""));
    }

    #[test]
    fn a_token_file_needs_a_long_plain_token() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("token");
        std::fs::write(&path, "short\n").unwrap();
        assert!(Token::from_file(&path).is_err());
        std::fs::write(&path, "with spaces in it and long enough\n").unwrap();
        assert!(Token::from_file(&path).is_err());
        std::fs::write(&path, "a-fixed_token.0123456789\nignored").unwrap();
        assert_eq!(Token::from_file(&path).unwrap().as_str(), "a-fixed_token.0123456789");
    }

    /// Issue 17: `/dev/zero` was read without bound (4 GB in 5 s) and a FIFO hung the start.
    #[cfg(unix)]
    #[test]
    fn a_token_file_that_is_a_device_a_fifo_or_huge_is_refused_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let message = |path: &Path| Token::from_file(path).unwrap_err().to_string();
        assert!(
            message(Path::new("/dev/zero")).contains("not a device or a FIFO"),
            "{}",
            message(Path::new("/dev/zero"))
        );
        let fifo = dir.path().join("fifo");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        assert!(message(&fifo).contains("not a device or a FIFO"));
        let huge = dir.path().join("huge");
        std::fs::write(&huge, vec![b'a'; 1 << 20]).unwrap();
        assert!(message(&huge).contains("may not exceed 4 KiB"));
    }

    #[test]
    fn tokens_are_found_in_query_cookie_and_header() {
        assert_eq!(query_token("a=1&token=xyz&b=2"), Some("xyz"));
        assert_eq!(query_token("tokens=1"), None);
        let mut headers = HeaderMap::new();
        headers.insert(header::COOKIE, HeaderValue::from_static("other=1; trajeto_token_80=abc"));
        assert_eq!(cookie_token(&headers, "trajeto_token_80"), Some("abc"));
        assert_eq!(cookie_token(&headers, "trajeto_token_81"), None);
        headers.insert(header::AUTHORIZATION, HeaderValue::from_static("Bearer t0k"));
        assert_eq!(bearer_token(&headers), Some("t0k"));
    }
}
