//! The process's memory: one allocator arena, and its peak resident set.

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

/// The process's peak resident set so far, bytes (`VmHWM` of
/// `/proc/self/status`); `None` where there is no such file.
pub fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kib * 1024)
}
