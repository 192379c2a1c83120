//! Format-independent datagram framing: reads length-prefixed datagrams one
//! at a time from a seekable stream into a reused buffer, checks each with the
//! format's rules, and on damage re-synchronises by scanning for the next
//! datagram that passes those rules.
//!
//! Allocation is bounded: a datagram is only read after its claimed length has
//! been checked against the bytes left in the stream, so the buffer never
//! grows beyond the stream size.

use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use crate::{FormatError, Warning};

/// Most warnings one reader keeps; later ones are only counted.
const MAX_WARNINGS: usize = 1000;
/// Bytes scanned per step while re-synchronising.
const SCAN_WINDOW: usize = 64 * 1024;

/// Resizes `v` to `n` bytes (keeping its contents), growing the allocation
/// to exactly `n` when it has to grow (no amortised doubling past the
/// stream size).
fn grow_exact(v: &mut Vec<u8>, n: usize) {
    if v.capacity() < n {
        v.reserve_exact(n.saturating_sub(v.len()));
    }
    v.resize(n, 0);
}

/// How a framed datagram fared in [`Framing::verify`].
#[derive(Debug)]
pub enum Verdict {
    /// Datagram is sound.
    Ok,
    /// Framing is sound (its length can be trusted) but the content is damaged:
    /// skip this datagram and go on after it.
    Skip(String),
    /// Framing is damaged: the length cannot be trusted, scan for the next datagram.
    Resync(String),
}

/// The framing rules of one file format (public only so that
/// [`crate::Decode`] can name it; not reachable from outside the crate).
pub trait Framing {
    /// Bytes needed at a datagram start to decide its total length.
    const HEAD: usize;
    /// Name used in messages ("datagram" or "record").
    const UNIT: &'static str;
    /// Total length in bytes, counted from the datagram's first byte, if
    /// `head` (exactly `HEAD` bytes) looks like the start of a datagram.
    fn total_len(&self, head: &[u8]) -> Option<u64>;
    /// Checks one complete datagram (`dgm.len()` equals `total_len`).
    fn verify(&self, dgm: &[u8], offset: u64) -> Verdict;
}

/// Sequential reader of framed datagrams.
#[derive(Debug)]
pub(crate) struct FrameReader<R, F> {
    inner: R,
    pub(crate) framing: F,
    file: PathBuf,
    /// Offset of the next datagram.
    pos: u64,
    /// Current position of `inner`.
    inner_pos: u64,
    /// Stream length.
    len: u64,
    buf: Vec<u8>,
    scan: Vec<u8>,
    warnings: Vec<Warning>,
    dropped_warnings: u64,
    done: bool,
}

impl<R: Read + Seek, F: Framing> FrameReader<R, F> {
    /// Wraps a stream positioned anywhere; reading starts at its beginning.
    pub(crate) fn new(mut inner: R, framing: F, file: &Path) -> Result<Self, FormatError> {
        let len = inner.seek(SeekFrom::End(0)).map_err(|e| FormatError::io(file, 0, e))?;
        inner
            .seek(SeekFrom::Start(0))
            .map_err(|e| FormatError::io(file, 0, e))?;
        Ok(FrameReader {
            inner,
            framing,
            file: file.to_path_buf(),
            pos: 0,
            inner_pos: 0,
            len,
            buf: Vec::new(),
            scan: Vec::new(),
            warnings: Vec::new(),
            dropped_warnings: 0,
            done: false,
        })
    }

    /// Starts framing at byte `pos` (clamped to the stream length) instead
    /// of the stream start, for formats whose file header is no datagram
    /// (XTF). Call before the first [`FrameReader::next_datagram`].
    pub(crate) fn start_at(&mut self, pos: u64) {
        self.pos = pos.min(self.len);
    }

    /// The file name used in errors.
    pub(crate) fn file(&self) -> &Path {
        &self.file
    }

    /// Stream length in bytes.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    /// Capacity of the datagram buffer (for allocation checks).
    pub(crate) fn buffer_capacity(&self) -> usize {
        self.buf.capacity().max(self.scan.capacity())
    }

    /// Warnings so far.
    pub(crate) fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Moves the warnings out.
    pub(crate) fn take_warnings(&mut self) -> Vec<Warning> {
        std::mem::take(&mut self.warnings)
    }

    /// Records a warning.
    pub(crate) fn warn(&mut self, offset: u64, message: String) {
        if self.warnings.len() < MAX_WARNINGS {
            self.warnings.push(Warning { offset, message });
        } else {
            self.dropped_warnings += 1;
            if let Some(last) = self.warnings.last_mut() {
                last.message = format!("{} more warnings not kept", self.dropped_warnings);
            }
        }
    }

