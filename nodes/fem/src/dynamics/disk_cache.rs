//! What the FEM keeps on disk between runs (the impulse kernels, the lowest modes): files named
//! by a SHA-256 of every number their content depends on, written whole or not at all (a
//! temporary file renamed), sealed with the SHA-256 of their bytes and checked against it when
//! read.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use sha2::{Digest, Sha256};

use super::LinearSystem;

/// A SHA-256 over labelled runs of 64-bit words (each run's length goes in after it, so two
/// runs cannot be read as one): the cache keys.
pub(crate) struct KeyHasher {
    hasher: Sha256,
    block: Vec<u8>,
}

impl KeyHasher {
    /// An empty key.
    pub(crate) fn new() -> KeyHasher {
        KeyHasher {
            hasher: Sha256::new(),
            block: Vec::with_capacity(8 * 4096),
        }
    }

    /// Adds the run `values` under `label`.
    pub(crate) fn words(&mut self, label: &[u8], values: impl IntoIterator<Item = u64>) {
        self.hasher.update(label);
        let mut count = 0u64;
        self.block.clear();
        for v in values {
            self.block.extend_from_slice(&v.to_le_bytes());
            count += 1;
            if self.block.len() == self.block.capacity() {
                self.hasher.update(&self.block);
                self.block.clear();
            }
        }
        self.hasher.update(&self.block);
        self.hasher.update(count.to_le_bytes());
    }

    /// Adds the structure's matrices: K's and M's shared sparsity pattern and values.
    pub(crate) fn matrices(&mut self, system: &LinearSystem) {
        let (cols, rows) = system.pattern.raw();
        self.words(b"col_ptr", cols.iter().map(|&c| c as u64));
        self.words(b"row_idx", rows.iter().map(|&r| r as u64));
        self.words(b"stiffness", system.stiffness.iter().map(|x| x.to_bits()));
        self.words(b"mass", system.mass.iter().map(|x| x.to_bits()));
    }

    /// The key.
    pub(crate) fn finish(self) -> [u8; 32] {
        self.hasher.finalize().into()
    }
}

/// The first 16 bytes of `key` in hexadecimal: the file name's part.
pub(crate) fn key_hex(key: &[u8; 32]) -> String {
    key.iter().take(16).map(|b| format!("{b:02x}")).collect()
}

/// `body` with its SHA-256 appended.
pub(crate) fn seal(mut body: Vec<u8>) -> Vec<u8> {
    let digest: [u8; 32] = Sha256::digest(&body).into();
    body.extend_from_slice(&digest);
    body
}

/// The body of a sealed file, if its digest matches (else it is damaged).
pub(crate) fn unseal(bytes: &[u8]) -> Option<&[u8]> {
    let body_len = bytes.len().checked_sub(32)?;
    let (body, digest) = bytes.split_at(body_len);
    (Sha256::digest(body).as_slice() == digest).then_some(body)
}

/// Reads a file's fields in order.
pub(crate) struct Reader<'a> {
    body: &'a [u8],
    /// Bytes read so far.
    pub(crate) at: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `body`.
    pub(crate) fn new(body: &'a [u8]) -> Reader<'a> {
        Reader { body, at: 0 }
    }

    /// The next `n` bytes.
    pub(crate) fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.body.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }

    /// The next little-endian 64-bit word.
    pub(crate) fn word(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    /// The next `n` words as `f64`s.
    pub(crate) fn floats(&mut self, n: usize) -> Option<Vec<f64>> {
        let bytes = self.take(n.checked_mul(8)?)?;
        Some(
            bytes
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
                .collect(),
        )
    }

    /// Whether every byte has been read.
    pub(crate) fn at_end(&self) -> bool {
        self.at == self.body.len()
    }
}

/// Writes the file whole or not at all: into a temporary file beside it (its name this
/// process's and this call's own, so that two writers of one file never share it), then
/// renamed.
pub(crate) fn store(dir: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static WRITES: AtomicU64 = AtomicU64::new(0);
    std::fs::create_dir_all(dir)?;
    let tmp = dir.join(format!(
        ".{}.{}.{}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("cache"),
        std::process::id(),
        WRITES.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}
