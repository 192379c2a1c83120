//! The allocator's arenas: one for the whole process.

/// Makes glibc's allocator use a single arena for all threads. By default
/// each thread that allocates gets an arena of its own; the reader's worker
/// threads then leave their freed parse buffers resident in arenas that the
/// calibration, allocating from other threads, never reuses. One arena
/// lowers the peak resident set of `wobble calibrate` on a 5·10^5-sounding
/// line by ~3 MiB (~6 B per sounding) and does not slow the parallel reader
/// measurably (`docs/performance.md`, "Memory"). Call it first thing in
/// `main`, before any thread is started. Only glibc has this setting;
/// elsewhere this does nothing.
#[allow(unsafe_code)] // one FFI call into glibc, documented below
pub fn single_allocator_arena() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        /// glibc's `M_ARENA_MAX` (malloc.h).
        const M_ARENA_MAX: i32 = -8;
        unsafe extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        // SAFETY: `mallopt` takes two integers and no pointers; called
        // before any other thread exists, it only sets a limit that the
        // allocator reads when a thread first allocates.
        unsafe {
            mallopt(M_ARENA_MAX, 1);
        }
    }
}
