//! The impulse method's kernels kept on disk between runs: a file per kernel, named by a
//! SHA-256 of every number the kernel depends on, written whole or not at all, checked by its own
//! digest when read.

use super::{ImpulseKernel, KernelInputs, KernelSummary};
use crate::dynamics::disk_cache::{KeyHasher, Reader, seal, unseal};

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
    let mut h = KeyHasher::new();
    let f = |x: &f64| x.to_bits();
    h.words(b"format", [CACHE_VERSION as u64]);
    h.matrices(system);
    h.words(
        b"damping",
        [system.damping.mass_per_s, system.damping.stiffness_s]
            .iter()
            .map(f),
    );
    for row in &outputs.rows {
        h.words(
            b"output",
            row.iter().flat_map(|&(i, v)| [i as u64, v.to_bits()]),
        );
    }
    for b in patterns {
        h.words(
            b"pattern",
            b.iter().flat_map(|&(i, v)| [i as u64, v.to_bits()]),
        );
    }
    if let Some(m) = modes {
        h.words(b"omega", m.omega_rad_s.iter().map(f));
        for phi in &m.shapes {
            h.words(b"shape", phi.iter().map(f));
        }
    }
    h.words(
        b"scheme",
        [dt, p.beta, p.gamma, p.alpha_m, p.alpha_f, length.tolerance]
            .iter()
            .map(f)
            .chain([length.max_lags as u64]),
    );
    h.finish()
}

/// The cache file's format version (part of the key).
const CACHE_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"BRASHKRN";

/// The file: magic, version, key, the summary, the kernel, then the SHA-256 of all before it.
pub(super) fn encode(kernel: &ImpulseKernel, key: &[u8; 32]) -> Vec<u8> {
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
    seal(out)
}

/// The kernel in `bytes` if they are a whole, undamaged file of this key and these sizes.
pub(super) fn decode(
    bytes: &[u8],
    key: &[u8; 32],
    outputs: usize,
    patterns: usize,
) -> Option<ImpulseKernel> {
    let body = unseal(bytes)?;
    let mut r = Reader::new(body);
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