    fn read_at(&mut self, offset: u64, n: usize, scan: bool) -> Result<bool, FormatError> {
        if self.inner_pos != offset {
            self.inner
                .seek(SeekFrom::Start(offset))
                .map_err(|e| FormatError::io(&self.file, offset, e))?;
            self.inner_pos = offset;
        }
        let target = if scan { &mut self.scan } else { &mut self.buf };
        // `n` never exceeds the bytes left in the stream (checked by callers);
        // reserve exactly so the capacity stays within the stream size.
        grow_exact(target, n);
        match self.inner.read_exact(target) {
            Ok(()) => {
                self.inner_pos = offset + n as u64;
                Ok(true)
            }
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                // The stream shrank under us: treat as the end of the file.
                self.inner_pos = u64::MAX;
                Ok(false)
            }
            Err(e) => Err(FormatError::io(&self.file, offset, e)),
        }
    }

    /// The next sound datagram as (offset, bytes), or `None` at the end.
    pub(crate) fn next_datagram(&mut self) -> Result<Option<(u64, &[u8])>, FormatError> {
        Ok(self.advance()?.map(|offset| (offset, self.current())))
    }

    /// The bytes of the datagram [`FrameReader::advance`] last framed.
    pub(crate) fn current(&self) -> &[u8] {
        &self.buf
    }

    /// Frames the next sound datagram and returns its offset (its bytes are
    /// then [`FrameReader::current`]), or `None` at the end.
    pub(crate) fn advance(&mut self) -> Result<Option<u64>, FormatError> {
        loop {
            if self.done {
                return Ok(None);
            }
            let remaining = self.len.saturating_sub(self.pos);
            if remaining == 0 {
                self.done = true;
                return Ok(None);
            }
            if remaining < F::HEAD as u64 {
                let pos = self.pos;
                self.warn(
                    pos,
                    format!("file ends mid-{} ({remaining} bytes left); kept what was read", F::UNIT),
                );
                self.done = true;
                return Ok(None);
            }
            let pos = self.pos;
            if !self.read_at(pos, F::HEAD, false)? {
                self.done = true;
                return Ok(None);
            }
            let reason = match self.framing.total_len(&self.buf[..F::HEAD.min(self.buf.len())]) {
                Some(l) if l >= F::HEAD as u64 && l <= remaining => {
                    let l = l as usize;
                    // Read the rest behind the head already in `buf`.
                    if self.inner_pos != pos + F::HEAD as u64 {
                        self.inner
                            .seek(SeekFrom::Start(pos + F::HEAD as u64))
                            .map_err(|e| FormatError::io(&self.file, pos, e))?;
                    }
                    grow_exact(&mut self.buf, l);
                    match self.inner.read_exact(&mut self.buf[F::HEAD..]) {
                        Ok(()) => self.inner_pos = pos + l as u64,
                        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                            self.inner_pos = u64::MAX;
                            self.warn(pos, format!("stream ended inside a {}", F::UNIT));
                            self.done = true;
                            return Ok(None);
                        }
                        Err(e) => return Err(FormatError::io(&self.file, pos, e)),
                    }
                    match self.framing.verify(&self.buf, pos) {
                        Verdict::Ok => {
                            self.pos = pos + l as u64;
                            return Ok(Some(pos));
                        }
                        Verdict::Skip(msg) => {
                            self.warn(pos, format!("{msg}; {} skipped", F::UNIT));
                            self.pos = pos + l as u64;
                            continue;
                        }
                        Verdict::Resync(msg) => msg,
                    }
                }
                Some(l) if l > remaining => format!(
                    "{} claims {l} bytes but only {remaining} remain (file ends mid-{} or length corrupted)",
                    F::UNIT,
                    F::UNIT
                ),
                _ => format!("no valid {} header", F::UNIT),
            };
            match self.resync(pos + 1)? {
                Some((found, l)) => {
                    self.warn(
                        pos,
                        format!("{reason}; skipped {} bytes to the next valid {}", found - pos, F::UNIT),
                    );
                    self.pos = found + l as u64;
                    return Ok(Some(found));
                }
                None => {
                    self.warn(
                        pos,
                        format!(
                            "{reason}; no valid {} in the last {} bytes; kept what was read",
                            F::UNIT,
                            self.len - pos
                        ),
                    );
                    self.done = true;
                    return Ok(None);
                }
            }
        }
    }

    /// Scans from `from` for the next datagram that frames and verifies and is
    /// followed by another plausible header (or the end of the stream).
    /// On success the datagram is in `self.buf`.
    fn resync(&mut self, from: u64) -> Result<Option<(u64, usize)>, FormatError> {
        let head = F::HEAD;
        let mut start = from;
        while self.len.saturating_sub(start) >= head as u64 {
            let n = (self.len - start).min((SCAN_WINDOW + head - 1) as u64) as usize;
            if !self.read_at(start, n, true)? {
                return Ok(None);
            }
            let mut i = 0usize;
            while i + head <= n {
                let cand = start + i as u64;
                let Some(l) = self.scan.get(i..i + head).and_then(|h| self.framing.total_len(h)) else {
                    i += 1;
                    continue;
                };
                let left = self.len - cand;
                if l >= head as u64 && l <= left {
                    let l = l as usize;
                    if self.read_at(cand, l, false)?
                        && matches!(self.framing.verify(&self.buf, cand), Verdict::Ok)
                        && self.followed_by_header(cand + l as u64)?
                    {
                        // `buf` may have been overwritten by the follow-up check.
                        if self.read_at(cand, l, false)? {
                            return Ok(Some((cand, l)));
                        }
                        return Ok(None);
                    }
                    // Restore the scan window position for the next candidate.
                    self.inner_pos = u64::MAX;
                }
                i += 1;
            }
            start += (n - head + 1) as u64;
        }
        Ok(None)
    }

    fn followed_by_header(&mut self, at: u64) -> Result<bool, FormatError> {
        let left = self.len.saturating_sub(at);
        if left == 0 {
            return Ok(true);
        }
        if left < F::HEAD as u64 {
            return Ok(false);
        }
        if !self.read_at(at, F::HEAD, false)? {
            return Ok(false);
        }
        Ok(self.framing.total_len(&self.buf).is_some_and(|l| l >= F::HEAD as u64))
    }
}
