//! The rig's Modbus TCP server, written out rather than tokio-modbus's `Server`, which returns
//! (and leaves the device deaf) on the first failed `accept()`. Here an accept error is
//! reported and retried after a back-off, connections are capped, every frame is checked
//! ([`super::frame`]) before it is decoded, and nothing a client sends can stop the server.

use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tokio::net::{TcpListener, TcpStream};

use super::frame::{self, HEADER_LEN, MAX_PDU_LEN};
use super::service::{Handled, Peer};
use super::{Core, Notice, lock};

/// Most connections served at once: a cell has a controller, the console's master panel and a
/// few pollers. One past it is closed at once, so that a flood of connections cannot use up the
/// process's file descriptors (each connection holds two: its socket and the probe the others
/// look at it through).
pub const MAX_CONNECTIONS: usize = 32;
/// After a failed `accept()` the server waits this long, doubling up to [`ACCEPT_BACKOFF_MAX`]
/// while it keeps failing (out of file descriptors, it would otherwise spin).
const ACCEPT_BACKOFF_MIN: Duration = Duration::from_millis(10);
const ACCEPT_BACKOFF_MAX: Duration = Duration::from_secs(1);
/// A frame begun must arrive whole, and an answer be taken, within this; else the connection
/// closes (a truncated frame would otherwise hold it, and the framing of what follows is lost).
const FRAME_TIMEOUT: Duration = Duration::from_secs(1);
/// Longest wait for the controller's connection to read its pending requests when another
/// connection writes the outputs (see [`Handled::OwnerBusy`]); well under a client's timeout.
const TAKEOVER_WAIT: Duration = Duration::from_millis(25);

/// The Modbus server, until told to stop.
pub(super) fn serve(
    listener: std::net::TcpListener,
    core: Arc<Mutex<Core>>,
    stopped: tokio::sync::oneshot::Receiver<()>,
) {
    let Ok(runtime) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
        return;
    };
    runtime.block_on(async move {
        let Ok(listener) = TcpListener::from_std(listener) else {
            return;
        };
        let mut stopped = stopped;
        let mut backoff = ACCEPT_BACKOFF_MIN;
        let mut next_id = 0u64;
        loop {
            let accepted = tokio::select! {
                _ = &mut stopped => return,
                accepted = listener.accept() => accepted.and_then(|(stream, address)| admit(stream, address, &core, next_id)),
            };
            match accepted {
                Ok(admitted) => {
                    backoff = ACCEPT_BACKOFF_MIN;
                    if let Some((stream, peer)) = admitted {
                        next_id += 1;
                        tokio::spawn(Connection { core: core.clone(), peer }.run(stream));
                    }
                }
                Err(error) => {
                    let retry_ms = u64::try_from(backoff.as_millis()).unwrap_or(u64::MAX);
                    lock(&core).notify(Notice::AcceptFailed { error: error.to_string(), retry_ms });
                    tokio::select! {
                        _ = &mut stopped => return,
                        () = tokio::time::sleep(backoff) => {}
                    }
                    backoff = (backoff * 2).min(ACCEPT_BACKOFF_MAX);
                }
            }
        }
    });
}

/// A connection just accepted, to serve (with its probe), or closed at once (`None`): over the
/// cap, or while the link is cut.
fn admit(
    stream: TcpStream,
    address: SocketAddr,
    core: &Mutex<Core>,
    id: u64,
) -> std::io::Result<Option<(TcpStream, Peer)>> {
    let mut core = lock(core);
    if core.model.link_down() {
        return Ok(None);
    }
    if core.connections >= MAX_CONNECTIONS {
        core.notify(Notice::OverCapacity { peer: address });
        return Ok(None);
    }
    // Small answers back to back: Nagle's algorithm would hold each one for an ACK.
    stream.set_nodelay(true)?;
    let stream = stream.into_std()?;
    let probe = Arc::new(stream.try_clone()?);
    let stream = TcpStream::from_std(stream)?;
    core.connections += 1;
    Ok(Some((stream, Peer { id, address, probe, refusal_said: false })))
}

/// One connection's task.
struct Connection {
    core: Arc<Mutex<Core>>,
    peer: Peer,
}

impl Drop for Connection {
    fn drop(&mut self) {
        lock(&self.core).connection_closed(self.peer.id);
    }
}

impl Connection {
    async fn run(mut self, stream: TcpStream) {
        let mut header = [0u8; HEADER_LEN];
        let mut pdu = [0u8; MAX_PDU_LEN];
        // A connection may stay quiet as long as its client likes, between frames.
        while read_exact(&stream, &mut header[..1]).await.is_ok() {
            if let Err(problem) = self.read_frame(&stream, &mut header, &mut pdu).await {
                lock(&self.core).notify(Notice::BrokenFrame { peer: self.peer.address, problem });
                return;
            }
        }
    }

    /// Reads the rest of a frame whose first byte is in `header`, and answers it.
    async fn read_frame(
        &mut self,
        stream: &TcpStream,
        header: &mut [u8; HEADER_LEN],
        pdu: &mut [u8; MAX_PDU_LEN],
    ) -> Result<(), &'static str> {
        const TRUNCATED: &str = "the frame did not arrive whole";
        within_frame_time(read_exact(stream, &mut header[1..])).await.ok_or(TRUNCATED)?;
        let header = frame::header(header)?;
        let pdu = &mut pdu[..header.pdu_len];
        within_frame_time(read_exact(stream, pdu)).await.ok_or(TRUNCATED)?;
        if let Some(answer) = self.answer(header.unit, pdu).await {
            let reply = frame::frame(&header, &answer);
            within_frame_time(write_all(stream, &reply)).await.ok_or("the answer was not taken")?;
        }
        Ok(())
    }

    /// The answer's PDU, or none when the request never reached the device.
    async fn answer(&mut self, unit: u8, pdu: &[u8]) -> Option<Vec<u8>> {
        let function = pdu.first().copied().unwrap_or(0);
        let request = match frame::decode(pdu) {
            Ok(request) => request,
            Err(refused) => {
                let mut core = lock(&self.core);
                if core.model.link_down() {
                    return None;
                }
                let exception = u8::from(refused.code);
                let problem = refused.problem;
                core.notify(Notice::MalformedRequest { peer: self.peer.address, function, exception, problem });
                return Some(frame::answer_pdu(function, &Err(refused.code)));
            }
        };
        let patience = Instant::now() + TAKEOVER_WAIT;
        loop {
            let wait_for_owner = Instant::now() < patience;
            let handled = lock(&self.core).handle(&mut self.peer, unit, &request, wait_for_owner);
            match handled {
                Handled::Answer(answer) => return Some(frame::answer_pdu(function, &answer)),
                Handled::Unheard => return None,
                Handled::OwnerBusy => tokio::time::sleep(Duration::from_millis(1)).await,
            }
        }
    }
}

async fn within_frame_time<T>(io: impl Future<Output = std::io::Result<T>>) -> Option<T> {
    tokio::time::timeout(FRAME_TIMEOUT, io).await.ok()?.ok()
}

async fn read_exact(stream: &TcpStream, buf: &mut [u8]) -> std::io::Result<()> {
    let mut filled = 0;
    while filled < buf.len() {
        stream.readable().await?;
        match stream.try_read(&mut buf[filled..]) {
            Ok(0) => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

async fn write_all(stream: &TcpStream, bytes: &[u8]) -> std::io::Result<()> {
    let mut written = 0;
    while written < bytes.len() {
        stream.writable().await?;
        match stream.try_write(&bytes[written..]) {
            Ok(n) => written += n,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
