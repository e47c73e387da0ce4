//! Regular two-level fractional factorials 2^(k-p): the design by its generators, the
//! minimum-aberration choice for k factors in N = 2^n runs, the defining relation, wordlength
//! pattern and resolution, the alias structure up to three-factor interactions, blocking,
//! fold-over and centre points. The coded matrix is -1/+1 in Yates order (factor A changes
//! fastest); centre points are rows of 0.
//!
//! A design is k distinct non-zero vectors of GF(2)^n, the columns; every design of full rank is
//! isomorphic to one whose first n columns are the unit vectors (the basic factors A, B, C, ...),
//! so a design is the choice of the p = k - n added columns among the 2^n - 1 - n interaction
//! columns. Factors are lettered A..H, J..Q (I is the identity of the defining relation).
//!
//! The minimum-aberration search ([`minimum_aberration`]) compares wordlength patterns
//! lexicographically from the shortest words up (Fries & Hunter 1980). It enumerates every
//! choice when there are at most [`EXHAUSTIVE_LIMIT`] of them (all 8- and 16-run cases and the
//! small 32-run ones), and otherwise runs a seeded iterated local search (single-column
//! exchanges from a greedy start and from random restarts, with a fixed seed so the answer is
//! reproducible). The local search does not prove minimality; `tests/reference/fractional/`
//! holds the minimum-aberration catalogue of R's FrF2 (Chen, Sun & Wu 1993 for 16 and 32 runs,
//! Block & Mee 2005 for 64 and 128) and the tests check every k <= 15 at 8 to 128 runs against it.

use super::array::OrthogonalArray;
use super::DesignError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Factor letters: A..H, J..Q (I is kept for the identity).
pub const LETTERS: [char; 16] = [
    'A', 'B', 'C', 'D', 'E', 'F', 'G', 'H', 'J', 'K', 'L', 'M', 'N', 'O', 'P', 'Q',
];

/// The most factors a fraction here may have (the letters available).
pub const MAX_FACTORS: usize = 16;

/// Choice counts up to which the minimum-aberration search enumerates every design.
pub const EXHAUSTIVE_LIMIT: u64 = 60_000;

/// A regular 2^(k-p) fraction: the columns as masks over the n basic factors.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fraction {
    /// n: the fraction has 2^n runs.
    base: usize,
    /// The k columns; the first n are the unit vectors.
    columns: Vec<u32>,
    /// The run bits that are the levels of factors: a column's level in a run is the product
    /// of the -1/+1 levels of its bits among these, times -1 for each of its other bits set in
    /// the run (a fold-over's half bit), so a generator `D = AB` gives D = A * B.
    sign_bits: u32,
}

/// One effect of order <= 2 and the effects of order <= 3 aliased with it.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct AliasSet {
    /// The effect, for example `A` or `AB`.
    pub effect: String,
    /// Its aliases of up to three factors (empty when it is clear of them).
    pub aliases: Vec<String>,
}

/// Names an effect (a mask over the k factors) by its letters.
pub fn effect_name(mask: u64) -> String {
    (0..MAX_FACTORS)
        .filter(|i| mask >> i & 1 == 1)
        .map(|i| LETTERS[i])
        .collect()
}

