//! The RS16's range noise (SPEC §5), drawn ahead on a second thread while the
//! columns are cast, with the very values a draw per returning pixel in column
//! order would give.
//!
//! The noise stream is a fixed sequence: its k-th value does not depend on
//! which pixel takes it. So a copy of the generator draws as many values as
//! the scan has pixels (the most it can need) while the columns are cast; the
//! pixels then take theirs by rank, and the generator is moved on to where it
//! stands after exactly the draws the scan used (ChaCha is seekable by word
//! position). The next scan therefore sees the stream a serial draw would leave.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Noise values drawn ahead of their pixels.
#[derive(Debug, Clone, Default)]
pub(super) struct NoiseDraws {
    values: Vec<f64>,
    /// Word position of the stream after each draw.
    word_pos_after: Vec<u128>,
}

impl NoiseDraws {
    /// Draws `count` values of `noise` from a copy of `rng`.
    pub fn ahead(noise: &Normal<f64>, rng: &ChaCha8Rng, count: usize) -> Self {
        let mut copy = rng.clone();
        let mut values = Vec::with_capacity(count);
        let mut word_pos_after = Vec::with_capacity(count);
        for _ in 0..count {
            values.push(noise.sample(&mut copy));
            word_pos_after.push(copy.get_word_pos());
        }
        Self {
            values,
            word_pos_after,
        }
    }

    /// The `k`-th value; `None` beyond what was drawn.
    #[inline]
    pub fn get(&self, k: usize) -> Option<f64> {
        self.values.get(k).copied()
    }

    /// Moves `rng` to where it stands after the first `used` draws (at most
    /// the count drawn); `used == 0` leaves it where it is.
    pub fn consume(&self, rng: &mut ChaCha8Rng, used: usize) {
        if let Some(k) = used.checked_sub(1)
            && let Some(&pos) = self.word_pos_after.get(k)
        {
            rng.set_word_pos(pos);
        }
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
        for (seed, used) in [(1u64, 0usize), (2, 1), (3, 17), (4, 999), (5, 1000)] {
            let mut serial = ChaCha8Rng::seed_from_u64(seed);
            // Start mid-buffer, as a scan after other draws does.
            let _: u32 = serial.random();
            let mut ahead_rng = serial.clone();
            let draws = NoiseDraws::ahead(&noise, &ahead_rng, 1000);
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
