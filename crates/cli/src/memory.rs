//! The process's memory: one allocator arena, large blocks mapped on their
//! own and free pages handed back (a calibration site), and the peak
//! resident set.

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

/// Maps every block of a mebibyte or more on its own from here on, so that
/// it goes back to the system when freed. glibc's default threshold rises
/// with the blocks freed (up to 32 MiB), and a calibration site's large
/// arrays of one stage (a subsample's evaluators and factorisation) then
/// stay resident in the heap beside the next stage's, which the peak
/// counts twice. For several lines only: a single line's calibration
/// frees nothing large before its peak. Only glibc has this setting;
/// elsewhere this does nothing.
#[allow(unsafe_code)] // one FFI call into glibc, documented below
pub fn map_large_blocks_alone() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        /// glibc's `M_MMAP_THRESHOLD` (malloc.h).
        const M_MMAP_THRESHOLD: i32 = -3;
        unsafe extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        // SAFETY: `mallopt` takes two integers and no pointers; it sets the
        // threshold under the allocator's lock (the process has one arena,
        // `single_allocator_arena`), where every allocation reads it.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 1 << 20);
        }
    }
}

/// Hands the allocator's free pages back to the system. Memory freed in
/// many small blocks (a survey's pings) stays resident in glibc's heap
/// between live blocks, and the large blocks allocated later (a sparse
/// factorisation) are mapped anew instead of reusing it; after a large
/// release this keeps it from counting twice in the peak resident set.
/// Only glibc has this call; elsewhere this does nothing.
#[allow(unsafe_code)] // one FFI call into glibc, documented below
pub fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        unsafe extern "C" {
            fn malloc_trim(pad: usize) -> i32;
        }
        // SAFETY: `malloc_trim` takes an integer and no pointers; it only
        // returns the allocator's free pages to the system, and is safe
        // to call from any thread at any time.
        unsafe {
            malloc_trim(0);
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
