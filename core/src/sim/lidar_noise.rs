//! The RS16's range noise (docs/design.md §5), drawn ahead on a second thread while the
//! columns are cast, with the very values a draw per returning pixel in column
//! order would give.
//!
//! The noise stream is a fixed sequence: its k-th value does not depend on
//! which pixel takes it. So a copy of the generator draws as many values as
//! the scan has pixels (the most it can need) while the columns are cast; the
//! pixels then take theirs by rank, and the generator is moved on to where it
//! stands after exactly the draws the scan used (ChaCha is seekable by word
//! position). The next scan therefore sees the stream a serial draw would leave.

use std::sync::atomic::{AtomicUsize, Ordering};

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Draws between two remembered stream positions.
const CHECKPOINT_EVERY: usize = 64;

/// Noise values drawn ahead of their pixels.
#[derive(Debug, Clone)]
pub(super) struct NoiseDraws {
    noise: Normal<f64>,
    values: Vec<f64>,
    /// Word position of the stream after `CHECKPOINT_EVERY · i` draws.
    checkpoints: Vec<u128>,
    /// The stream after every value drawn.
    end: ChaCha8Rng,
}

impl NoiseDraws {
    /// Draws `count` values of `noise` from a copy of `rng`.
    pub fn ahead(noise: &Normal<f64>, rng: &ChaCha8Rng, count: usize) -> Self {
        let mut copy = rng.clone();
        let mut values = Vec::with_capacity(count);
        let mut checkpoints = Vec::with_capacity(count / CHECKPOINT_EVERY + 1);
        for k in 0..count {
            if k.is_multiple_of(CHECKPOINT_EVERY) {
                checkpoints.push(copy.get_word_pos());
            }
            values.push(noise.sample(&mut copy));
        }
        Self {
            noise: *noise,
            values,
            checkpoints,
            end: copy,
        }
    }

    /// Draws on until `count` values are held (the same values a longer
    /// draw ahead would have given).
    pub fn extend_to(&mut self, count: usize) {
        while self.values.len() < count {
            if self.values.len().is_multiple_of(CHECKPOINT_EVERY) {
                self.checkpoints.push(self.end.get_word_pos());
            }
            self.values.push(self.noise.sample(&mut self.end));
        }
    }

    /// The `k`-th value; `None` beyond what was drawn.
    #[inline]
    pub fn get(&self, k: usize) -> Option<f64> {
        self.values.get(k).copied()
    }

    /// Moves `rng` to where it stands after the first `used` draws (at most
    /// the count drawn): to the checkpoint before, then on by drawing.
    pub fn consume(&self, rng: &mut ChaCha8Rng, used: usize) {
        let used = used.min(self.values.len());
        if used == self.values.len() {
            *rng = self.end.clone();
            return;
        }
        let i = used / CHECKPOINT_EVERY;
        if let Some(&pos) = self.checkpoints.get(i) {
            rng.set_word_pos(pos);
            for _ in i * CHECKPOINT_EVERY..used {
                let _ = self.noise.sample(rng);
            }
        }
    }
}

/// How many returns to draw noise for ahead: those of the last scan and an
/// eighth more (a shortfall is drawn after the cast; any count gives the
/// same values).
#[derive(Debug)]
pub(super) struct ReturnsHint(AtomicUsize);

impl ReturnsHint {
    pub fn new(max: usize) -> Self {
        Self(AtomicUsize::new(max))
    }

    pub fn ahead(&self, max: usize) -> usize {
        let last = self.0.load(Ordering::Relaxed);
        (last + last / 8 + CHECKPOINT_EVERY).min(max)
    }

    pub fn record(&self, returns: usize) {
        self.0.store(returns, Ordering::Relaxed);
    }
}

impl Clone for ReturnsHint {
    fn clone(&self) -> Self {
        Self(AtomicUsize::new(self.0.load(Ordering::Relaxed)))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests: a panic is the failure report

    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn drawn_ahead_values_and_the_stream_after_them_equal_serial_draws() {
        let noise = Normal::new(0.0, 0.02).unwrap();
        // Used counts on and off the checkpoints, all drawn, and beyond the
        // draws made ahead (drawn on after).
        for (seed, used) in [
            (1u64, 0usize),
            (2, 1),
            (3, 64),
            (4, 999),
            (5, 1000),
            (6, 1500),
        ] {
            let mut serial = ChaCha8Rng::seed_from_u64(seed);
            // Start mid-buffer, as a scan after other draws does.
            let _: u32 = serial.random();
            let mut ahead_rng = serial.clone();
            let mut draws = NoiseDraws::ahead(&noise, &ahead_rng, 1000);
            draws.extend_to(used);
            for k in 0..used {
                let expected = noise.sample(&mut serial);
                assert_eq!(
                    draws.get(k).unwrap().to_bits(),
                    expected.to_bits(),
                    "draw {k}"
                );
            }
            draws.consume(&mut ahead_rng, used);
            // The two generators now give the same stream, whatever is drawn.
            for _ in 0..200 {
                assert_eq!(ahead_rng.random::<u64>(), serial.random::<u64>());
                assert_eq!(ahead_rng.random::<u32>(), serial.random::<u32>());
            }
        }
        assert!(
            NoiseDraws::ahead(&noise, &ChaCha8Rng::seed_from_u64(9), 3)
                .get(3)
                .is_none()
        );
    }
}
