//! Vector lanes for the pair loops: which instruction set the blocked loops run with.
//!
//! The hot pair loops (kernel values, momentum, same-body conduction) take each particle's pairs in
//! blocks of [`BLOCK`], gather the neighbour fields into lanes, evaluate the pair formula over the
//! lanes in one loop the compiler vectorises, and then sum the per-pair results one by one in
//! pair order. The lanes do exactly the scalar operations (Rust never contracts a multiply and
//! an add into a fused one), so the results are those of a plain pair loop bit for bit, on any
//! processor and with any instruction set; only the speed differs. The loop bodies are compiled
//! three times (baseline x86-64, AVX2, AVX-512) and AVX2 is chosen at run time where the
//! processor has it ([`Isa::detect`], which says why not AVX-512); other architectures use the
//! baseline. Each loop module
//! writes its own two `#[target_feature]` wrappers around one `#[inline(always)]` body: a closure
//! handed to a shared wrapper is not reliably inlined into it, and then runs without the
//! features (measured: three of the four momentum instantiations did so).

/// Pairs per block. Four: a row of the h/Δp = 1.3 lattice holds 20 pairs within the list's
/// radius (see `integrate::SKIN_OVER_H`), five full blocks, where blocks of eight computed 24
/// lanes of which 4 are not summed; AMD's Zen 4, this project's machine, splits 512-bit
/// operations in two, so four lanes cost no more per lane than eight (measured side by side:
/// eight alternated rounds, 1.10× the particle-steps/s of blocks of eight with the skin of
/// 0.2 h; the skin alone 1.02–1.05×). Any block size gives the same results, bit for bit.
pub const BLOCK: usize = 4;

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
    /// AVX2 where the processor has it, else the baseline (detected once), or the set named by
    /// the environment variable `COLDSPRAY_ISA` (`baseline`, `avx2` or `avx512`), for
    /// benchmarks; a name the processor cannot run falls back to the default. A block is four
    /// f64 lanes, one 256-bit register, so AVX-512 has nothing wider to offer it, and its code
    /// ran slower: five alternated rounds of Case A at 20 cells on this AMD EPYC (Zen 4), 1 thread,
    /// 1.074e6 mean particle-steps/s with AVX2 against 9.66e5 with AVX-512 (1.11×; 1.02× with
    /// blocks of eight). Results are the same bit for bit either way.
    pub fn detect() -> Self {
        static CHOSEN: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let widest = Isa::widest();
            let preferred = match widest {
                #[cfg(target_arch = "x86_64")]
                Isa::Avx512 => Isa::Avx2,
                other => other,
            };
            match std::env::var("COLDSPRAY_ISA").as_deref() {
                Ok("baseline") => Isa::Baseline,
                #[cfg(target_arch = "x86_64")]
                Ok("avx512") if widest == Isa::Avx512 => Isa::Avx512,
                _ => preferred,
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
