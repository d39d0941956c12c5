//! Flush-to-zero / denormals-are-zero for the simulation thread.
//!
//! A balanced (gravity-compensated) arm produces subnormal floats in the solver; on x86_64 each
//! one costs a micro-code assist, and ecosystem.md §3c measured a 2.4× slower step without
//! FTZ/DAZ. The mode is per thread, so it is switched on for the duration of a step by a guard
//! that restores the caller's MXCSR afterwards: the controller's own arithmetic is untouched.

/// While alive, sets the FTZ (bit 15) and DAZ (bit 6) flags of MXCSR on the current thread;
/// dropping it restores the previous MXCSR. A no-op on other architectures.
///
/// ```
/// let guard = singular_sim::FlushDenormals::new();
/// // ... step the physics ...
/// drop(guard);
/// ```
#[derive(Debug)]
#[must_use = "the mode is restored when the guard is dropped"]
pub struct FlushDenormals {
    #[cfg(target_arch = "x86_64")]
    saved: u32,
}

#[cfg(target_arch = "x86_64")]
const FTZ_DAZ: u32 = 0x8040;

#[cfg(target_arch = "x86_64")]
fn read_mxcsr() -> u32 {
    let mut csr: u32 = 0;
    // SAFETY: stmxcsr stores the 32-bit MXCSR register to the given, valid, aligned address.
    unsafe {
        std::arch::asm!("stmxcsr [{}]", in(reg) &mut csr as *mut u32, options(nostack, preserves_flags));
    }
    csr
}

#[cfg(target_arch = "x86_64")]
fn write_mxcsr(csr: u32) {
    // SAFETY: ldmxcsr loads MXCSR from a valid address; only the FTZ/DAZ bits are ever changed
    // from a value previously read, so no reserved bit is set (which would fault).
    unsafe {
        std::arch::asm!("ldmxcsr [{}]", in(reg) &csr as *const u32, options(nostack, preserves_flags, readonly));
    }
}

impl FlushDenormals {
    /// Switches FTZ/DAZ on for the current thread.
    pub fn new() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let saved = read_mxcsr();
            write_mxcsr(saved | FTZ_DAZ);
            FlushDenormals { saved }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            FlushDenormals {}
        }
    }

    /// Whether FTZ and DAZ are both set on the current thread right now.
    pub fn active() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            read_mxcsr() & FTZ_DAZ == FTZ_DAZ
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }
}

impl Default for FlushDenormals {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for FlushDenormals {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        write_mxcsr(self.saved);
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    #[test]
    fn guard_sets_and_restores() {
        let before = read_mxcsr();
        {
            let _g = FlushDenormals::new();
            assert!(FlushDenormals::active());
            let tiny = std::hint::black_box(1e-300_f64);
            // a subnormal product is flushed to zero
            assert_eq!(std::hint::black_box(tiny * 1e-10), 0.0);
        }
        assert_eq!(read_mxcsr(), before);
    }
}