fn binomial(n: u64, k: u64) -> u64 {
    if k > n {
        return 0;
    }
    (0..k).fold(1u64, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}

impl Fraction {
    /// The fraction with basic factors 1..n and the given added columns (masks over the basic
    /// factors, each with at least two bits, all distinct).
    pub fn new(base: usize, added: &[u32]) -> Result<Self, DesignError> {
        let err = |d: String| DesignError::Parameters {
            construction: "fractional factorial".into(),
            detail: d,
        };
        if !(1..=7).contains(&base) {
            return Err(err(format!("2^{base} runs: expected 2 to 128 runs")));
        }
        let mut columns: Vec<u32> = (0..base).map(|i| 1u32 << i).collect();
        for &g in added {
            if g >= 1 << base || g.count_ones() < 2 || columns.contains(&g) {
                return Err(err(format!(
                    "generator column {g}: expected a new interaction of the {base} basic factors"
                )));
            }
            columns.push(g);
        }
        if columns.len() > MAX_FACTORS {
            return Err(err(format!(
                "{} factors: expected at most {MAX_FACTORS}",
                columns.len()
            )));
        }
        Ok(Self {
            base,
            columns,
            sign_bits: (1u32 << base) - 1,
        })
    }
    /// The fraction whose k columns are any distinct non-zero masks over `base` (1 to 8) run
    /// bits that span all of GF(2)^base (so its 2^base runs are distinct), such as a fold-over
    /// ([`super::fold::fold`]): the defining relation is found by elimination, not assumed.
    /// `sign_bits` are the run bits that are factors' levels (see [`Fraction::matrix`]); the
    /// others (a fold's half bit) reverse the sign of the columns that hold them.
    pub fn from_columns(
        base: usize,
        columns: Vec<u32>,
        sign_bits: u32,
    ) -> Result<Self, DesignError> {
        let err = |d: String| DesignError::Parameters {
            construction: "fractional factorial".into(),
            detail: d,
        };
        if !(1..=8).contains(&base) || columns.len() > MAX_FACTORS {
            return Err(err(format!(
                "{} factors in 2^{base} runs: expected 2 to 256 runs and at most {MAX_FACTORS} factors",
                columns.len()
            )));
        }
        for (i, &c) in columns.iter().enumerate() {
            if c == 0 || c >= 1 << base || columns[..i].contains(&c) {
                return Err(err(format!(
                    "column {c}: expected distinct non-zero columns"
                )));
            }
        }
        let f = Self {
            base,
            columns,
            sign_bits,
        };
        if f.rank() < base {
            return Err(err(format!(
                "the columns span 2^{} of the 2^{base} runs: the runs repeat",
                f.rank()
            )));
        }
        Ok(f)
    }
    /// The rank of the columns over GF(2) (n for a fraction of 2^n distinct runs).
    pub fn rank(&self) -> usize {
        self.factors() - self.generator_words().len()
    }
    /// The columns (Yates numbers: bit i is run bit i).
    pub fn columns(&self) -> &[u32] {
        &self.columns
    }
    /// n: the fraction has 2^n runs.
    pub fn base(&self) -> usize {
        self.base
    }
    /// Runs N = 2^n.
    pub fn runs(&self) -> usize {
        1 << self.base
    }
    /// Factors k.
    pub fn factors(&self) -> usize {
        self.columns.len()
    }
    /// The columns of the added factors (Yates numbers: bit i is basic factor i).
    pub fn added_columns(&self) -> &[u32] {
        &self.columns[self.base..]
    }
    /// The generators, for example `["E = ABC", "F = BCD"]`: each factor that is not one of the
    /// independent (basic) factors, taken in order, as the product of basic factors equal to it.
    pub fn generators(&self) -> Vec<String> {
        self.generator_words()
            .into_iter()
            .map(|(j, w)| format!("{} = {}", LETTERS[j], effect_name(w & !(1u64 << j))))
            .collect()
    }
    /// The generator words over the k factors: each dependent factor (one whose column is a
    /// sum of earlier independent columns) times that sum, by Gaussian elimination over GF(2).
    /// For a fraction in standard form the basic factors come first and the words are
    /// "added factor x its interaction".
    fn generator_words(&self) -> Vec<(usize, u64)> {
        // Reduced basis: (vector, the factors whose columns sum to it), one per pivot bit.
        let mut basis: Vec<(u32, u64)> = Vec::new();
        let mut words = Vec::new();
        for (j, &c) in self.columns.iter().enumerate() {
            let (mut v, mut combo) = (c, 1u64 << j);
            for &(b, bc) in &basis {
                if v ^ b < v {
                    v ^= b;
                    combo ^= bc;
                }
            }
            if v == 0 {
                words.push((j, combo));
            } else {
                basis.push((v, combo));
                basis.sort_by_key(|b| std::cmp::Reverse(b.0));
            }
        }
        words
    }
    /// Every word of the defining relation (the 2^p - 1 non-identity elements), as masks.
    pub fn defining_words(&self) -> Vec<u64> {
        let gens: Vec<u64> = self.generator_words().into_iter().map(|(_, w)| w).collect();
        let mut words = Vec::with_capacity((1 << gens.len()) - 1);
        let mut w = 0u64;
        // Gray code: one generator toggles per step.
        for i in 1u64..(1 << gens.len()) {
            w ^= gens[i.trailing_zeros() as usize];
            words.push(w);
        }
        words
    }
    /// The defining relation written out, `I = ABCE = BCDF = ADEF`, shortest words first.
    pub fn defining_relation(&self) -> String {
        let mut words = self.defining_words();
        words.sort_by_key(|&w| (w.count_ones(), effect_name(w)));
        let mut s = String::from("I");
        for w in words {
            s.push_str(" = ");
            s.push_str(&effect_name(w));
        }
        s
    }
    /// The wordlength pattern `[A_1, ..., A_k]`: the number of defining words of each length.
    pub fn wordlength_pattern(&self) -> Vec<usize> {
        let mut a = vec![0usize; self.factors()];
        for w in self.defining_words() {
            a[w.count_ones() as usize - 1] += 1;
        }
        a
    }
    /// The resolution: the length of the shortest defining word (`None` for a full factorial).
    pub fn resolution(&self) -> Option<usize> {
        self.defining_words()
            .iter()
            .map(|w| w.count_ones() as usize)
            .min()
    }
    /// The alias sets of every main effect and two-factor interaction, each with its aliases
    /// of up to three factors.
    pub fn aliases(&self) -> Vec<AliasSet> {
        let words = self.defining_words();
        let k = self.factors();
        let mut effects: Vec<u64> = (0..k).map(|i| 1u64 << i).collect();
        for i in 0..k {
            for j in (i + 1)..k {
                effects.push(1u64 << i | 1u64 << j);
            }
        }
        effects
            .into_iter()
            .map(|e| {
                let mut al: Vec<u64> = words
                    .iter()
                    .map(|w| w ^ e)
                    .filter(|m| m.count_ones() <= 3)
                    .collect();
                al.sort_by_key(|&m| (m.count_ones(), effect_name(m)));
                AliasSet {
                    effect: effect_name(e),
                    aliases: al.into_iter().map(effect_name).collect(),
                }
            })
            .collect()
    }
    /// The run bits that are factors' levels (all of them, but for a fold-over's half bit).
    pub fn sign_bits(&self) -> u32 {
        self.sign_bits
    }
    /// The coded matrix, N rows of -1/+1 in Yates order: a basic factor is -1 where its run
    /// bit is 0, and a generated column is the product of the levels of the basic factors in
    /// its generator (`D = AB`: D = A * B in every run, the principal fraction, whose defining
    /// words all multiply to +1), times -1 in a fold-over's second half where it is folded.
    pub fn matrix(&self) -> Vec<Vec<i8>> {
        (0..self.runs() as u32)
            .map(|r| {
                self.columns
                    .iter()
                    .map(|&c| {
                        // The product of (2 b - 1) over the sign bits of c is -1 to the number
                        // of them at 0; each other bit of c at 1 reverses it.
                        let zeros = (c & self.sign_bits & !r).count_ones();
                        let flips = (c & !self.sign_bits & r).count_ones();
                        if (zeros + flips) % 2 == 0 {
                            1
                        } else {
                            -1
                        }
                    })
                    .collect()
            })
            .collect()
    }
    /// The fraction as an array of 0/1 levels (level 1 = +1), for the GWLP code.
    pub fn to_array(&self) -> OrthogonalArray {
        coded_to_array(
            &self.matrix(),
            &format!("2^({}-{})", self.factors(), self.factors() - self.base),
        )
    }
}

/// A -1/+1 matrix as an array of 0/1 levels (level index 1 for +1); rows of 0 are dropped.
pub fn coded_to_array(m: &[Vec<i8>], name: &str) -> OrthogonalArray {
    let k = m.first().map_or(0, |r| r.len());
    let data: Vec<u8> = m
        .iter()
        .filter(|r| r.iter().any(|&v| v != 0))
        .flat_map(|r| r.iter().map(|&v| u8::from(v > 0)))
        .collect();
    OrthogonalArray::new(name, vec![2; k], data).expect("a coded two-level matrix is an array")
}

/// Wordlength pattern from length 3 up of the fraction with these added columns (fast path
/// for the search: no allocation beyond the counts).
fn pattern_of(base: usize, added: &[u32], k: usize) -> Vec<u32> {
    let mut a = vec![0u32; k + 1];
    let gens: Vec<u64> = added
        .iter()
        .enumerate()
        .map(|(i, &g)| g as u64 | 1u64 << (base + i))
        .collect();
    let mut w = 0u64;
    for i in 1u64..(1 << gens.len()) {
        w ^= gens[i.trailing_zeros() as usize];
        a[w.count_ones() as usize] += 1;
    }
    a.drain(..3.min(a.len()));
    a
}

/// Search state: the interaction columns available and the target size.
struct Search {
    base: usize,
    k: usize,
    pool: Vec<u32>,
}

impl Search {
    fn score(&self, pick: &[usize]) -> Vec<u32> {
        let cols: Vec<u32> = pick.iter().map(|&i| self.pool[i]).collect();
        pattern_of(self.base, &cols, self.k)
    }

    /// Every p-subset of the pool in lexicographic order; the best pattern.
    fn exhaustive(&self, p: usize) -> (Vec<usize>, Vec<u32>) {
        let m = self.pool.len();
        let mut idx: Vec<usize> = (0..p).collect();
        let mut best = (idx.clone(), self.score(&idx));
        loop {
            if !next_choice(&mut idx, m) {
                return best;
            }
            let s = self.score(&idx);
            if s < best.1 {
                best = (idx.clone(), s);
            }
        }
    }

    /// Best single-column exchanges until none improves.
    fn descend(&self, mut pick: Vec<usize>) -> (Vec<usize>, Vec<u32>) {
        let mut cur = self.score(&pick);
        loop {
            let mut improved = false;
            for slot in 0..pick.len() {
                for cand in 0..self.pool.len() {
                    if pick.contains(&cand) {
                        continue;
                    }
                    let old = pick[slot];
                    pick[slot] = cand;
                    let s = self.score(&pick);
                    if s < cur {
                        cur = s;
                        improved = true;
                    } else {
                        pick[slot] = old;
                    }
                }
            }
            if !improved {
                return (pick, cur);
            }
        }
    }

    /// Greedy start: add the column that keeps the pattern smallest, one at a time.
    fn greedy(&self, p: usize) -> Vec<usize> {
        let mut pick: Vec<usize> = Vec::with_capacity(p);
        while pick.len() < p {
            let best = (0..self.pool.len())
                .filter(|c| !pick.contains(c))
                .min_by_key(|&c| {
                    let mut t = pick.clone();
                    t.push(c);
                    self.score(&t)
                })
                .expect("the pool holds more columns than are picked");
            pick.push(best);
        }
        pick
    }

    /// Iterated local search from the greedy start and seeded random restarts and kicks.
    fn local(&self, p: usize, rounds: usize) -> (Vec<usize>, Vec<u32>) {
        let mut rng = ChaCha8Rng::seed_from_u64(0x2f_5eed);
        let mut best = self.descend(self.greedy(p));
        for round in 0..rounds {
            let start: Vec<usize> = if round % 2 == 0 {
                rand::seq::index::sample(&mut rng, self.pool.len(), p).into_vec()
            } else {
                // Kick: replace a few columns of the best design at random.
                let mut s = best.0.clone();
                for _ in 0..(1 + p / 3) {
                    let slot = rng.gen_range(0..p);
                    let c = rng.gen_range(0..self.pool.len());
                    if !s.contains(&c) {
                        s[slot] = c;
                    }
                }
                s
            };
            let r = self.descend(start);
            if r.1 < best.1 {
                best = r;
            }
        }
        best
    }
}

/// The fraction of `k` factors given by its generators, one per added factor, each
/// `LETTER = WORD` (`"D = ABC"`, spaces optional): the added factors are the last p = number of
/// generators letters (after the basic factors A, B, ...), each named once, and every word is a
/// product of at least two basic factors. Signs (`-ABC`, the other half) are not supported.
pub fn from_generators(k: usize, generators: &[String]) -> Result<Fraction, DesignError> {
    let err = |d: String| DesignError::Parameters {
        construction: "fractional factorial".into(),
        detail: d,
    };
    let p = generators.len();
    if k > MAX_FACTORS || p >= k {
        return Err(err(format!(
            "{p} generators for {k} factors: expected fewer generators than factors and at most {MAX_FACTORS} factors"
        )));
    }
    let base = k - p;
    let mut added = vec![None; p];
    for g in generators {
        let (lhs, rhs) = g.split_once('=').ok_or_else(|| {
            err(format!(
                "generator '{g}': expected LETTER = WORD, e.g. D = ABC"
            ))
        })?;
        let lhs = lhs.trim();
        let slot = LETTERS[base..k]
            .iter()
            .position(|c| lhs.len() == 1 && lhs.starts_with(*c))
            .ok_or_else(|| {
                err(format!(
                    "generator '{g}': the left side must be one of the added factors {}",
                    LETTERS[base..k].iter().collect::<String>()
                ))
            })?;
        if added[slot].is_some() {
            return Err(err(format!(
                "generator '{g}': factor {lhs} is generated twice"
            )));
        }
        let mut mask = 0u32;
        for ch in rhs.trim().chars().filter(|c| !c.is_whitespace()) {
            let bit = LETTERS[..base]
                .iter()
                .position(|&c| c == ch)
                .ok_or_else(|| {
                    err(format!(
                        "generator '{g}': '{ch}' is not a basic factor ({})",
                        LETTERS[..base].iter().collect::<String>()
                    ))
                })?;
            if mask >> bit & 1 == 1 {
                return Err(err(format!("generator '{g}': '{ch}' appears twice")));
            }
            mask |= 1 << bit;
        }
        added[slot] = Some(mask);
    }
    let cols: Vec<u32> = added.into_iter().map(|m| m.unwrap_or(0)).collect();
    Fraction::new(base, &cols)
}

/// The minimum-aberration 2^(k-p) fraction of k factors in `runs` runs (see the module header
/// for the method); `runs` a power of two from 4 to 128, k from log2(runs) to runs - 1.
pub fn minimum_aberration(k: usize, runs: usize) -> Result<Fraction, DesignError> {
    let err = |d: String| DesignError::Parameters {
        construction: "fractional factorial".into(),
        detail: d,
    };
    if !runs.is_power_of_two() || !(4..=128).contains(&runs) {
        return Err(err(format!(
            "--runs {runs}: expected a power of 2 from 4 to 128"
        )));
    }
    let base = runs.trailing_zeros() as usize;
    if k < base {
        return Err(err(format!(
            "{k} factors in {runs} runs: the full factorial has only {} runs; use --runs {} (or replicate)",
            1usize << k,
            1usize << k
        )));
    }
    if k >= runs || k > MAX_FACTORS {
        return Err(err(format!(
            "{k} factors in {runs} runs: expected at most {} factors",
            (runs - 1).min(MAX_FACTORS)
        )));
    }
    let p = k - base;
    if p == 0 {
        return Fraction::new(base, &[]);
    }
    let pool: Vec<u32> = (1u32..1 << base).filter(|c| c.count_ones() >= 2).collect();
    let s = Search { base, k, pool };
    let (pick, _) = if binomial(s.pool.len() as u64, p as u64) <= EXHAUSTIVE_LIMIT {
        s.exhaustive(p)
    } else {
        s.local(p, 60)
    };
    let mut cols: Vec<u32> = pick.iter().map(|&i| s.pool[i]).collect();
    cols.sort_unstable();
    Fraction::new(base, &cols)
}

/// A blocking of a fraction into 2^q blocks: the block generators (interactions of the basic
/// factors) and the effects of up to two factors that are confounded with blocks.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct Blocking {
    /// Number of blocks 2^q.
    pub blocks: usize,
    /// Block generators as effects of the basic factors, for example `["ABD"]`.
    pub generators: Vec<String>,
    /// Two-factor interactions confounded with blocks (no main effect ever is).
    pub confounded_two_factor: Vec<String>,
    /// 1-based block of each run, in the order of [`Fraction::matrix`].
    pub block_of_run: Vec<usize>,
}

