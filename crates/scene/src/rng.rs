//! NumPy's legacy `RandomState` (MT19937), bit for bit: `seed`, `random_sample`, `uniform`,
//! `randint`, `randn` (polar Box–Muller with the cached second value).
//!
//! LIBERO draws fixture poses at every reset from NumPy's global generator after
//! `np.random.seed(s)`; reproducing its poses means reproducing this stream.

/// A NumPy `RandomState`.
#[derive(Debug, Clone)]
pub struct RandomState {
    mt: [u32; 624],
    idx: usize,
    gauss: Option<f64>,
}

impl RandomState {
    /// `np.random.seed(seed)` for an integer seed (NumPy's `init_genrand` path).
    pub fn new(seed: u32) -> RandomState {
        let mut r = RandomState {
            mt: [0; 624],
            idx: 624,
            gauss: None,
        };
        r.init_genrand(seed);
        r
    }

    /// Seeding from an array of 32-bit words (`np.random.seed([..])`).
    pub fn from_key(key: &[u32]) -> RandomState {
        let mut r = RandomState::new(0);
        if !key.is_empty() {
            r.init_by_array(key);
        }
        r
    }

    fn init_genrand(&mut self, s: u32) {
        self.mt[0] = s;
        for i in 1..624 {
            let prev = self.mt[i - 1];
            self.mt[i] = 1812433253u32
                .wrapping_mul(prev ^ (prev >> 30))
                .wrapping_add(i as u32);
        }
        self.idx = 624;
    }

    fn init_by_array(&mut self, key: &[u32]) {
        self.init_genrand(19650218);
        let n = 624usize;
        let (mut i, mut j) = (1usize, 0usize);
        let mut k = n.max(key.len());
        while k > 0 {
            let prev = self.mt[i - 1];
            self.mt[i] = (self.mt[i] ^ (prev ^ (prev >> 30)).wrapping_mul(1664525))
                .wrapping_add(key[j])
                .wrapping_add(j as u32);
            i += 1;
            j += 1;
            if i >= n {
                self.mt[0] = self.mt[n - 1];
                i = 1;
            }
            if j >= key.len() {
                j = 0;
            }
            k -= 1;
        }
        k = n - 1;
        while k > 0 {
            let prev = self.mt[i - 1];
            self.mt[i] = (self.mt[i] ^ (prev ^ (prev >> 30)).wrapping_mul(1566083941))
                .wrapping_sub(i as u32);
            i += 1;
            if i >= n {
                self.mt[0] = self.mt[n - 1];
                i = 1;
            }
            k -= 1;
        }
        self.mt[0] = 0x8000_0000;
        self.idx = 624;
        self.gauss = None;
    }

    fn twist(&mut self) {
        for i in 0..624 {
            let y = (self.mt[i] & 0x8000_0000) | (self.mt[(i + 1) % 624] & 0x7fff_ffff);
            let mut v = self.mt[(i + 397) % 624] ^ (y >> 1);
            if y & 1 != 0 {
                v ^= 0x9908_b0df;
            }
            self.mt[i] = v;
        }
        self.idx = 0;
    }

    /// One raw 32-bit output.
    pub fn next_u32(&mut self) -> u32 {
        if self.idx >= 624 {
            self.twist();
        }
        let mut y = self.mt[self.idx];
        self.idx += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    /// `random_sample()`: a double in [0, 1) from 53 random bits.
    pub fn random_sample(&mut self) -> f64 {
        let a = (self.next_u32() >> 5) as f64;
        let b = (self.next_u32() >> 6) as f64;
        (a * 67108864.0 + b) / 9007199254740992.0
    }

    /// `uniform(lo, hi)` = `lo + (hi - lo) * random_sample()` (always consumes a draw).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.random_sample()
    }

    /// `randint(n)` for `0 <= x < n`; `randint(1)` consumes nothing.
    pub fn randint(&mut self, n: u64) -> u64 {
        if n <= 1 {
            return 0;
        }
        let max = n - 1;
        let mut mask = max;
        mask |= mask >> 1;
        mask |= mask >> 2;
        mask |= mask >> 4;
        mask |= mask >> 8;
        mask |= mask >> 16;
        mask |= mask >> 32;
        loop {
            let v = if max <= 0xffff_ffff {
                (self.next_u32() as u64) & mask
            } else {
                (((self.next_u32() as u64) << 32) | self.next_u32() as u64) & mask
            };
            if v <= max {
                return v;
            }
        }
    }

    /// `randn()` / `standard_normal()`: legacy polar method, caching the second value.
    pub fn randn(&mut self) -> f64 {
        if let Some(g) = self.gauss.take() {
            return g;
        }
        loop {
            let x1 = 2.0 * self.random_sample() - 1.0;
            let x2 = 2.0 * self.random_sample() - 1.0;
            let r2 = x1 * x1 + x2 * x2;
            if r2 < 1.0 && r2 != 0.0 {
                let f = (-2.0 * r2.ln() / r2).sqrt();
                self.gauss = Some(f * x1);
                return f * x2;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_numpy_seed_0() {
        // np.random.seed(0); np.random.random_sample(3)
        let mut r = RandomState::new(0);
        let v: Vec<f64> = (0..3).map(|_| r.random_sample()).collect();
        assert_eq!(
            v,
            vec![0.5488135039273248, 0.7151893663724195, 0.6027633760716439]
        );
        // np.random.seed(0); np.random.randn(3)
        let mut r = RandomState::new(0);
        let v: Vec<f64> = (0..3).map(|_| r.randn()).collect();
        assert_eq!(
            v,
            vec![1.764052345967664, 0.4001572083672233, 0.9787379841057392]
        );
        // np.random.seed(0); [np.random.randint(10) for _ in range(5)]
        let mut r = RandomState::new(0);
        let v: Vec<u64> = (0..5).map(|_| r.randint(10)).collect();
        assert_eq!(v, vec![5, 0, 3, 3, 7]);
    }
}
