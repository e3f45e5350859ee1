//! The newest reading of a device, shared between its driver thread and the
//! loop: the loop takes the newest value at each tick and never waits.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

/// One slot holding the newest value and when it arrived.
#[derive(Debug)]
pub struct Latest<T> {
    slot: Arc<Mutex<Option<(T, Instant)>>>,
}

impl<T> Clone for Latest<T> {
    fn clone(&self) -> Self {
        Self {
            slot: Arc::clone(&self.slot),
        }
    }
}

impl<T> Default for Latest<T> {
    fn default() -> Self {
        Self {
            slot: Arc::new(Mutex::new(None)),
        }
    }
}

impl<T: Clone> Latest<T> {
    /// Stores `value`, received at `at`.
    pub fn put(&self, value: T, at: Instant) {
        // A driver thread that panicked while holding the lock left a whole
        // value behind (the write is one assignment): keep using it.
        *self.slot.lock().unwrap_or_else(PoisonError::into_inner) = Some((value, at));
    }

    /// The newest value and its receive time.
    pub fn get(&self) -> Option<(T, Instant)> {
        self.slot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Takes the value out (for readings consumed once, such as a rotation).
    pub fn take(&self) -> Option<(T, Instant)> {
        self.slot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }
}

/// Readings that accumulate between ticks (NMEA sentences, button presses).
#[derive(Debug)]
pub struct Queue<T> {
    items: Arc<Mutex<Vec<T>>>,
    cap: usize,
}

impl<T> Clone for Queue<T> {
    fn clone(&self) -> Self {
        Self {
            items: Arc::clone(&self.items),
            cap: self.cap,
        }
    }
}

impl<T> Queue<T> {
    /// A queue that keeps at most `cap` items between two drains (the oldest
    /// are dropped), so a device that floods cannot grow memory.
    pub fn new(cap: usize) -> Self {
        Self {
            items: Arc::new(Mutex::new(Vec::new())),
            cap: cap.max(1),
        }
    }

    /// Appends; returns `false` when an old item had to be dropped.
    pub fn push(&self, item: T) -> bool {
        let mut v = self.items.lock().unwrap_or_else(PoisonError::into_inner);
        let full = v.len() >= self.cap;
        if full {
            v.remove(0);
        }
        v.push(item);
        !full
    }

    /// Everything received since the last drain.
    pub fn drain(&self) -> Vec<T> {
        std::mem::take(&mut *self.items.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_queue_keeps_the_newest_items_up_to_its_cap() {
        let q = Queue::new(3);
        for i in 0..5 {
            q.push(i);
        }
        assert_eq!(q.drain(), vec![2, 3, 4]);
        assert!(q.drain().is_empty());
        let l = Latest::default();
        let now = Instant::now();
        l.put(7, now);
        assert_eq!(l.get(), Some((7, now)));
        assert_eq!(l.take(), Some((7, now)));
        assert_eq!(l.get(), None);
    }
}
