//! A streaming base64 encoder (RFC 4648, standard alphabet, `=` padding): a few lines, so
//! not worth a dependency.

use std::io::Write;

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Encodes everything written to it into `inner`; call [`Base64::finish`] to pad.
pub(crate) struct Base64<W: Write> {
    inner: W,
    pending: [u8; 3],
    npending: usize,
    out: Vec<u8>,
}

impl<W: Write> Base64<W> {
    pub(crate) fn new(inner: W) -> Self {
        Base64 {
            inner,
            pending: [0; 3],
            npending: 0,
            out: Vec::with_capacity(1 << 16),
        }
    }

    fn encode3(out: &mut Vec<u8>, b: [u8; 3], n: usize) {
        let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        out.push(ALPHABET[(v >> 18) as usize & 63]);
        out.push(ALPHABET[(v >> 12) as usize & 63]);
        out.push(if n > 1 {
            ALPHABET[(v >> 6) as usize & 63]
        } else {
            b'='
        });
        out.push(if n > 2 {
            ALPHABET[v as usize & 63]
        } else {
            b'='
        });
    }

    /// Pads the last group and returns the inner writer.
    pub(crate) fn finish(mut self) -> std::io::Result<W> {
        if self.npending > 0 {
            let mut b = [0u8; 3];
            b[..self.npending].copy_from_slice(&self.pending[..self.npending]);
            Self::encode3(&mut self.out, b, self.npending);
        }
        self.inner.write_all(&self.out)?;
        Ok(self.inner)
    }
}

impl<W: Write> Write for Base64<W> {
    fn write(&mut self, mut buf: &[u8]) -> std::io::Result<usize> {
        let len = buf.len();
        while self.npending > 0 && self.npending < 3 && !buf.is_empty() {
            self.pending[self.npending] = buf[0];
            self.npending += 1;
            buf = &buf[1..];
        }
        if self.npending == 3 {
            Self::encode3(&mut self.out, self.pending, 3);
            self.npending = 0;
        }
        if self.npending > 0 {
            // `buf` is used up and the group is still partial.
            return Ok(len);
        }
        let mut chunks = buf.chunks_exact(3);
        for c in &mut chunks {
            Self::encode3(&mut self.out, [c[0], c[1], c[2]], 3);
            if self.out.len() >= 1 << 16 {
                self.inner.write_all(&self.out)?;
                self.out.clear();
            }
        }
        let rest = chunks.remainder();
        self.pending[..rest.len()].copy_from_slice(rest);
        self.npending = rest.len();
        Ok(len)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.write_all(&self.out)?;
        self.out.clear();
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enc(parts: &[&[u8]]) -> String {
        let mut b = Base64::new(Vec::new());
        for p in parts {
            b.write_all(p).unwrap();
        }
        String::from_utf8(b.finish().unwrap()).unwrap()
    }

    #[test]
    fn matches_rfc4648_vectors_in_any_split() {
        assert_eq!(enc(&[b""]), "");
        assert_eq!(enc(&[b"f"]), "Zg==");
        assert_eq!(enc(&[b"fo"]), "Zm8=");
        assert_eq!(enc(&[b"foo"]), "Zm9v");
        assert_eq!(enc(&[b"foob"]), "Zm9vYg==");
        assert_eq!(enc(&[b"fooba"]), "Zm9vYmE=");
        assert_eq!(enc(&[b"foobar"]), "Zm9vYmFy");
        assert_eq!(enc(&[b"f", b"o", b"o", b"ba", b"r"]), "Zm9vYmFy");
        assert_eq!(enc(&[b"fooba", b"r"]), "Zm9vYmFy");
    }
}
