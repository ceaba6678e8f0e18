//! Little-endian byte records: the reader of Adam's state (`adam.rs`) and of the gradient
//! shards' messages (`shards.rs`), and the writer of the latter. A record that ends early or
//! claims more than it holds is an error naming the record.

use crate::TrainError;

/// Reads a record front to back.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    /// What the record is, for errors ("the optimizer state").
    what: &'static str,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`, a record called `what`.
    pub fn new(bytes: &'a [u8], what: &'static str) -> Self {
        Reader { bytes, at: 0, what }
    }

    /// The next `n` bytes.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], TrainError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| TrainError::Corrupted(format!("{} ends early", self.what)))?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    /// A `u64`.
    pub fn u64(&mut self) -> Result<u64, TrainError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }

    /// A `u64` that counts something in memory: at most `max`.
    pub fn count(&mut self, max: usize) -> Result<usize, TrainError> {
        let n = self.u64()?;
        usize::try_from(n)
            .ok()
            .filter(|&n| n <= max)
            .ok_or_else(|| TrainError::Corrupted(format!("{} counts {n}, over {max}", self.what)))
    }

    /// `n` `f32`s.
    pub fn floats(&mut self, n: usize) -> Result<Vec<f32>, TrainError> {
        let len = n
            .checked_mul(4)
            .ok_or_else(|| TrainError::Corrupted(format!("{} is too large", self.what)))?;
        Ok(self
            .take(len)?
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// Fails unless every byte was read.
    pub fn finish(&self) -> Result<(), TrainError> {
        if self.at == self.bytes.len() {
            Ok(())
        } else {
            Err(TrainError::Corrupted(format!(
                "{} bytes follow {}",
                self.bytes.len() - self.at,
                self.what
            )))
        }
    }
}

/// Appends to a record.
#[derive(Default)]
pub(crate) struct Writer(pub Vec<u8>);

impl Writer {
    /// A `u64`.
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    /// A length or index.
    pub fn count(&mut self, v: usize) {
        self.u64(v as u64);
    }

    /// `f32`s, without their count.
    pub fn floats(&mut self, v: &[f32]) {
        self.0.reserve(v.len() * 4);
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
}
