//! The clock benchmarks read: CPU time of the calling thread, so a measurement taken while
//! other processes share the cores still reports what this thread cost. (Wall time on a
//! loaded 2-core machine mostly measures the other processes.)

/// Seconds of CPU time the current thread has used.
pub fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer; the clock id is a
    // constant every Linux kernel supports.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// CPU seconds `f` takes on this thread.
pub fn cpu_seconds_of(f: impl FnOnce()) -> f64 {
    let start = thread_cpu_seconds();
    f();
    thread_cpu_seconds() - start
}