/// Splits the fraction into `blocks` = 2^q blocks by q independent interaction columns chosen so
/// that no main effect is confounded with blocks and as few two-factor interactions as possible
/// are (exhaustive over the column choices).
pub fn block(f: &Fraction, blocks: usize) -> Result<Blocking, DesignError> {
    block_with(f, blocks, &[])
}

/// The span of the generators `gens` (every non-empty product), as run-bit masks.
fn span(gens: &[u32]) -> Vec<u32> {
    (1u32..1 << gens.len())
        .map(|m| {
            (0..gens.len())
                .filter(|b| m >> b & 1 == 1)
                .fold(0u32, |acc, b| acc ^ gens[b])
        })
        .collect()
}

/// Every choice of `q` of `0..m` in lexicographic order (one empty choice when q = 0).
fn choices(m: usize, q: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    if q > m {
        return out;
    }
    let mut idx: Vec<usize> = (0..q).collect();
    loop {
        out.push(idx.clone());
        if !next_choice(&mut idx, m) {
            return out;
        }
    }
}

/// Advances `idx` (a strictly increasing choice from `0..m`) to the next choice in
/// lexicographic order; false when it was the last.
fn next_choice(idx: &mut [usize], m: usize) -> bool {
    let q = idx.len();
    let mut i = q;
    while i > 0 && idx[i - 1] == m - q + i - 1 {
        i -= 1;
    }
    if i == 0 {
        return false;
    }
    idx[i - 1] += 1;
    for j in i..q {
        idx[j] = idx[j - 1] + 1;
    }
    true
}

