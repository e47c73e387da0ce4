//! Counter-based random streams: sample `k` of cell `c` draws from ChaCha20 keyed by the sweep's
//! seed, on stream `c`, from word position `k * 2^32`. No state passes from one sample to the
//! next, so a sample's draws depend only on (seed, cell, sample): any split into shards, any
//! thread schedule and any order of work give the same samples.
//!
//! Each scattered input takes one 64-bit word, in canonical input order, turned into a uniform
//! u in (0, 1) with 53 random bits (never 0 or 1) and a standard normal z = Phi^-1(u) by
//! inversion, so each input's draw is one word whatever the distribution.

use super::types::{Inputs, Scatter};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;
use statrs::distribution::{ContinuousCDF, Normal};

/// Words of the stream reserved for one sample (far more than any sample uses).
const WORDS_PER_SAMPLE: u128 = 1 << 32;

/// The ChaCha20 key of a seed: the seed's 8 little-endian bytes, a 16-byte tag naming this use,
/// and zeros.
fn key(seed: u64) -> [u8; 32] {
    let mut k = [0u8; 32];
    k[..8].copy_from_slice(&seed.to_le_bytes());
    k[8..24].copy_from_slice(b"ricochet-sweep/1");
    k
}

/// The random stream of one sample.
pub struct SampleStream {
    rng: ChaCha20Rng,
}

impl SampleStream {
    /// The stream of sample `sample` of cell `cell` under `seed`.
    pub fn new(seed: u64, cell: u64, sample: u64) -> SampleStream {
        let mut rng = ChaCha20Rng::from_seed(key(seed));
        rng.set_stream(cell);
        rng.set_word_pos(sample as u128 * WORDS_PER_SAMPLE);
        SampleStream { rng }
    }

    /// The next uniform in (0, 1): 53 random bits, centred in their interval.
    pub fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
}

/// The standard normal quantile of `u` in (0, 1).
pub fn normal_quantile(u: f64) -> f64 {
    Normal::new(0.0, 1.0)
        .expect("the standard normal is valid")
        .inverse_cdf(u)
}

/// The inputs of sample `sample` of a cell with nominal inputs `nominal`: each scattered input
/// drawn from the sample's stream.
pub fn draw(seed: u64, cell: u64, sample: u64, nominal: &Inputs, scatter: &[Scatter]) -> Inputs {
    let mut inp = nominal.clone();
    if scatter.is_empty() {
        return inp;
    }
    let mut s = SampleStream::new(seed, cell, sample);
    for sc in scatter {
        let u = s.uniform();
        let z = normal_quantile(u);
        let centre = nominal
            .get(sc.input)
            .expect("a scattered input has a value");
        inp.set(sc.input, sc.distribution.apply(centre, z, u));
    }
    inp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_samples_draws_do_not_depend_on_the_order_of_work() {
        let forward: Vec<f64> = (0..50)
            .map(|k| SampleStream::new(9, 3, k).uniform())
            .collect();
        let backward: Vec<f64> = (0..50)
            .rev()
            .map(|k| SampleStream::new(9, 3, k).uniform())
            .collect();
        let mut b = backward;
        b.reverse();
        assert_eq!(forward, b);
        // Other cells, samples and seeds give other numbers.
        let a = SampleStream::new(9, 3, 0).uniform();
        assert_ne!(a, SampleStream::new(9, 4, 0).uniform());
        assert_ne!(a, SampleStream::new(9, 3, 1).uniform());
        assert_ne!(a, SampleStream::new(10, 3, 0).uniform());
    }

    #[test]
    fn the_stream_is_chacha20_at_the_stated_position() {
        // The same words read straight through from the start of stream 3: sample 2 starts at
        // word 2^33, so skipping there by hand must give the same first word.
        let mut rng = ChaCha20Rng::from_seed(key(9));
        rng.set_stream(3);
        rng.set_word_pos(2 * (1u128 << 32));
        let w = rng.next_u64();
        let expect = ((w >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        assert_eq!(SampleStream::new(9, 3, 2).uniform(), expect);
    }

    #[test]
    fn uniforms_and_normals_have_their_moments() {
        // 40 000 draws: the mean of U(0,1) has sd 1/sqrt(12 n) = 0.00144, of N(0,1) 1/sqrt(n) =
        // 0.005; the variance of N(0,1) has sd sqrt(2/n) = 0.0071. Bounds at 5 sd.
        let n = 40_000u64;
        let (mut su, mut sz, mut szz) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let u = SampleStream::new(1, 0, k).uniform();
            assert!(u > 0.0 && u < 1.0);
            let z = normal_quantile(u);
            su += u;
            sz += z;
            szz += z * z;
        }
        let nf = n as f64;
        assert!((su / nf - 0.5).abs() < 5.0 * 0.00144, "{}", su / nf);
        assert!((sz / nf).abs() < 5.0 * 0.005, "{}", sz / nf);
        assert!((szz / nf - 1.0).abs() < 5.0 * 0.0071, "{}", szz / nf);
        // Phi^-1(0.975) = 1.959963984540054 (standard table value).
        assert!((normal_quantile(0.975) - 1.959963984540054).abs() < 1e-12);
    }
}
