//! Cooperative cancellation: a flag that any thread may set and an optional
//! deadline, both checked by the long loops of the analyses (each Newton
//! iteration of [`System::newton`](super::System::newton), and so every
//! transient step; shooting's period-by-period fallback; each harmonic-balance
//! Newton iteration; each Arnoldi step of the Floquet estimate). A computation
//! that finds it fired returns [`SimError::Interrupted`]; nothing is killed,
//! and everything finished before stays valid.
//!
//! Attach one to a system with [`System::set_cancel`](super::System::set_cancel).

use crate::error::SimError;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The reason given when the flag of a [`Cancel`] was set.
pub const CANCELLED: &str = "cancelled";

/// A request to stop: a flag shared by every clone, and optionally a
/// deadline. The default request never fires until [`Cancel::cancel`].
#[derive(Clone, Debug, Default)]
pub struct Cancel {
    flag: Arc<AtomicBool>,
    deadline: Option<(Instant, Arc<str>)>,
}

/// A time limit for each unit of work (one frequency point, one Monte Carlo
/// sample): [`Cancel::limited`] turns it into a deadline when the unit starts.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeLimit {
    /// The time a unit may take.
    pub limit: Duration,
    /// The error text when a unit takes longer, e.g. "timeout: the point
    /// exceeded --unit-timeout of 600 s".
    pub reason: String,
}

/// Two requests are equal when they share one flag (one is a clone of the other) and have
/// the same deadline.
impl PartialEq for Cancel {
    fn eq(&self, other: &Cancel) -> bool {
        Arc::ptr_eq(&self.flag, &other.flag) && self.deadline() == other.deadline()
    }
}

impl Cancel {
    /// A request that fires only when [`Cancel::cancel`] is called.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// Sets the flag: every computation holding this request or a clone of it
    /// stops at its next check with [`SimError::Interrupted`] ("cancelled").
    /// Safe to call from any thread.
    pub fn cancel(&self) {
        self.flag.store(true, Ordering::Relaxed);
    }

    /// Whether [`Cancel::cancel`] was called on this request or a clone.
    pub fn is_cancelled(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    /// The same flag with a deadline at `at` (the earlier one, if this request
    /// already has one); `reason` is the error's text when it passes.
    pub fn with_deadline(&self, at: Instant, reason: impl Into<String>) -> Cancel {
        let deadline = match &self.deadline {
            Some((old, r)) if *old <= at => Some((*old, r.clone())),
            _ => Some((at, Arc::from(reason.into()))),
        };
        Cancel {
            flag: self.flag.clone(),
            deadline,
        }
    }

    /// The same flag with a deadline `limit.limit` from now (see
    /// [`Cancel::with_deadline`]); a limit too large to represent sets none.
    pub fn limited(&self, limit: &TimeLimit) -> Cancel {
        match Instant::now().checked_add(limit.limit) {
            Some(at) => self.with_deadline(at, limit.reason.clone()),
            None => self.clone(),
        }
    }

    /// The deadline, if any.
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline.as_ref().map(|(at, _)| *at)
    }

    /// [`SimError::Interrupted`] once the flag is set or the deadline has
    /// passed (reads the clock when there is a deadline).
    pub fn check(&self) -> Result<(), SimError> {
        if self.is_cancelled() {
            return Err(SimError::Interrupted {
                reason: CANCELLED.to_string(),
            });
        }
        match &self.deadline {
            Some((at, reason)) if Instant::now() >= *at => Err(SimError::Interrupted {
                reason: reason.to_string(),
            }),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flag_is_shared_and_the_earlier_deadline_wins() {
        let c = Cancel::new();
        assert!(c.check().is_ok());
        let later = c.with_deadline(Instant::now() + Duration::from_secs(3600), "late");
        let past = later.with_deadline(Instant::now() - Duration::from_millis(1), "early");
        assert!(later.check().is_ok());
        assert_eq!(
            past.check(),
            Err(SimError::Interrupted {
                reason: "early".into()
            })
        );
        // A later deadline does not replace an earlier one.
        let kept = past.with_deadline(Instant::now() + Duration::from_secs(3600), "late");
        assert_eq!(kept.deadline(), past.deadline());
        // The flag set on one clone stops every holder.
        later.cancel();
        assert!(c.is_cancelled());
        assert_eq!(
            c.check(),
            Err(SimError::Interrupted {
                reason: CANCELLED.into()
            })
        );
        // Equal: clones with the same deadline; a new request, or another deadline, is not.
        assert_eq!(c, c.clone());
        assert_ne!(c, Cancel::new());
        assert_ne!(c, later);
        // A limit too large for the clock sets no deadline.
        let huge = TimeLimit {
            limit: Duration::MAX,
            reason: "never".into(),
        };
        assert_eq!(Cancel::new().limited(&huge).deadline(), None);
    }
}
