//! The one streaming datagram reader of the four formats: a [`FrameReader`]
//! over a format's framing rules, and the format's [`Decode`] to turn each
//! framed datagram into its typed struct. The formats' readers
//! ([`crate::all::Reader`], [`crate::kmall::Reader`], [`crate::gsf::Reader`],
//! [`crate::xtf::Reader`]) are this reader with their decoder.

use std::fs;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

use crate::framing::{FrameReader, Framing};
use crate::{FormatError, Warning};

/// How one format turns its framed datagrams into typed structs:
/// implemented by the formats' decoders ([`crate::all::Decoder`],
/// [`crate::kmall::Decoder`], [`crate::gsf::Decoder`],
/// [`crate::xtf::Decoder`]) for [`DatagramReader`]. Its framing is private
/// to this crate, so it cannot be implemented outside it.
pub trait Decode: Sized {
    /// What one datagram decodes into ([`crate::all::Datagram`],
    /// [`crate::kmall::Datagram`], [`crate::gsf::Record`],
    /// [`crate::xtf::Packet`]).
    type Datagram;

    /// The format's framing rules (their [`Framing::UNIT`], "datagram",
    /// "record" or "packet", also names the unit in the reader's warnings).
    #[doc(hidden)]
    type Framing: Framing;

    /// Reads what comes before the first datagram (XTF's file header, the
    /// `.all` byte order) from `inner`, positioned where the caller left
    /// it; `file` names the stream in errors.
    #[doc(hidden)]
    fn start<R: Read + Seek>(inner: &mut R, file: &Path) -> Result<Start<Self>, FormatError>;

    /// Decodes one complete datagram that `framing` framed and verified
    /// (`dgm` from its first byte; `offset` is its position in the file).
    #[doc(hidden)]
    fn decode(&mut self, dgm: &[u8], offset: u64, framing: &Self::Framing) -> Result<Self::Datagram, FormatError>;
}

/// What [`Decode::start`] found before the first datagram.
#[derive(Debug)]
pub struct Start<D: Decode> {
    /// The framing rules for this stream.
    pub(crate) framing: D::Framing,
    /// The decoder, with whatever the start told it.
    pub(crate) decoder: D,
    /// Byte offset of the first datagram.
    pub(crate) at: u64,
    /// Problems met on the way, as (offset, message), kept as warnings.
    pub(crate) notes: Vec<(u64, String)>,
}

impl<D: Decode> Start<D> {
    /// Datagrams from byte 0, nothing to report.
    pub(crate) fn new(framing: D::Framing, decoder: D) -> Self {
        Start {
            framing,
            decoder,
            at: 0,
            notes: Vec::new(),
        }
    }
}

/// Streaming reader of one format's datagrams over any seekable byte source.
///
/// Datagrams are read one at a time into a reused buffer (no whole-file
/// buffering) and decoded by the format's [`Decode`]. Damaged datagrams are
/// skipped with a [`Warning`], damaged framing is re-synchronised, and a
/// file that ends mid-datagram ends the stream with a warning, keeping what
/// was read. A datagram whose framing is sound but whose content does not
/// decode is skipped with a warning ending in "; datagram skipped"
/// ("record" for GSF, "packet" for XTF).
#[derive(Debug)]
pub struct DatagramReader<R, D: Decode> {
    frames: FrameReader<R, D::Framing>,
    decoder: D,
}

impl<D: Decode> DatagramReader<BufReader<fs::File>, D> {
    /// Opens a file with a 256 KiB buffered reader.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let f = fs::File::open(path).map_err(|e| FormatError::io(path, 0, e))?;
        Self::new(BufReader::with_capacity(256 * 1024, f), path)
    }

    /// Reads the whole file at `path` into a `G` (a format's whole-file
    /// grouping), filing every decoded datagram with `push`; returns it, the
    /// decoder (with what it learnt, e.g. XTF's file header) and the
    /// warnings.
    pub(crate) fn read_file<G: Default>(
        path: &Path,
        push: impl Fn(&mut G, D::Datagram),
    ) -> Result<(G, D, Vec<Warning>), FormatError> {
        let mut r = Self::open(path)?;
        let mut out = G::default();
        while let Some(d) = r.next_datagram()? {
            push(&mut out, d);
        }
        let warnings = r.take_warnings();
        Ok((out, r.decoder, warnings))
    }
}

impl<R: Read + Seek, D: Decode> DatagramReader<R, D> {
    /// Wraps a seekable source; `name` is used in errors. What precedes the
    /// datagrams is read first (the `.all` byte order, XTF's file header).
    pub fn new(mut inner: R, name: impl AsRef<Path>) -> Result<Self, FormatError> {
        let name = name.as_ref();
        let start = D::start(&mut inner, name)?;
        let mut frames = FrameReader::new(inner, start.framing, name)?;
        frames.start_at(start.at);
        for (offset, message) in start.notes {
            frames.warn(offset, message);
        }
        Ok(DatagramReader {
            frames,
            decoder: start.decoder,
        })
    }

    /// The framing rules in use.
    pub(crate) fn framing(&self) -> &D::Framing {
        &self.frames.framing
    }

    /// The decoder, with the state it keeps between datagrams.
    pub(crate) fn decoder(&self) -> &D {
        &self.decoder
    }

    /// The next framed and verified datagram as (offset, bytes), not
    /// decoded, or `None` at the end.
    pub fn next_raw(&mut self) -> Result<Option<(u64, &[u8])>, FormatError> {
        self.frames.next_datagram()
    }

    /// The next decoded datagram, or `None` at the end. A datagram whose
    /// content does not decode is skipped with a warning.
    pub fn next_datagram(&mut self) -> Result<Option<D::Datagram>, FormatError> {
        loop {
            let Some(offset) = self.frames.advance()? else {
                return Ok(None);
            };
            match self.decoder.decode(self.frames.current(), offset, &self.frames.framing) {
                Ok(d) => return Ok(Some(d)),
                Err(e) => {
                    let e = e.with_file(self.frames.file());
                    let off = e.offset().unwrap_or(0);
                    let unit = <D::Framing as Framing>::UNIT;
                    self.frames.warn(off, format!("{e}; {unit} skipped"));
                }
            }
        }
    }

    /// Warnings collected so far (skipped bytes, bad checksums, truncation).
    pub fn warnings(&self) -> &[Warning] {
        self.frames.warnings()
    }

    /// Moves the collected warnings out.
    pub fn take_warnings(&mut self) -> Vec<Warning> {
        self.frames.take_warnings()
    }

    /// Size of the underlying stream in bytes.
    pub fn stream_len(&self) -> u64 {
        self.frames.len()
    }

    /// Largest buffer capacity used so far, bytes (never more than the stream size).
    pub fn buffer_capacity(&self) -> usize {
        self.frames.buffer_capacity()
    }

    /// File name given at construction.
    pub fn file(&self) -> &Path {
        self.frames.file()
    }
}

impl<R: Read + Seek, D: Decode> Iterator for DatagramReader<R, D> {
    type Item = Result<D::Datagram, FormatError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_datagram().transpose()
    }
}
