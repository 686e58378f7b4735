//! Standard output that a closed pipe ends quietly: `trajeto check pin.ref | head -1` stops
//! printing when `head` has read its line, and the command still exits with its own code
//! (4 for a collision), instead of panicking.

use std::io::{self, BufWriter, Stdout, Write};

/// Buffered standard output. Once the reader has gone, writes are dropped.
#[derive(Debug)]
pub struct Out {
    inner: BufWriter<Stdout>,
    closed: bool,
}

impl Out {
    pub fn stdout() -> Self {
        Self { inner: BufWriter::new(io::stdout()), closed: false }
    }

    /// True once the reader of standard output has gone: a batch stops reading its input.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    fn absorb(&mut self, result: io::Result<()>) -> io::Result<()> {
        match result {
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(())
            }
            other => other,
        }
    }
}

impl Write for Out {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.closed {
            return Ok(buf.len());
        }
        let result = self.inner.write_all(buf);
        self.absorb(result).map(|()| buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.closed {
            return Ok(());
        }
        let result = self.inner.flush();
        self.absorb(result)
    }
}

impl Drop for Out {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

/// A warning on standard error.
#[allow(clippy::print_stderr)]
pub fn warn(message: &str) {
    eprintln!("warning: {message}");
}

/// A note on standard error, for a person at a terminal.
#[allow(clippy::print_stderr)]
pub fn note(message: &str) {
    eprintln!("{message}");
}
