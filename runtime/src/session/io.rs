//! The standard input of a session's run: the bytes LIRE read in earlier
//! runs, replayed, then lines from the live input, kept for the next runs.

use std::io::{BufRead, Read};

pub(super) struct Replay<'a> {
    replayed: Vec<u8>,
    pos: usize,
    live: &'a mut dyn BufRead,
    line: Vec<u8>,
    line_pos: usize,
    /// every byte taken from `live`
    read: Vec<u8>,
}

impl<'a> Replay<'a> {
    pub(super) fn new(replayed: Vec<u8>, live: &'a mut dyn BufRead) -> Replay<'a> {
        Replay {
            replayed,
            pos: 0,
            live,
            line: Vec::new(),
            line_pos: 0,
            read: Vec::new(),
        }
    }

    /// The bytes taken from the live input (whole lines).
    pub(super) fn into_read(self) -> Vec<u8> {
        self.read
    }
}

impl Read for Replay<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let avail = self.fill_buf()?;
        let n = avail.len().min(buf.len());
        buf[..n].copy_from_slice(&avail[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Replay<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.pos < self.replayed.len() {
            return Ok(&self.replayed[self.pos..]);
        }
        if self.line_pos >= self.line.len() {
            // one line at a time: the live input is also where the next
            // statements come from
            self.line.clear();
            self.line_pos = 0;
            self.live.read_until(b'\n', &mut self.line)?;
            self.read.extend_from_slice(&self.line);
        }
        Ok(&self.line[self.line_pos..])
    }

    fn consume(&mut self, n: usize) {
        if self.pos < self.replayed.len() {
            self.pos = (self.pos + n).min(self.replayed.len());
        } else {
            self.line_pos = (self.line_pos + n).min(self.line.len());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replays_then_reads_live_lines() {
        let mut live: &[u8] = b"3\n4\n";
        let mut r = Replay::new(b"1\n2\n".to_vec(), &mut live);
        let mut s = String::new();
        for _ in 0..3 {
            r.read_line(&mut s).unwrap();
        }
        assert_eq!(s, "1\n2\n3\n");
        assert_eq!(r.into_read(), b"3\n");
    }
}
