//! A bounds-checked byte cursor shared by every format reader.
//!
//! Every read checks the remaining length first and returns a
//! [`FormatError::Truncated`] naming the datagram, the field and the absolute
//! byte offset instead of panicking. Counts read from a file must go through
//! [`Cursor::check_count`] before anything is allocated from them, so that an
//! allocation is never larger than the bytes that are actually there.

use crate::FormatError;

/// Byte order of the multi-byte fields in a datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Endian {
    /// Least significant byte first (Kongsberg .all on modern systems, .kmall).
    Little,
    /// Most significant byte first (GSF, old Kongsberg .all).
    Big,
}

/// A read-only, never-panicking cursor over one datagram's bytes.
#[derive(Debug, Clone)]
pub(crate) struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
    /// Absolute file offset of `buf[0]`.
    base: u64,
    endian: Endian,
    /// Datagram name used in error messages.
    datagram: &'static str,
}

macro_rules! read_num {
    ($name:ident, $t:ty, $n:expr) => {
        #[doc = concat!("Reads one `", stringify!($t), "` in the cursor's byte order.")]
        #[inline]
        pub(crate) fn $name(&mut self, field: &'static str) -> Result<$t, FormatError> {
            let b = self.array::<$n>(field)?;
            Ok(match self.endian {
                Endian::Little => <$t>::from_le_bytes(b),
                Endian::Big => <$t>::from_be_bytes(b),
            })
        }
    };
}

impl<'a> Cursor<'a> {
    /// A cursor over `buf`, whose first byte sits at file offset `base`.
    pub(crate) fn new(buf: &'a [u8], base: u64, endian: Endian, datagram: &'static str) -> Self {
        Cursor {
            buf,
            pos: 0,
            base,
            endian,
            datagram,
        }
    }

    /// Bytes not yet read.
    #[inline]
    pub(crate) fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }

    /// Position relative to the start of the buffer.
    #[inline]
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    /// Absolute file offset of the next byte.
    #[inline]
    pub(crate) fn offset(&self) -> u64 {
        self.base + self.pos as u64
    }

    /// The error for a field that does not fit in the remaining bytes.
    ///
    /// Cold and never inlined, so that the reads that may return it stay
    /// small enough to inline into every decoder, whichever codegen unit
    /// the decoder lands in.
    #[cold]
    #[inline(never)]
    pub(crate) fn short(&self, field: &'static str, needed: u64) -> FormatError {
        FormatError::Truncated {
            file: std::path::PathBuf::new(),
            offset: self.offset(),
            datagram: self.datagram.to_string(),
            field,
            needed,
            available: self.remaining() as u64,
        }
    }

    /// An [`FormatError::Invalid`] at the current offset.
    pub(crate) fn invalid(&self, field: &'static str, reason: impl Into<String>) -> FormatError {
        FormatError::Invalid {
            file: std::path::PathBuf::new(),
            offset: self.offset(),
            datagram: self.datagram.to_string(),
            field,
            reason: reason.into(),
        }
    }

    /// Takes the next `n` bytes.
    #[inline]
    pub(crate) fn bytes(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], FormatError> {
        if n > self.remaining() {
            return Err(self.short(field, n as u64));
        }
        let start = self.pos;
        self.pos += n;
        // `start + n <= buf.len()` was checked above; `get` keeps it panic-free anyway.
        self.buf
            .get(start..start + n)
            .ok_or_else(|| self.short(field, n as u64))
    }

    #[inline]
    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], FormatError> {
        let b = self.bytes(N, field)?;
        let mut out = [0u8; N];
        out.copy_from_slice(b);
        Ok(out)
    }

    /// Skips `n` bytes.
    #[inline]
    pub(crate) fn skip(&mut self, n: usize, field: &'static str) -> Result<(), FormatError> {
        self.bytes(n, field).map(|_| ())
    }

    /// Moves to `pos` (relative to the buffer start); it may not pass the end.
    pub(crate) fn seek(&mut self, pos: usize, field: &'static str) -> Result<(), FormatError> {
        if pos > self.buf.len() {
            return Err(FormatError::Truncated {
                file: std::path::PathBuf::new(),
                offset: self.base + pos as u64,
                datagram: self.datagram.to_string(),
                field,
                needed: (pos - self.buf.len()) as u64,
                available: 0,
            });
        }
        self.pos = pos;
        Ok(())
    }

    /// Splits off the next `n` bytes as their own cursor and advances past them.
    pub(crate) fn sub(&mut self, n: usize, field: &'static str) -> Result<Cursor<'a>, FormatError> {
        let base = self.offset();
        let b = self.bytes(n, field)?;
        Ok(Cursor::new(b, base, self.endian, self.datagram))
    }

    /// Checks that `count` items of `item_size` bytes fit in the remaining
    /// bytes. Call this before allocating from a count read from the file.
    pub(crate) fn check_count(&self, count: usize, item_size: usize, field: &'static str) -> Result<(), FormatError> {
        let needed = (count as u64).saturating_mul(item_size as u64);
        if needed > self.remaining() as u64 {
            return Err(self.short(field, needed));
        }
        Ok(())
    }

    /// Reads one byte.
    #[inline]
    pub(crate) fn u8(&mut self, field: &'static str) -> Result<u8, FormatError> {
        Ok(self.array::<1>(field)?[0])
    }

    /// Reads one signed byte.
    #[inline]
    pub(crate) fn i8(&mut self, field: &'static str) -> Result<i8, FormatError> {
        Ok(i8::from_ne_bytes(self.array::<1>(field)?))
    }

    read_num!(u16, u16, 2);
    read_num!(i16, i16, 2);
    read_num!(u32, u32, 4);
    read_num!(i32, i32, 4);
    read_num!(f32, f32, 4);
    read_num!(f64, f64, 8);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_and_bounds() {
        let data = [1u8, 0, 2, 0, 0, 0, 0xff];
        let mut c = Cursor::new(&data, 100, Endian::Little, "test");
        assert_eq!(c.u16("a").ok(), Some(1));
        assert_eq!(c.u32("b").ok(), Some(2));
        assert_eq!(c.offset(), 106);
        assert!(matches!(
            c.u16("c"),
            Err(FormatError::Truncated {
                offset: 106,
                needed: 2,
                available: 1,
                ..
            })
        ));
        assert_eq!(c.i8("d").ok(), Some(-1));
        assert!(c.u8("e").is_err());
        assert!(c.check_count(usize::MAX, 8, "f").is_err());
        let mut b = Cursor::new(&data, 0, Endian::Big, "test");
        assert_eq!(b.u16("a").ok(), Some(256));
        assert!(b.seek(8, "s").is_err());
        assert!(b.seek(7, "s").is_ok());
        assert_eq!(b.remaining(), 0);
    }
}