/// As [`block`], with the block generators `forced` (run-bit masks, such as the fold-over's
/// half) kept and the others chosen as there: `blocks` counts all the blocks.
pub fn block_with(f: &Fraction, blocks: usize, forced: &[u32]) -> Result<Blocking, DesignError> {
    let err = |d: String| DesignError::Parameters {
        construction: "blocking".into(),
        detail: d,
    };
    if !blocks.is_power_of_two() || blocks < 2 || blocks > f.runs() / 2 {
        return Err(err(format!(
            "{blocks} blocks: expected a power of 2 from 2 to {}",
            f.runs() / 2
        )));
    }
    let q = blocks.trailing_zeros() as usize;
    if forced.len() > q {
        return Err(err(format!(
            "{blocks} blocks: the design already has {} blocks",
            1usize << forced.len()
        )));
    }
    let mains: Vec<u32> = f.columns.clone();
    let twos: Vec<(u32, u64)> = (0..f.factors())
        .flat_map(|i| ((i + 1)..f.factors()).map(move |j| (i, j)))
        .map(|(i, j)| (f.columns[i] ^ f.columns[j], 1u64 << i | 1u64 << j))
        .collect();
    let free: Vec<u32> = (1u32..1 << f.base).collect();
    let mut best: Option<(usize, Vec<u32>)> = None;
    for idx in choices(free.len(), q - forced.len()) {
        let mut gens = forced.to_vec();
        gens.extend(idx.iter().map(|&i| free[i]));
        let sp = span(&gens);
        let full_rank = sp.iter().all(|&v| v != 0);
        if full_rank && !sp.iter().any(|v| mains.contains(v)) {
            let lost = twos.iter().filter(|(c, _)| sp.contains(c)).count();
            if best.as_ref().is_none_or(|(b, _)| lost < *b) {
                best = Some((lost, gens));
            }
        }
    }
    let (_, gens) = best.ok_or_else(|| {
        err(format!(
            "no way to split {} runs into {blocks} blocks without confounding a main effect",
            f.runs()
        ))
    })?;
    let sp = span(&gens);
    let mut confounded: Vec<u64> = twos
        .iter()
        .filter(|(c, _)| sp.contains(c))
        .map(|&(_, e)| e)
        .collect();
    confounded.sort_unstable_by_key(|&e| effect_name(e));
    let block_of_run = (0..f.runs() as u32)
        .map(|r| {
            1 + gens
                .iter()
                .enumerate()
                .map(|(b, &g)| (((r & g).count_ones() % 2) as usize) << b)
                .sum::<usize>()
        })
        .collect();
    Ok(Blocking {
        blocks,
        generators: gens.iter().map(|&g| run_effect_name(f, g)).collect(),
        confounded_two_factor: confounded.into_iter().map(effect_name).collect(),
        block_of_run,
    })
}

