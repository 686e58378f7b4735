//! The HTTP side's bounds, so that no number of clients (no token needed to connect) can take
//! the descriptors the rest of the process needs (the in-process rig's listener and its link,
//! the master panel, files):
//! - at most [`connection_cap`] connections at once: each holds a permit, and while none is
//!   free the server accepts nothing (the next clients wait in the kernel's backlog);
//! - a connection that has not sent a whole request head within
//!   [`ServerLimits::header_read_timeout`] of connecting, or of its last answer, is closed (a
//!   half-open or idle connection gives its permit back).

use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore, watch};

use crate::config::ServerLimits;

/// File descriptors kept free for everything but the HTTP connections.
pub const RESERVED_FDS: usize = 256;

/// Fewest connections the cap allows, however low the process's descriptor limit.
const MIN_CONNECTIONS: usize = 16;

/// After an accept error that is not the client's (out of descriptors, say), the next try.
const ACCEPT_RETRY: Duration = Duration::from_secs(1);

/// The connections served at once: `max_connections`, or fewer when the process's limit on
/// open files leaves less than that beside [`RESERVED_FDS`].
pub fn connection_cap(limits: &ServerLimits) -> usize {
    let fds = open_files_limit().map_or(usize::MAX, |n| n.saturating_sub(RESERVED_FDS));
    limits.max_connections.min(fds).max(MIN_CONNECTIONS)
}

/// The soft limit on open files, where the system says it (`/proc/self/limits` on Linux).
fn open_files_limit() -> Option<usize> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// A connection and the permit it holds until it closes (after a WebSocket upgrade too).
struct Permitted {
    stream: TcpStream,
    _permit: OwnedSemaphorePermit,
}

impl AsyncRead for Permitted {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_read(cx, buf)
    }
}

impl AsyncWrite for Permitted {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.stream).poll_write(cx, buf)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.stream).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_shutdown(cx)
    }
}

/// Serves `router` on `listener` within `limits` until `stop` completes, then lets the open
/// requests finish (WebSockets end with their own streams).
pub async fn serve(
    listener: TcpListener,
    router: Router,
    limits: ServerLimits,
    stop: impl Future<Output = ()> + Send + 'static,
) {
    let permits = Arc::new(Semaphore::new(connection_cap(&limits)));
    let (stopping, stopped) = watch::channel(false);
    // Every connection holds a receiver: `closed()` waits for the last of them.
    let (all_closed, open) = watch::channel(());
    let mut stop = std::pin::pin!(stop);
    loop {
        let accepted = tokio::select! {
            accepted = accept(&listener, &permits) => accepted,
            () = &mut stop => break,
        };
        let Some((stream, permit)) = accepted else { break };
        let io = TokioIo::new(Permitted { stream, _permit: permit });
        let service = TowerToHyperService::new(router.clone());
        let (mut stopped, open) = (stopped.clone(), open.clone());
        let header_read_timeout = limits.header_read_timeout;
        tokio::spawn(async move {
            let mut builder = hyper::server::conn::http1::Builder::new();
            builder.timer(TokioTimer::new()).header_read_timeout(header_read_timeout);
            let mut connection = std::pin::pin!(builder.serve_connection(io, service).with_upgrades());
            tokio::select! {
                _ = connection.as_mut() => {}
                () = async { drop(stopped.wait_for(|s| *s).await) } => {
                    connection.as_mut().graceful_shutdown();
                    let _ = connection.await;
                }
            }
            drop(open);
        });
    }
    drop(listener);
    let _ = stopping.send(true);
    drop(open);
    all_closed.closed().await;
}

/// The next connection with its permit, waiting for a permit first; `None` once the permits
/// are closed (never: the server holds them).
async fn accept(listener: &TcpListener, permits: &Arc<Semaphore>) -> Option<(TcpStream, OwnedSemaphorePermit)> {
    let permit = permits.clone().acquire_owned().await.ok()?;
    loop {
        match listener.accept().await {
            Ok((stream, _)) => return Some((stream, permit)),
            Err(e) if is_client_error(&e) => {}
            Err(_) => tokio::time::sleep(ACCEPT_RETRY).await,
        }
    }
}

/// A connection that went wrong on the client's side: the next one is accepted at once.
fn is_client_error(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::ConnectionRefused | io::ErrorKind::ConnectionAborted | io::ErrorKind::ConnectionReset
    )
}
