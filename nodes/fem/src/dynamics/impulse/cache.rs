//! The impulse method's kernels kept on disk between runs: a file per kernel, named by a
//! SHA-256 of every number the kernel depends on, written whole or not at all, checked by its own
//! digest when read.

use std::path::Path;

use super::{ImpulseKernel, KernelInputs, KernelSummary};

/// What a cached kernel depends on, hashed (SHA-256): the structure's matrices and damping, the
/// outputs, the load patterns, the kept modes, the step, the scheme and the kernel's length
/// settings, with the file format's version.
pub(super) fn cache_key(inputs: &KernelInputs) -> [u8; 32] {
    let KernelInputs {
        system,
        outputs,
        patterns,
        modes,
        dt,
        scheme: p,
        length,
    } = *inputs;
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    let mut words = |label: &[u8], values: &mut dyn Iterator<Item = u64>| {
        h.update(label);
        let mut count = 0u64;
        let mut block = Vec::with_capacity(8 * 4096);
        for v in values {
            block.extend_from_slice(&v.to_le_bytes());
            count += 1;
            if block.len() == block.capacity() {
                h.update(&block);
                block.clear();
            }
        }
        h.update(&block);
        h.update(count.to_le_bytes());
    };
    let f = |x: &f64| x.to_bits();
    words(b"format", &mut [CACHE_VERSION as u64].into_iter());
    let (cols, rows) = system.pattern.raw();
    words(b"col_ptr", &mut cols.iter().map(|&c| c as u64));
    words(b"row_idx", &mut rows.iter().map(|&r| r as u64));
    words(b"stiffness", &mut system.stiffness.iter().map(f));
    words(b"mass", &mut system.mass.iter().map(f));
    words(
        b"damping",
        &mut [system.damping.mass_per_s, system.damping.stiffness_s]
            .iter()
            .map(f),
    );
    for row in &outputs.rows {
        words(
            b"output",
            &mut row.iter().flat_map(|&(i, v)| [i as u64, v.to_bits()]),
        );
    }
    for b in patterns {
        words(
            b"pattern",
            &mut b.iter().flat_map(|&(i, v)| [i as u64, v.to_bits()]),
        );
    }
    if let Some(m) = modes {
        words(b"omega", &mut m.omega_rad_s.iter().map(f));
        for phi in &m.shapes {
            words(b"shape", &mut phi.iter().map(f));
        }
    }
    words(
        b"scheme",
        &mut [dt, p.beta, p.gamma, p.alpha_m, p.alpha_f, length.tolerance]
            .iter()
            .map(f)
            .chain([length.max_lags as u64]),
    );
    h.finalize().into()
}

/// The cache file's format version (part of the key).
const CACHE_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"BRASHKRN";

/// The file: magic, version, key, the summary, the kernel, then the SHA-256 of all before it.
pub(super) fn encode(kernel: &ImpulseKernel, key: &[u8; 32]) -> Vec<u8> {
    use sha2::{Digest, Sha256};
    let s = &kernel.summary;
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&CACHE_VERSION.to_le_bytes());
    out.extend_from_slice(key);
    for v in [
        kernel.reversed.len() as u64,
        kernel.patterns as u64,
        s.lags as u64,
        s.modes as u64,
        s.converged as u64,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [s.length_s, s.tail_ratio, s.seconds] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for rev in &kernel.reversed {
        for v in rev {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    let digest: [u8; 32] = Sha256::digest(&out).into();
    out.extend_from_slice(&digest);
    out
}

/// The kernel in `bytes` if they are a whole, undamaged file of this key and these sizes.
pub(super) fn decode(
    bytes: &[u8],
    key: &[u8; 32],
    outputs: usize,
    patterns: usize,
) -> Option<ImpulseKernel> {
    use sha2::{Digest, Sha256};
    let body_len = bytes.len().checked_sub(32)?;
    let (body, digest) = bytes.split_at(body_len);
    if Sha256::digest(body).as_slice() != digest {
        return None;
    }
    let mut r = Reader { body, at: 0 };
    if r.take(8)? != MAGIC || r.take(4)? != CACHE_VERSION.to_le_bytes() || r.take(32)? != key {
        return None;
    }
    let (count, np, lags, modes, converged) =
        (r.word()?, r.word()?, r.word()?, r.word()?, r.word()?);
    let (length_s, tail_ratio, seconds) = (
        f64::from_bits(r.word()?),
        f64::from_bits(r.word()?),
        f64::from_bits(r.word()?),
    );
    if count != outputs as u64 || np != patterns as u64 {
        return None;
    }
    let per_output = usize::try_from(lags).ok()?.checked_mul(patterns)?;
    if body.len()
        != r.at
            .checked_add(per_output.checked_mul(outputs)?.checked_mul(8)?)?
    {
        return None;
    }
    let reversed = (0..outputs)
        .map(|_| {
            (0..per_output)
                .map(|_| r.word().map(f64::from_bits))
                .collect::<Option<Vec<f64>>>()
        })
        .collect::<Option<Vec<_>>>()?;
    Some(ImpulseKernel {
        reversed,
        patterns,
        summary: KernelSummary {
            lags: lags as usize,
            length_s,
            tail_ratio,
            converged: converged != 0,
            modes: modes as usize,
            patterns,
            seconds,
            computed: 1,
            from_cache: false,
        },
    })
}

/// Reads a cache file's fields in order.
struct Reader<'a> {
    body: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.body.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }

    fn word(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

/// Writes the file whole or not at all: into a temporary file beside it, then renamed.
pub(super) fn store(dir: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        path.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("kernel"),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}