/// Names a run-bit mask as the product of the independent (basic) factors whose columns
/// multiply to it (for a fraction in standard form, the basic-factor letters of the mask).
fn run_effect_name(f: &Fraction, g: u32) -> String {
    let dependent: Vec<usize> = f.generator_words().iter().map(|&(j, _)| j).collect();
    let basic: Vec<usize> = (0..f.factors())
        .filter(|j| !dependent.contains(j))
        .collect();
    (1u64..1 << basic.len())
        .find(|e| {
            (0..basic.len())
                .filter(|i| e >> i & 1 == 1)
                .fold(0u32, |acc, i| acc ^ f.columns[basic[i]])
                == g
        })
        .map(|e| {
            (0..basic.len())
                .filter(|i| e >> i & 1 == 1)
                .map(|i| LETTERS[basic[i]])
                .collect()
        })
        .expect("the basic columns span every run-bit mask")
}

/// The full fold-over: the matrix followed by its mirror image (every sign reversed), which
/// frees every main effect from two-factor interactions.
pub fn fold_over(m: &[Vec<i8>]) -> Vec<Vec<i8>> {
    let mut out = m.to_vec();
    out.extend(m.iter().map(|r| r.iter().map(|&v| -v).collect::<Vec<i8>>()));
    out
}

/// The matrix with `centre` rows of 0 (centre points) appended.
pub fn with_centre_points(m: &[Vec<i8>], centre: usize) -> Vec<Vec<i8>> {
    let k = m.first().map_or(0, |r| r.len());
    let mut out = m.to_vec();
    out.extend(std::iter::repeat_n(vec![0i8; k], centre));
    out
}

