//! [`McapOptions`] and [`RecordRate`]: what the MCAP recorder keeps and how it writes.

use std::num::NonZeroU32;

use crate::RecordError;

/// Which samples [`McapRecorder`](crate::McapRecorder) keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RecordRate {
    /// Every sample passed to `record`.
    EveryStep,
    /// The 1st, (k+1)-th, (2k+1)-th ... sample.
    EveryNth(NonZeroU32),
    /// The first sample in each simulation-time bucket of length `1/hz` (from t = 0).
    Hz(f64),
}

/// Options of [`McapRecorder`](crate::McapRecorder). Start from [`McapOptions::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct McapOptions {
    /// Which samples to keep (default: every step).
    pub rate: RecordRate,
    /// Target uncompressed chunk size in bytes (default 1 MiB).
    pub chunk_size: u64,
    /// Close the current chunk and flush the sink at least every this many **simulation** seconds
    /// (default 1 s). A killed run then loses at most about this much. `None`: only by size.
    pub flush_interval_s: Option<f64>,
    /// Compress chunks with zstd (default `true`). `false` stores them uncompressed: cheaper per
    /// sample, several times larger.
    pub compress: bool,
    /// zstd level; 0 means zstd's default (3).
    pub zstd_level: u32,
    /// Contact arrow length per newton of normal force (m/N, default 0.005).
    pub contact_arrow_m_per_n: f64,
    /// Longest contact arrow (m, default 0.3). The shortest is 2 cm, so that zero-force contacts show.
    pub contact_arrow_max_m: f64,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            rate: RecordRate::EveryStep,
            chunk_size: mcap::WriteOptions::DEFAULT_CHUNK_SIZE,
            flush_interval_s: Some(1.0),
            compress: true,
            zstd_level: 0,
            contact_arrow_m_per_n: 0.005,
            contact_arrow_max_m: 0.3,
        }
    }
}

impl McapOptions {
    pub(super) fn validate(&self) -> Result<(), RecordError> {
        let bad = |reason: &str| {
            Err(RecordError::InvalidOptions {
                reason: reason.to_owned(),
            })
        };
        if let RecordRate::Hz(hz) = self.rate {
            if !(hz.is_finite() && hz > 0.0) {
                return bad("rate in Hz must be finite and > 0");
            }
        }
        if self.chunk_size == 0 {
            return bad("chunk_size must be > 0");
        }
        if let Some(dt) = self.flush_interval_s {
            if !(dt.is_finite() && dt > 0.0) {
                return bad("flush_interval_s must be finite and > 0");
            }
        }
        if !(self.contact_arrow_m_per_n.is_finite() && self.contact_arrow_m_per_n >= 0.0) {
            return bad("contact_arrow_m_per_n must be finite and >= 0");
        }
        if !(self.contact_arrow_max_m.is_finite() && self.contact_arrow_max_m > 0.0) {
            return bad("contact_arrow_max_m must be finite and > 0");
        }
        Ok(())
    }

    pub(super) fn rate_text(&self) -> String {
        match self.rate {
            RecordRate::EveryStep => "every step".to_owned(),
            RecordRate::EveryNth(k) => format!("every {k}th step"),
            RecordRate::Hz(hz) => format!("{hz} Hz of simulation time"),
        }
    }
}
