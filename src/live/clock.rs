//! Timing for the servo thread: a monotonic clock, absolute-deadline waits (sleep, then
//! spin the last stretch) and real-time scheduling where the OS allows it.

use std::time::{Duration, Instant};

/// Waits until `deadline`: sleeps until `spin` before it, then spins. Returns the time
/// the wait ended.
pub fn wait_until(deadline: Instant, spin: Duration) -> Instant {
    loop {
        let now = Instant::now();
        if now >= deadline {
            return now;
        }
        let left = deadline - now;
        if left > spin {
            sleep_until(deadline - spin);
        } else {
            std::hint::spin_loop();
        }
    }
}

/// Sleeps until an absolute instant (`clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` on
/// Linux, where `Instant` is CLOCK_MONOTONIC; a relative sleep elsewhere).
#[cfg(target_os = "linux")]
#[allow(clippy::unnecessary_cast)] // time_t and c_long are not i64 on every Linux target
fn sleep_until(when: Instant) {
    let now = Instant::now();
    if when <= now {
        return;
    }
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: plain libc calls with valid pointers.
    unsafe {
        if libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) != 0 {
            std::thread::sleep(when - now);
            return;
        }
        let d = when - now;
        let mut nsec = ts.tv_nsec as i64 + d.subsec_nanos() as i64;
        let mut sec = ts.tv_sec as i64 + d.as_secs() as i64;
        if nsec >= 1_000_000_000 {
            nsec -= 1_000_000_000;
            sec += 1;
        }
        ts.tv_sec = sec as libc::time_t;
        ts.tv_nsec = nsec as _;
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        );
    }
}

#[cfg(not(target_os = "linux"))]
fn sleep_until(when: Instant) {
    let now = Instant::now();
    if when > now {
        std::thread::sleep(when - now);
    }
}

/// What the servo thread got from the scheduler.
#[derive(Clone, Debug, PartialEq)]
pub enum Realtime {
    /// SCHED_FIFO at this priority.
    Fifo(i32),
    /// Not asked for.
    NotRequested,
    /// Asked for and refused; the reason.
    Refused(String),
}

impl std::fmt::Display for Realtime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Realtime::Fifo(p) => write!(f, "real-time priority SCHED_FIFO {p}"),
            Realtime::NotRequested => write!(f, "normal priority (real-time not requested)"),
            Realtime::Refused(why) => {
                write!(f, "normal priority (SCHED_FIFO refused: {why})")
            }
        }
    }
}

/// Asks for SCHED_FIFO at `priority` for the calling thread and a 1 ns timer slack (so
/// sleeps wake on time); says what it got.
#[cfg(target_os = "linux")]
pub fn make_realtime(priority: i32) -> Realtime {
    // SAFETY: plain libc calls on the current thread with valid arguments.
    unsafe {
        libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0);
        let param = libc::sched_param {
            sched_priority: priority,
        };
        let rc = libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param);
        if rc == 0 {
            Realtime::Fifo(priority)
        } else {
            Realtime::Refused(std::io::Error::from_raw_os_error(rc).to_string())
        }
    }
}

#[cfg(not(target_os = "linux"))]
pub fn make_realtime(_priority: i32) -> Realtime {
    Realtime::Refused("not supported on this OS".into())
}
