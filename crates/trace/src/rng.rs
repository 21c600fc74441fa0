//! Hashed random numbers: each (seed, sender, sample) owns a stream, so
//! results do not depend on scheduling.

/// A stream of uniform numbers in `[0, 1)` for one sample of one sender.
#[derive(Clone, Debug)]
pub struct Sampler {
    key: u64,
    dim: u64,
}

/// SplitMix64's finaliser: a fast, well-mixed 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

impl Sampler {
    /// The stream of sample `sample` of sender `sender` under `seed`.
    pub fn new(seed: u64, sender: u64, sample: u64) -> Self {
        Sampler {
            key: mix(mix(mix(seed) ^ sender) ^ sample.wrapping_mul(0x9E3779B97F4A7C15)),
            dim: 0,
        }
    }

    /// The next number in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.dim += 1;
        (mix(self.key ^ self.dim.wrapping_mul(0xD1B54A32D192ED03)) >> 11) as f64
            / (1u64 << 53) as f64
    }
}

/// A jittered grid of `nu x nv` cells, about square, for `n` samples of
/// two dimensions: sample `k` falls in its own cell, and the few beyond
/// the grid (`n - nu nv`) are placed at random. The CPU and GPU tracers
/// share the grid's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stratified {
    /// Cells along the first dimension.
    pub nu: u32,
    /// Cells along the second dimension.
    pub nv: u32,
}

impl Stratified {
    /// The grid for `n` samples (at least one cell).
    pub fn new(n: u32) -> Stratified {
        let n = n.max(1);
        let nu = ((n as f64).sqrt().floor() as u32).max(1);
        Stratified {
            nu,
            nv: (n / nu).max(1),
        }
    }

    /// Sample `k`'s two numbers in [0, 1), jittered within its cell.
    pub fn sample(&self, k: u32, rng: &mut Sampler) -> (f64, f64) {
        if k < self.nu * self.nv {
            (
                ((k % self.nu) as f64 + rng.uniform()) / self.nu as f64,
                ((k / self.nu) as f64 + rng.uniform()) / self.nv as f64,
            )
        } else {
            (rng.uniform(), rng.uniform())
        }
    }
}

/// A random permutation of `0..n` for one sender (Fisher-Yates on its own
/// stream): sample `k` takes cell `perm[k]` of a second [`Stratified`]
/// grid, so that a second pair of dimensions is stratified across the
/// sender's samples too while its pairing with the first stays random
/// (each sample's numbers remain uniform and independent: unbiased).
/// `salt` tells apart several permutations of one sender.
pub fn permutation(n: u32, seed: u64, sender: u64, salt: u64) -> Vec<u32> {
    let mut p: Vec<u32> = (0..n).collect();
    let mut rng = Sampler::new(seed ^ 0x5bd1e9955bd1e995, sender, u64::MAX - salt);
    for i in (1..p.len()).rev() {
        let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
        p.swap(i, j);
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_repeat_and_differ() {
        let a: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Sampler::new(1, 2, 3), |s, _| Some(s.uniform()))
            .collect();
        let b: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Sampler::new(1, 2, 3), |s, _| Some(s.uniform()))
            .collect();
        let c: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Sampler::new(1, 2, 4), |s, _| Some(s.uniform()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let mut s = Sampler::new(7, 0, 0);
        let mean: f64 = (0..100_000).map(|_| s.uniform()).sum::<f64>() / 1e5;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
    }

    #[test]
    fn permutations_hold_every_index_once_and_differ_by_sender() {
        let mut a = permutation(1000, 1, 0, 0);
        assert_ne!(a, permutation(1000, 1, 1, 0));
        assert_ne!(a, permutation(1000, 1, 0, 1));
        assert_eq!(a, permutation(1000, 1, 0, 0));
        assert_ne!(a, (0..1000).collect::<Vec<u32>>());
        a.sort_unstable();
        assert_eq!(a, (0..1000).collect::<Vec<u32>>());
    }
}
