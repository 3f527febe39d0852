//! The lowest modes kept on disk between runs: on the paper's ship (158 292 dofs, 100 modes)
//! the Lanczos solve is most of the FEM's set-up — about 55 s of its 75 on the 2-core test
//! machine — and every run of a study, a preview or a rerun asks for the same modes of the
//! same structure. A file per solve, named by a SHA-256 of every number the modes depend on
//! (the matrices' pattern, K and M, the count, the shift and the tolerance), holds the
//! frequencies and the shapes bit for bit: a run that reads it has the same modes, so the same
//! damping, kernel and stresses, as one that solved for them. A damaged or mismatching file is
//! ignored and replaced. A file is 8 bytes per mode and degree of freedom (127 MB for the
//! paper's ship).

use std::path::Path;

use super::LinearSystem;
use super::disk_cache::{KeyHasher, Reader, key_hex, seal, store, unseal};
use super::lanczos::{Modes, ModesError, lowest_modes};

/// The cache file's format version (part of the key).
const FORMAT: u64 = 1;
const MAGIC: &[u8; 8] = b"BRASHMOD";

/// Where the modes came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModesSource {
    /// Solved for (no cache, or none of these modes in it).
    Solved,
    /// Read from the cache.
    Cache,
}

/// [`lowest_modes`] kept in the directory `cache` between runs: the `count` lowest modes of
/// `system` with shift `shift` (rad²/s²) to relative residual `tolerance`, read from the file
/// an earlier solve of the same inputs wrote (the same bits), else solved for and stored. A
/// cache that cannot be written only costs the next run the solve again (said on stderr).
pub fn lowest_modes_cached(
    cache: Option<&Path>,
    system: &LinearSystem,
    count: usize,
    shift: f64,
    tolerance: f64,
) -> Result<(Modes, ModesSource), ModesError> {
    let Some(dir) = cache else {
        return Ok((
            lowest_modes(system, count, shift, tolerance)?,
            ModesSource::Solved,
        ));
    };
    let key = key(system, count, shift, tolerance);
    let path = dir.join(format!("modes-{}.bin", key_hex(&key)));
    let dofs = system.pattern.dim();
    if let Ok(bytes) = std::fs::read(&path) {
        if let Some(modes) = decode(&bytes, &key, count, dofs) {
            return Ok((modes, ModesSource::Cache));
        }
        eprintln!(
            "fem: the modes cache file {} is damaged or not these modes': solving again",
            path.display()
        );
    }
    let modes = lowest_modes(system, count, shift, tolerance)?;
    if let Err(e) = store(dir, &path, &encode(&modes, &key)) {
        eprintln!(
            "fem: could not keep the modes in {}: {e} (the next run solves for them again)",
            dir.display()
        );
    }
    Ok((modes, ModesSource::Solved))
}

/// What the modes depend on, hashed.
fn key(system: &LinearSystem, count: usize, shift: f64, tolerance: f64) -> [u8; 32] {
    let mut h = KeyHasher::new();
    h.words(b"format", [FORMAT]);
    h.matrices(system);
    h.words(
        b"solve",
        [count as u64, shift.to_bits(), tolerance.to_bits()],
    );
    h.finish()
}

/// The file: magic, format, key, count, dofs, Lanczos steps, the frequencies, the shapes, then
/// the SHA-256 of all before it.
fn encode(modes: &Modes, key: &[u8; 32]) -> Vec<u8> {
    let dofs = modes.shapes.first().map_or(0, Vec::len);
    let mut out = Vec::with_capacity(80 + 8 * modes.omega_rad_s.len() * (dofs + 1));
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(key);
    for v in [modes.omega_rad_s.len(), dofs, modes.steps] {
        out.extend_from_slice(&(v as u64).to_le_bytes());
    }
    for v in modes
        .omega_rad_s
        .iter()
        .chain(modes.shapes.iter().flatten())
    {
        out.extend_from_slice(&v.to_le_bytes());
    }
    seal(out)
}

/// The modes in `bytes` if they are a whole, undamaged file of this key and these sizes.
fn decode(bytes: &[u8], key: &[u8; 32], count: usize, dofs: usize) -> Option<Modes> {
    let mut r = Reader::new(unseal(bytes)?);
    if r.take(8)? != MAGIC || r.word()? != FORMAT || r.take(32)? != key {
        return None;
    }
    if r.word()? != count as u64 || r.word()? != dofs as u64 {
        return None;
    }
    let steps = usize::try_from(r.word()?).ok()?;
    let omega_rad_s = r.floats(count)?;
    let shapes = (0..count)
        .map(|_| r.floats(dofs))
        .collect::<Option<Vec<_>>>()?;
    r.at_end().then_some(Modes {
        omega_rad_s,
        shapes,
        steps,
    })
}
