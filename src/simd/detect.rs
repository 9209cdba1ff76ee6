//! Run-time CPU feature detection: the one place the crate asks the processor what it has.
//! Every wide path (the list build's AVX2 and AVX-512 scans, the pair sums' four lanes) is
//! chosen from these answers, and each gives the bits of the portable path.

/// Runs `f` compiled for AVX2 when `avx2` (the processor has it): the same operations, so the
/// same results, as Rust never fuses a multiply and an add.
#[inline(always)]
pub fn with_avx2<T>(avx2: bool, f: impl FnOnce() -> T) -> T {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        #[target_feature(enable = "avx2")]
        unsafe fn run<T>(f: impl FnOnce() -> T) -> T {
            f()
        }
        // SAFETY: the caller detected AVX2 ([`has_avx2`]).
        return unsafe { run(f) };
    }
    let _ = avx2;
    f()
}

/// Whether the processor has AVX-512 F and VL besides AVX2 (always false off x86-64), and
/// `SURF_SIM_AVX512=0` is not set: the list build then packs each group of eight candidates
/// with a compress. The lists are the same whatever the features; the variable lets one
/// binary time both builds of the lists.
pub fn has_avx512() -> bool {
    static USE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *USE.get_or_init(|| {
        let allowed = std::env::var("SURF_SIM_AVX512").map_or(true, |v| v != "0");
        #[cfg(target_arch = "x86_64")]
        return allowed
            && has_avx2()
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("popcnt");
        #[cfg(not(target_arch = "x86_64"))]
        false
    })
}

/// Whether the processor has AVX2 (always false off x86-64).
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}
