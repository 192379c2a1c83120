//! The run-time choice of the vector instruction set that the block
//! kernels are compiled for.

/// Runs `f` under the best vector instruction set `arch` offers (on x86-64:
/// AVX-512, AVX2 with FMA, or the baseline), chosen at run time so that one
/// binary vectorises the lane loops on any machine.
///
/// The instruction set applies only to code inlined into the dispatched
/// function, so the closure is `#[inline(always)]` at every call
/// (`dispatch(arch, #[inline(always)] || …)`), and so is every function it
/// calls that is meant to vectorise. A closure left out of line runs the
/// baseline set, with the same results but much slower; it shows in
/// `nm --size-sort` as `pulp` `vectorize` functions of a few dozen bytes.
#[inline(always)]
pub(super) fn dispatch<R>(arch: pulp::Arch, f: impl FnOnce() -> R) -> R {
    struct Run<F>(F);
    impl<R, F: FnOnce() -> R> pulp::WithSimd for Run<F> {
        type Output = R;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) -> R {
            (self.0)()
        }
    }
    arch.dispatch(Run(f))
}
