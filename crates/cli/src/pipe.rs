//! A closed standard output ends the process quietly, as it does other Unix
//! tools (`wobble calibrate … | head`): Rust starts programs with SIGPIPE
//! ignored, so a write to a closed pipe fails and `println!` panics with a
//! backtrace instead.

/// Restores the default action of SIGPIPE (terminate without a message).
/// Call it first thing in `main`.
#[allow(unsafe_code)] // one FFI call into libc, documented below
pub fn default_sigpipe() {
    #[cfg(target_os = "linux")]
    {
        /// SIGPIPE on Linux (signal.h).
        const SIGPIPE: i32 = 13;
        /// `SIG_DFL` (signal.h): the default action, a null handler.
        const SIG_DFL: usize = 0;
        unsafe extern "C" {
            fn signal(signum: i32, handler: usize) -> usize;
        }
        // SAFETY: `signal` takes an integer and a handler value; SIG_DFL is
        // not a function pointer but the constant that selects the default
        // action, so no code of ours is ever called from the handler.
        unsafe {
            signal(SIGPIPE, SIG_DFL);
        }
    }
}