/// What `design fractional` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FractionalRequest {
    /// Factors k.
    pub factors: usize,
    /// Runs N of the fraction (a power of 2).
    pub runs: usize,
    /// The least resolution accepted.
    pub resolution: Option<usize>,
    /// Blocks (1 for none; a power of 2).
    pub blocks: usize,
    /// Append the mirror image (full fold-over).
    pub fold_over: bool,
    /// Centre runs appended (rows of 0).
    pub center: usize,
}

/// A fractional factorial as printed: the fraction's structure and the coded runs.
#[derive(Debug, Clone, Serialize)]
pub struct FractionalDesign {
    /// Rows of the matrix (fraction, its fold-over, centre runs).
    pub runs: usize,
    /// Runs of the fraction itself, 2^(k-p).
    pub fraction_runs: usize,
    /// Factors k.
    pub factors: usize,
    /// Factor letters.
    pub names: Vec<String>,
    /// Generators of the two-level runs printed (after a fold-over, the combined design's),
    /// `E = ABC`.
    pub generators: Vec<String>,
    /// Defining relation of the two-level runs printed, `I = ABCE = ...`.
    pub defining_relation: String,
    /// Resolution of the two-level runs printed (after a fold-over), absent for a full factorial.
    pub resolution: Option<usize>,
    /// `[A_1, ..., A_k]` of the two-level runs printed, from the project's exact GWLP.
    pub wordlength_pattern: Vec<usize>,
    /// Alias sets of main effects and two-factor interactions of the two-level runs printed.
    pub aliases: Vec<AliasSet>,
    /// The fraction's own generators and defining relation, with a fold-over (absent without).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub before_fold_over: Option<BeforeFoldOver>,
    /// The blocking, when asked for.
    pub blocking: Option<Blocking>,
    /// 1-based block of each row (centre runs spread over the blocks in turn).
    pub block: Vec<usize>,
    /// Whether the mirror image was appended.
    pub fold_over: bool,
    /// Centre runs.
    pub center: usize,
    /// Coded runs: -1/+1, centre runs 0.
    pub matrix: Vec<Vec<i8>>,
}

/// The fraction a fold-over was made of.
#[derive(Debug, Clone, Serialize)]
pub struct BeforeFoldOver {
    /// Its generators.
    pub generators: Vec<String>,
    /// Its defining relation.
    pub defining_relation: String,
}

