//! Stopping on request: SIGTERM (what Slurm sends at preemption and before a time limit, and
//! `kill PID`) and SIGINT (Ctrl-C) ask a long command to stop where it can resume from.
//!
//! [`StopRequests::install`] replaces the default action of both signals (the process ends)
//! with a flag the command polls: `siams train` checks it after every update and stops at the
//! next point where a resume is exact, `siams sweep` passes SIGTERM on to its children and
//! starts no new run. SIGTERM may come any number of times and means the same each time; a
//! second SIGINT (Ctrl-C pressed again) ends the process at once with status 130, as Ctrl-C
//! always did: a run then resumes from its last checkpoint. Elsewhere than on Unix the flag
//! is never raised.

use std::sync::atomic::{AtomicBool, Ordering};

/// Raised by the handler; read by [`StopRequests::requested`].
static REQUESTED: AtomicBool = AtomicBool::new(false);

/// The status a process ends with when Ctrl-C comes a second time (128 + SIGINT, what a
/// shell reports for a process Ctrl-C ended).
pub const EXIT_SECOND_CTRL_C: i32 = 130;

/// The flag the stop signals raise, once installed.
#[derive(Clone, Copy, Debug)]
pub struct StopRequests(());

impl StopRequests {
    /// Installs the handlers of SIGTERM and SIGINT for the rest of the process.
    pub fn install() -> StopRequests {
        #[cfg(unix)]
        unix::install();
        StopRequests(())
    }

    /// Whether a stop was asked for since [`install`](Self::install).
    pub fn requested(self) -> bool {
        REQUESTED.load(Ordering::SeqCst)
    }
}

/// Asks the process `pid` to stop as SIGTERM asks (a child of this one: a sweep's run).
pub fn send_stop(pid: u32) {
    #[cfg(unix)]
    if let Ok(pid) = i32::try_from(pid) {
        // SAFETY: kill(2) has no memory effects; an ended or unknown pid makes it fail
        // harmlessly (ESRCH).
        unsafe {
            libc::kill(pid, libc::SIGTERM);
        }
    }
    #[cfg(not(unix))]
    let _ = pid;
}

#[cfg(unix)]
mod unix {
    use std::sync::atomic::Ordering;

    use super::{EXIT_SECOND_CTRL_C, REQUESTED};

    /// The handler: raises the flag; exits at once on a second SIGINT. It calls only what is
    /// async-signal-safe (an atomic swap, `_exit`).
    extern "C" fn on_signal(signal: libc::c_int) {
        let before = REQUESTED.swap(true, Ordering::SeqCst);
        if before && signal == libc::SIGINT {
            // SAFETY: _exit(2) is async-signal-safe and ends the process without unwinding.
            unsafe { libc::_exit(EXIT_SECOND_CTRL_C) }
        }
    }

    pub(super) fn install() {
        for signal in [libc::SIGTERM, libc::SIGINT] {
            // SAFETY: the action is zeroed then filled in full; the handler above is
            // async-signal-safe. SA_RESTART keeps interrupted reads and waits going.
            unsafe {
                let mut action: libc::sigaction = std::mem::zeroed();
                action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
                action.sa_flags = libc::SA_RESTART;
                libc::sigemptyset(&mut action.sa_mask);
                libc::sigaction(signal, &action, std::ptr::null_mut());
            }
        }
    }
}
