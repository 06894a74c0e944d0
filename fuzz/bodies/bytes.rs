//! A byte-stream decoder shared by the cargo-fuzz targets (`fuzz/fuzz_targets/*.rs`) and the regular
//! `cargo test` robustness suites (`crates/*/tests/robustness_*.rs`), which include this file with `#[path]`.
//!
//! Every read succeeds: past the end of the data it yields zeros, so any byte string is a valid input.
//! A float is one tag byte followed by its payload, so that a fuzzer reaches both the whole `f64` bit space
//! (NaN payloads, infinities, subnormals, huge and tiny magnitudes) and the moderate values that drive the
//! code past its input checks into the numerics.

/// Values that break numerical code most often.
pub const SPECIAL: [f64; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    f64::EPSILON,
    1e-300,
    1e300,
    1e-150,
    1e150,
    1e-12,
    1e12,
    0.5,
    2.0,
    std::f64::consts::PI,
    std::f64::consts::FRAC_PI_2,
    1e-8,
    1e8,
];

/// The prefix of a stream of raw `f64` bit patterns ([`encode_bits`]).
pub const BITS_MAGIC: [u8; 8] = *b"f64bits\0";

/// Reads bytes, integers and floats from fuzz data.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
    /// A stream of 8-byte words ([`encode_bits`]): every read, of a float or of a byte, takes one word, so
    /// that each float is exactly one of the bit patterns whatever the order of the reads.
    words: bool,
}

impl<'a> Bytes<'a> {
    /// A reader at the start of `data` (a word stream when `data` starts with [`BITS_MAGIC`]).
    pub fn new(data: &'a [u8]) -> Self {
        match data.strip_prefix(&BITS_MAGIC) {
            Some(rest) => Self {
                data: rest,
                pos: 0,
                words: true,
            },
            None => Self {
                data,
                pos: 0,
                words: false,
            },
        }
    }

    /// The next word of a word stream, 0 past the end.
    fn word(&mut self) -> u64 {
        let w = self
            .data
            .get(self.pos..self.pos + 8)
            .and_then(|b| b.try_into().ok())
            .map_or(0, u64::from_le_bytes);
        self.pos += 8;
        w
    }

    /// The next byte, 0 past the end (the low byte of the next word in a word stream).
    pub fn byte(&mut self) -> u8 {
        if self.words {
            return self.word() as u8;
        }
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    /// Whether everything was read.
    pub fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }

    /// The next `N` bytes as a little-endian integer.
    fn uint<const N: usize>(&mut self) -> u64 {
        let mut v = 0u64;
        for i in 0..N {
            v |= u64::from(self.byte()) << (8 * i);
        }
        v
    }

    /// An index in `0..n` (`n > 0`).
    pub fn index(&mut self, n: usize) -> usize {
        usize::from(self.byte()) % n.max(1)
    }

    /// A flag.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// A float: tag `% 4` = 0 raw bit pattern, 1 special value, 2 moderate value `m · 10^e` with
    /// `m ∈ [-32.768, 32.767]`, `e ∈ -6..=6`, 3 a value in `[-1, 1)`. In a word stream, the next word's bit
    /// pattern.
    pub fn f64(&mut self) -> f64 {
        if self.words {
            return f64::from_bits(self.word());
        }
        match self.byte() % 4 {
            0 => f64::from_bits(self.uint::<8>()),
            1 => SPECIAL[self.index(SPECIAL.len())],
            2 => {
                let m = self.uint::<2>() as u16 as i16;
                let e = i32::from(self.byte() % 13) - 6;
                f64::from(m) * 1e-3 * 10f64.powi(e)
            }
            _ => self.uint::<2>() as f64 / 32768.0 - 1.0,
        }
    }

    /// `N` floats.
    pub fn f64s<const N: usize>(&mut self) -> [f64; N] {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64();
        }
        out
    }

    /// `n` floats.
    pub fn f64_vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.f64()).collect()
    }
}

/// Encode raw `f64` bit patterns as a word stream: each read of [`Bytes`] takes the next pattern, so every
/// [`Bytes::f64`] returns exactly `f64::from_bits(b)` of its `b` (and a byte read, its low byte). The proptest
/// suites use it to feed arbitrary bit patterns (`any::<u64>()`).
pub fn encode_bits(bits: &[u64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + bits.len() * 8);
    out.extend_from_slice(&BITS_MAGIC);
    for b in bits {
        out.extend_from_slice(&b.to_le_bytes());
    }
    out
}

/// Whether every value is finite.
pub fn all_finite<'b>(values: impl IntoIterator<Item = &'b f64>) -> bool {
    values.into_iter().all(|v| v.is_finite())
}
