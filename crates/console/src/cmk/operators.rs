//! The operators the pages registered, freed when their page goes: an operator lives while a
//! page's WebSocket names it, or for the lease after its last request (a client without a
//! page: a script, a test). The supervisor's table is then bounded by the live pages, and a
//! full table makes room by forgetting the longest idle operator with no page and no lock,
//! never by refusing a new page.
//!
//! Every lookup goes through [`AccessControl::authenticate`] first (its comparison takes the
//! same time whatever the token), then by the operator's number.

use std::time::{Duration, Instant};

use trajeto_control::access::{AccessControl, OperatorId, OperatorToken};

use crate::error::ConsoleError;

#[derive(Debug)]
struct Entry {
    id: OperatorId,
    token: OperatorToken,
    /// The pages' WebSockets naming this operator now.
    sockets: usize,
    /// The last request, or the last of its sockets closing.
    last_seen: Instant,
}

/// The console's side of the supervisor's operator table.
#[derive(Debug)]
pub struct Operators {
    entries: Vec<Entry>,
    max: usize,
    lease: Duration,
    /// Operators registered this run: "operador N" numbers them.
    registered: usize,
}

impl Operators {
    /// At most `max` at once; an operator with no page is forgotten `lease` after it was
    /// last seen.
    pub fn new(max: usize, lease: Duration) -> Self {
        Self { entries: Vec::new(), max: max.max(2), lease, registered: 0 }
    }

    /// How many are registered now.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// The number the next operator's default name takes.
    pub fn next_number(&self) -> usize {
        self.registered + 1
    }

    /// Registers `name` with the supervisor, first forgetting the lapsed and, when the table
    /// is full, the longest idle operator that has no page and does not hold the lock.
    pub fn add(&mut self, access: &AccessControl, name: &str) -> Result<OperatorToken, ConsoleError> {
        self.sweep(access);
        if self.entries.len() >= self.max {
            let holder = access.holder().map(|h| h.id);
            let idle = (self.entries.iter().enumerate())
                .filter(|(_, e)| e.sockets == 0 && Some(e.id) != holder)
                .min_by_key(|(_, e)| e.last_seen)
                .map(|(i, _)| i)
                .ok_or(ConsoleError::TooManySessions { max: self.max })?;
            let entry = self.entries.swap_remove(idle);
            forget(access, &entry);
        }
        let token = access.add_operator(name)?;
        let id = access.authenticate(&token)?;
        self.entries.push(Entry { id, token: token.clone(), sockets: 0, last_seen: Instant::now() });
        self.registered += 1;
        Ok(token)
    }

    fn find(&mut self, id: OperatorId) -> Option<&mut Entry> {
        self.entries.iter_mut().find(|e| e.id == id)
    }

    /// The operator sent a request.
    pub fn seen(&mut self, id: OperatorId) {
        if let Some(entry) = self.find(id) {
            entry.last_seen = Instant::now();
        }
    }

    /// A page's WebSocket names the operator.
    pub fn attach(&mut self, id: OperatorId) -> bool {
        self.find(id).map(|e| e.sockets += 1).is_some()
    }

    /// That WebSocket closed: the lease runs from now.
    pub fn detach(&mut self, id: OperatorId) {
        if let Some(entry) = self.find(id) {
            entry.sockets = entry.sockets.saturating_sub(1);
            entry.last_seen = Instant::now();
        }
    }

    /// The operator leaves (its page said so).
    pub fn remove(&mut self, access: &AccessControl, id: OperatorId) {
        if let Some(i) = self.entries.iter().position(|e| e.id == id) {
            let entry = self.entries.swap_remove(i);
            forget(access, &entry);
        }
    }

    /// Forgets every operator with no page whose lease ran out.
    pub fn sweep(&mut self, access: &AccessControl) {
        let lease = self.lease;
        self.entries.retain(|e| {
            let live = e.sockets > 0 || e.last_seen.elapsed() < lease;
            if !live {
                forget(access, e);
            }
            live
        });
    }
}

/// Removes the operator from the supervisor; a lock they held goes with them (the loop stops an
/// arm the computer drives).
fn forget(access: &AccessControl, entry: &Entry) {
    // Already gone from the supervisor's books is what removing wants.
    let _ = access.remove_operator(&entry.token);
}