/// Builds the minimum-aberration fraction and everything `design fractional` prints.
pub fn design(req: &FractionalRequest) -> Result<FractionalDesign, DesignError> {
    super::rsm::check_center("fractional factorial", req.center)?;
    let f = minimum_aberration(req.factors, req.runs)?;
    let res = f.resolution();
    if let Some(want) = req.resolution {
        if res.is_some_and(|r| r < want) {
            let fewest = (req.runs.trailing_zeros()..=7)
                .map(|n| 1usize << n)
                .find(|&n| {
                    minimum_aberration(req.factors, n)
                        .is_ok_and(|g| g.resolution().is_none_or(|r| r >= want))
                });
            return Err(DesignError::Parameters {
                construction: "fractional factorial".into(),
                detail: format!(
                    "no 2^({}-{}) design of resolution {want} in {} runs: the minimum-aberration one has resolution {}{}",
                    req.factors,
                    req.factors - req.runs.trailing_zeros() as usize,
                    req.runs,
                    res.unwrap_or(0),
                    fewest.map_or(String::new(), |n| format!("; {n} runs reach it"))
                ),
            });
        }
    }
    let blocking = if req.blocks > 1 {
        Some(block(&f, req.blocks)?)
    } else {
        None
    };
    let mut m = f.matrix();
    let mut blk: Vec<usize> = blocking
        .as_ref()
        .map_or(vec![1; m.len()], |b| b.block_of_run.clone());
    if req.fold_over {
        m = fold_over(&m);
        blk = blk.iter().chain(blk.iter()).copied().collect();
    }
    // The runs printed, as a fraction: with a fold-over the engine's combined design (a full
    // fold-over that frees no word, as of a resolution-IV fraction, repeats the runs, whose
    // relation is then the fraction's own).
    let folded = if req.fold_over {
        super::fold::fold(&f, &super::fold::Fold::Full).ok()
    } else {
        None
    };
    let printed = folded.as_ref().unwrap_or(&f);
    let nb = req.blocks.max(1);
    let g = super::gwlp::Gwlp::of(&coded_to_array(&m, "fraction"));
    let wlp: Vec<usize> = g
        .values()
        .iter()
        .skip(1)
        .map(|v| v.round() as usize)
        .collect();
    let m = with_centre_points(&m, req.center);
    blk.extend((0..req.center).map(|i| 1 + i % nb));
    Ok(FractionalDesign {
        runs: m.len(),
        fraction_runs: f.runs(),
        factors: f.factors(),
        names: LETTERS[..f.factors()]
            .iter()
            .map(|c| c.to_string())
            .collect(),
        generators: printed.generators(),
        defining_relation: printed.defining_relation(),
        resolution: g.resolution(),
        wordlength_pattern: wlp,
        aliases: printed.aliases(),
        before_fold_over: req.fold_over.then(|| BeforeFoldOver {
            generators: f.generators(),
            defining_relation: f.defining_relation(),
        }),
        blocking,
        block: blk,
        fold_over: req.fold_over,
        center: req.center,
        matrix: m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::gwlp;

    #[test]
    fn generators_give_the_fraction_they_name() {
        // 2^(4-1) with D = ABC: the word is D x ABC = ABCD, so I = ABCD, resolution IV.
        let f = from_generators(4, &["D = ABC".into()]).unwrap();
        assert_eq!(f.defining_relation(), "I = ABCD");
        assert_eq!(f.resolution(), Some(4));
        // 2^(6-2) with E = ABC, F = BCD: words ABCE, BCDF and their product ADEF (by hand).
        let g = from_generators(6, &["F=BCD".into(), "E = ABC".into()]).unwrap();
        assert_eq!(g.defining_relation(), "I = ABCE = ADEF = BCDF");
        // D = AB is a valid (resolution III) generator; the rest name no added factor, a
        // factor that is not basic, no '=', a repeated letter or a single factor.
        assert_eq!(
            from_generators(4, &["D = AB".into()]).unwrap().resolution(),
            Some(3)
        );
        for bad in ["E = ABC", "D = ABE", "D ABC", "D = AA", "D = A"] {
            assert!(from_generators(4, &[bad.into()]).is_err(), "{bad}");
        }
    }

    #[test]
    fn every_generator_holds_as_written_in_every_run() {
        // The principal fraction: a generator `D = AB` means D = A * B in -1/+1 levels, for
        // words of even length too (Montgomery, DAE, section 8.2: the 2^(3-1) with C = AB is
        // the four runs (-,-,+), (+,-,-), (-,+,-), (+,+,+)).
        let half = from_generators(3, &["C = AB".into()]).unwrap();
        assert_eq!(
            half.matrix(),
            vec![
                vec![-1, -1, 1],
                vec![1, -1, -1],
                vec![-1, 1, -1],
                vec![1, 1, 1]
            ]
        );
        // Every defining word of a minimum-aberration fraction, of any length, multiplies to
        // +1 in every run.
        for (k, runs) in [(3, 4), (5, 8), (6, 16), (7, 8), (9, 32), (15, 64)] {
            let f = minimum_aberration(k, runs).unwrap();
            let m = f.matrix();
            for w in f.defining_words() {
                for row in &m {
                    let product: i32 = (0..k)
                        .filter(|&i| w >> i & 1 == 1)
                        .map(|i| i32::from(row[i]))
                        .product();
                    assert_eq!(product, 1, "k {k}, {runs} runs, word {}", effect_name(w));
                }
            }
        }
    }

    #[test]
    fn half_fraction_of_four_factors_by_hand() {
        // 2^(4-1) with D = ABC: I = ABCD, resolution IV, A_4 = 1; A is aliased with BCD only,
        // AB with CD.
        let f = Fraction::new(3, &[0b111]).unwrap();
        assert_eq!(f.generators(), vec!["D = ABC"]);
        assert_eq!(f.defining_relation(), "I = ABCD");
        assert_eq!(f.wordlength_pattern(), vec![0, 0, 0, 1]);
        assert_eq!(f.resolution(), Some(4));
        let al = f.aliases();
        assert_eq!(
            al[0],
            AliasSet {
                effect: "A".into(),
                aliases: vec!["BCD".into()]
            }
        );
        let ab = al.iter().find(|a| a.effect == "AB").unwrap();
        assert_eq!(ab.aliases, vec!["CD"]);
        // Row 1 (Yates order) is all minus; row 2 has A = +1, so D = ABC = +1.
        let m = f.matrix();
        assert_eq!(m[0], vec![-1, -1, -1, -1]);
        assert_eq!(m[1], vec![1, -1, -1, 1]);
        // The project's GWLP on the coded matrix agrees.
        assert_eq!(gwlp::gwlp(&f.to_array()), vec![1.0, 0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn fold_over_removes_odd_words() {
        // 2^(3-1), C = AB (resolution III): folded, the 8 runs are the full 2^3 (no words).
        let f = Fraction::new(2, &[0b11]).unwrap();
        let folded = fold_over(&f.matrix());
        let g = gwlp::Gwlp::of(&coded_to_array(&folded, "fold"));
        assert_eq!(g.resolution(), None);
        let c = with_centre_points(&f.matrix(), 3);
        assert_eq!((c.len(), c[6].clone()), (7, vec![0, 0, 0]));
    }

    #[test]
    fn blocking_a_full_two_cubed_confounds_abc() {
        // 2^3 in two blocks: the textbook choice confounds ABC, no two-factor interaction.
        let f = Fraction::new(3, &[]).unwrap();
        let b = block(&f, 2).unwrap();
        assert_eq!(b.generators, vec!["ABC"]);
        assert!(b.confounded_two_factor.is_empty());
        assert_eq!(b.block_of_run.iter().filter(|&&x| x == 1).count(), 4);
    }

    #[test]
    fn minimum_aberration_matches_the_frf2_catalogue() {
        // tests/reference/fractional/frf2_ma_catalogue.json: the first (minimum-aberration)
        // entry "k-p.1" of R FrF2 2.3-4's catalogue `catlg` for every k <= 15 at 8 to 128 runs,
        // with its resolution and wordlength pattern from length 3 (as long as FrF2 stores it).
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/reference/fractional/frf2_ma_catalogue.json");
        let cat: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let cat = cat.as_array().unwrap();
        assert_eq!(cat.len(), 42);
        for e in cat {
            let (k, n) = (
                e["factors"].as_u64().unwrap() as usize,
                e["runs"].as_u64().unwrap() as usize,
            );
            let f = minimum_aberration(k, n).unwrap();
            let ours = f.wordlength_pattern();
            // The project's GWLP code on the coded matrix gives the same pattern.
            let g = gwlp::gwlp(&f.to_array());
            for (j, &a) in ours.iter().enumerate() {
                assert_eq!(g[j + 1], a as f64, "{k} factors, {n} runs, A{}", j + 1);
            }
            let want: Vec<usize> = e["wlp_from_3"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap() as usize)
                .collect();
            let got: Vec<usize> = ours.iter().skip(2).take(want.len()).copied().collect();
            let want: Vec<usize> = want.into_iter().take(got.len()).collect();
            assert_eq!(
                got,
                want,
                "{k} factors in {n} runs ({}): {:?}",
                e["name"],
                f.generators()
            );
            assert_eq!(
                f.resolution(),
                Some(e["resolution"].as_u64().unwrap() as usize),
                "{k}/{n}"
            );
            // The catalogue's own generators give the same pattern (our word counting is right).
            let gens: Vec<u32> = e["generators_yates"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap() as u32)
                .collect();
            let theirs = Fraction::new(n.trailing_zeros() as usize, &gens).unwrap();
            assert_eq!(
                theirs.wordlength_pattern(),
                ours,
                "{k}/{n} catalogue generators"
            );
        }
    }

    #[test]
    fn errors_name_the_limits() {
        assert!(minimum_aberration(3, 16)
            .unwrap_err()
            .to_string()
            .contains("--runs 8"));
        assert!(minimum_aberration(8, 8).is_err());
        assert!(minimum_aberration(5, 12).is_err());
    }
}
