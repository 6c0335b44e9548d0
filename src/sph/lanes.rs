//! Vector lanes for the pair loops: which instruction set the blocked loops run with.
//!
//! The hot pair loops (kernel values, momentum, same-body conduction) take each particle's pairs in
//! blocks of [`BLOCK`], gather the neighbour fields into lanes, evaluate the pair formula over the
//! lanes in one loop the compiler vectorises, and then sum the per-pair results one by one in
//! pair order. The lanes do exactly the scalar operations (Rust never contracts a multiply and
//! an add into a fused one), so the results are those of a plain pair loop bit for bit, on any
//! processor and with any instruction set; only the speed differs. The loop bodies are compiled
//! three times (baseline x86-64, AVX2, AVX-512) and the widest one the processor reports is
//! chosen at run time ([`Isa::detect`]); other architectures use the baseline. Each loop module
//! writes its own two `#[target_feature]` wrappers around one `#[inline(always)]` body: a closure
//! handed to a shared wrapper is not reliably inlined into it, and then runs without the
//! features (measured: three of the four momentum instantiations did so).

/// Pairs per block.
pub const BLOCK: usize = 8;

/// Instruction set of the blocked loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    Baseline,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    /// The widest instruction set this processor has (detected once), or the one named by the
    /// environment variable `COLDSPRAY_ISA` (`baseline`, `avx2` or `avx512`), for benchmarks; a
    /// name the processor cannot run falls back to detection.
    pub fn detect() -> Self {
        static CHOSEN: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let widest = Isa::widest();
            match std::env::var("COLDSPRAY_ISA").as_deref() {
                Ok("baseline") => Isa::Baseline,
                #[cfg(target_arch = "x86_64")]
                Ok("avx2") if widest != Isa::Baseline => Isa::Avx2,
                _ => widest,
            }
        })
    }

    fn widest() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }
}
