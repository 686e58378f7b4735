//! What the loop is done with — a finished or replaced mode, a refused command, a verdict's
//! channel, a recording's queue — goes to another thread to be freed: a cycle never frees
//! (a free can take the allocator's lock, or give pages back to the system, at any length).
//! The supervisor's janitor thread drops what comes; it ends when the loop does.

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use crate::controller::{LoopCommand, Verdict};
use crate::modes::Active;
use crate::recorder::Record;

/// Leftovers waiting for the janitor at most: a cycle leaves one or two, a burst of commands
/// a few more.
const QUEUE: usize = 256;

/// Something the loop let go of.
#[derive(Debug)]
#[expect(dead_code, reason = "held only to be dropped on the janitor's thread")]
pub(crate) enum Leftover {
    Mode(Active),
    Command(LoopCommand),
    Verdict(SyncSender<Verdict>),
    Recording(SyncSender<Record>),
}

/// The loop's end of the janitor's queue.
#[derive(Debug)]
pub(crate) struct Leftovers {
    queue: SyncSender<Leftover>,
}

impl Leftovers {
    /// The loop's end, and the janitor's (for [`janitor`], or a test that looks at them).
    pub fn new() -> (Self, Receiver<Leftover>) {
        let (queue, bin) = sync_channel(QUEUE);
        (Self { queue }, bin)
    }

    /// Hands `leftover` to the janitor, never waiting: with its queue full (a starved
    /// janitor) it is freed here after all, which is slower but not wrong.
    pub fn give(&self, leftover: Leftover) {
        let _ = self.queue.try_send(leftover);
    }
}

/// Starts the thread that frees what the loop gives back.
pub(crate) fn janitor(bin: Receiver<Leftover>) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new().name("trajeto-janitor".into()).spawn(move || bin.iter().for_each(drop))
}
