//! The prediction cache: a content hash of everything a solve depends on (geometry,
//! thickness, Poisson ratio, the reference curvature actually used, solver settings and the
//! code's cache version), and JSON records stored under `DIR/.cache/`.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Bump when the solver's output for the same inputs changes.
/// 2: the round-off floor counts as convergence, overcurved seeds for arcs (2026-12-13).
/// 3: centred starts, step expansion, the one-law transition model (nucleation candidates,
///    analytic regime and thickness thresholds) (2026-12-13, later).
/// 4: analytic.lambda_revolution, the finite-thickness toroidal state (2026-12-13, fifth session).
/// 5: toroidal-regime arcs start from the torus (2026-12-13, fifth session).
pub const CACHE_VERSION: u32 = 5;

/// A 128-bit FNV-1a hash (two 64-bit lanes with different offsets), hex encoded. Not
/// cryptographic: it only has to tell inputs apart.
#[derive(Debug, Clone)]
pub struct Hasher {
    a: u64,
    b: u64,
}

impl Default for Hasher {
    fn default() -> Self {
        Hasher {
            a: 0xcbf2_9ce4_8422_2325,
            b: 0x6c62_272e_07bb_0142,
        }
    }
}

impl Hasher {
    pub fn bytes(&mut self, data: &[u8]) -> &mut Self {
        for &x in data {
            self.a = (self.a ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3);
            self.b = (self.b ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3 ^ 0x5bd1_e995);
        }
        self
    }
    /// A labelled value, so that fields cannot shift into each other.
    pub fn field(&mut self, name: &str, value: &str) -> &mut Self {
        self.bytes(name.as_bytes())
            .bytes(b"=")
            .bytes(value.as_bytes())
            .bytes(b";")
    }
    /// An f64 by its bits (exact).
    pub fn f64(&mut self, name: &str, v: f64) -> &mut Self {
        self.field(name, &format!("{:016x}", v.to_bits()))
    }
    pub fn hex(&self) -> String {
        format!("{:016x}{:016x}", self.a, self.b)
    }
}

/// Where a record with this key lives.
pub fn path_for(dir: &Path, key: &str) -> PathBuf {
    dir.join(".cache").join(format!("{key}.json"))
}

/// Read a cached record, if present and readable.
pub fn load(dir: &Path, key: &str) -> Option<String> {
    std::fs::read_to_string(path_for(dir, key)).ok()
}

/// Store a record atomically.
pub fn store(dir: &Path, key: &str, json: &str) -> Result<()> {
    let p = path_for(dir, key);
    let d = p.parent().unwrap_or(dir);
    std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
    crate::io::write_atomic(&p, json.as_bytes())
}
