//! Analysis of variance for factorial data: orthogonal arrays (error from unassigned columns or
//! replicates), unbalanced data and missing runs, with pooling, F and p, percent contribution
//! and, for saturated designs, Lenth's pseudo standard error.
//!
//! Method. Observations are first reduced to cells (one per populated combination of factor
//! levels): count, mean and within-cell sum of squares, by compensated two-pass sums. These are
//! sufficient statistics for any model in the factors, so the linear model is then fitted by
//! double-double Householder QR ([`super::qr`]) on one row per cell, weighted by sqrt(count),
//! with sum-to-zero (effect) coding. Error SS = within-cell SS + weighted lack of fit of the
//! cell means. Terms' sums of squares:
//! - sequential (type I): squared QR effects of each term's columns in the order given
//!   (main effects in factor order, then interactions);
//! - partial (type III): each term entered last after all others, with sum-to-zero coding.
//!
//! For a balanced orthogonal array both are the classical level-sum formulas.
//!
//! Pooling: terms named by the caller are left out of the model, so their SS and df join the
//! error. The automatic rule pools, one at a time and smallest mean square first, every term whose
//! mean square is below the current error mean square, as long as the pooled terms hold at most
//! half of the terms' degrees of freedom; with no error df at all the smallest-MS term is pooled
//! first (there is no error MS to compare with). Each pooled term's reason is reported.

use super::dd::Dd;
use super::factor::FactorColumn;
use super::lenth::{self, Lenth};
use super::lsmeans::{CellFit, Solved};
use super::qr::{self, LeastSquares};
use super::sum::NeumaierSum;
use super::{f_p_value, StatsError};
use serde::Serialize;
use std::collections::HashMap;

/// Which sums of squares to report for the terms. One spelling everywhere: `I`, `II`, `III`
/// (the CLI's `--ss-type` and a study file), with `sequential`/`1`, `hierarchical`/`2` and
/// `partial`/`3` as aliases.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize, clap::ValueEnum,
)]
pub enum SsType {
    /// Type I: each term adjusted for the terms before it (sequential).
    #[default]
    #[value(name = "I", alias = "i", alias = "1", alias = "sequential")]
    #[serde(rename = "I", alias = "i", alias = "1", alias = "sequential")]
    Sequential,
    /// Type II: each term adjusted for every term that does not contain it (hierarchical).
    #[value(name = "II", alias = "ii", alias = "2", alias = "hierarchical")]
    #[serde(rename = "II", alias = "ii", alias = "2", alias = "hierarchical")]
    Hierarchical,
    /// Type III: each term adjusted for all others, with sum-to-zero coding (partial).
    #[value(name = "III", alias = "iii", alias = "3", alias = "partial")]
    #[serde(rename = "III", alias = "iii", alias = "3", alias = "partial")]
    Partial,
}

impl SsType {
    /// The label printed in tables and JSON (`ss_type`).
    pub fn label(self) -> &'static str {
        match self {
            SsType::Sequential => "I (sequential)",
            SsType::Hierarchical => "II (hierarchical)",
            SsType::Partial => "III (partial, sum-to-zero coding)",
        }
    }
}

impl std::str::FromStr for SsType {
    type Err = StatsError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        <SsType as clap::ValueEnum>::from_str(s.trim(), true).map_err(|_| {
            StatsError::invalid(format!(
                "'{s}' is not a type of sums of squares (I, II or III; sequential, hierarchical or partial)"
            ))
        })
    }
}

/// What to fit.
#[derive(Debug, Clone, Default)]
pub struct AnovaOptions {
    /// Interactions, each a list of factor names (for example `["A", "B"]` for A:B).
    pub interactions: Vec<Vec<String>>,
    /// Terms to pool into the error by name.
    pub pool: Vec<String>,
    /// Apply the automatic pooling rule (module docs).
    pub pool_auto: bool,
    /// Sums of squares for the terms.
    pub ss_type: SsType,
}

/// One row of the ANOVA table.
#[derive(Debug, Clone, Serialize)]
pub struct AnovaRow {
    /// Term name, `Error` or `Total`.
    pub source: String,
    /// Degrees of freedom.
    pub df: usize,
    /// Sum of squares.
    pub ss: f64,
    /// Mean square (null for Total, or with no df).
    pub ms: Option<f64>,
    /// F ratio against the error (null where undefined).
    pub f: Option<f64>,
    /// p-value of F (null where undefined).
    pub p: Option<f64>,
    /// Percent contribution 100 SS / SST (`contribution_pct` in JSON, as in every report).
    #[serde(rename = "contribution_pct")]
    pub percent: f64,
    /// Taguchi's pure percent contribution 100 max(SS - df MSe, 0) / SST (error row: the
    /// remainder, so the column sums to 100; `pure_contribution_pct` in JSON).
    #[serde(rename = "pure_contribution_pct")]
    pub percent_pure: Option<f64>,
    /// Partial eta squared SS / (SS + SSE) (null for Error and Total, or with no error df).
    pub partial_eta_sq: Option<f64>,
    /// Omega squared (SS - df MSe) / (SST + MSe) (null for Error and Total, or with no error
    /// df; negative when the term explains less than the error would by chance).
    pub omega_sq: Option<f64>,
}

/// A term moved into the error.
#[derive(Debug, Clone, Serialize)]
pub struct PooledTerm {
    /// Term name.
    pub source: String,
    /// Its degrees of freedom.
    pub df: usize,
    /// Its sum of squares when it was pooled.
    pub ss: f64,
    /// Its mean square when it was pooled.
    pub ms: f64,
    /// Why it was pooled.
    pub reason: String,
}

/// The ANOVA result.
#[derive(Debug, Clone, Serialize)]
pub struct AnovaTable {
    /// Terms, then `Error` and `Total`.
    pub rows: Vec<AnovaRow>,
    /// R^2 = SS model / (SS model + SS error).
    pub r_squared: f64,
    /// sqrt(MS error); null with no error df.
    pub residual_sd: Option<f64>,
    /// Names of the pooled terms.
    pub pooled: Vec<String>,
    /// Pooled terms with their reasons.
    pub pooling: Vec<PooledTerm>,
    /// Which sums of squares the term rows hold.
    pub ss_type: &'static str,
    /// Number of observations.
    pub n: usize,
    /// Number of populated cells (distinct level combinations).
    pub cells: usize,
    /// True when no degrees of freedom are left for error.
    pub saturated: bool,
    /// Notes for the reader (saturated design, unbalanced data).
    pub notes: Vec<String>,
    /// Lenth's analysis of the contrasts when the design is saturated.
    pub lenth: Option<Lenth>,
    /// The labelled single-degree-of-freedom contrasts of the terms (for a half-normal plot).
    #[serde(skip)]
    pub contrasts: Vec<(String, f64)>,
    /// Grand mean of the (possibly centred) response.
    pub grand_mean: f64,
    /// The fitted final model, for least-squares means, the optimum and comparisons.
    #[serde(skip)]
    pub model: CellFit,
}

/// Cell summaries: the sufficient statistics of a factorial model.
#[derive(Debug, Clone)]
pub struct Cells {
    /// Level code of each factor, per cell.
    pub levels: Vec<Vec<usize>>,
    /// Observations per cell.
    pub count: Vec<usize>,
    /// Cell means.
    pub mean: Vec<f64>,
    /// Within-cell sums of squared deviations.
    pub within: Vec<f64>,
    /// Overall mean.
    pub grand_mean: f64,
    /// Total sum of squares about the grand mean.
    pub sst: f64,
    /// Number of observations.
    pub n: usize,
}

/// Groups observations by level combination (one pass for sums, one for within-cell SS).
pub fn cells(factors: &[FactorColumn], y: &[f64]) -> Result<Cells, StatsError> {
    let n = y.len();
    for f in factors {
        if f.codes.len() != n {
            return Err(StatsError::invalid(format!(
                "factor '{}' has {} values but the response has {n}",
                f.name,
                f.codes.len()
            )));
        }
    }
    let n_levels: Vec<usize> = factors.iter().map(FactorColumn::n_levels).collect();
    let mut sums = CellSums::new(&n_levels);
    let mut cell_of = vec![0u32; n];
    let mut codes = vec![0usize; factors.len()];
    for i in 0..n {
        for (c, f) in codes.iter_mut().zip(factors) {
            *c = f.codes[i];
        }
        cell_of[i] = sums.add(&codes, y[i]);
    }
    let mut deviations = sums.deviations()?;
    for i in 0..n {
        deviations.add(cell_of[i], y[i]);
    }
    Ok(deviations.finish())
}

/// The first pass of [`cells`], observation by observation (so that a reader can feed it while
/// a file streams): each level combination becomes a cell when first seen, and its responses
/// are added by a compensated sum in the order they come.
#[derive(Debug, Clone)]
pub struct CellSums {
    strides: Vec<u64>,
    dense: bool,
    dense_map: Vec<u32>,
    sparse_map: HashMap<u64, u32>,
    sums: Vec<NeumaierSum>,
    count: Vec<usize>,
    levels: Vec<Vec<usize>>,
    n: usize,
}

impl CellSums {
    /// No observation yet, for factors of these numbers of levels.
    pub fn new(n_levels: &[usize]) -> Self {
        let mut strides = Vec::with_capacity(n_levels.len());
        let mut total: u128 = 1;
        for &l in n_levels {
            strides.push(total as u64);
            total = total.saturating_mul(l.max(1) as u128);
        }
        let dense = total <= (1 << 22);
        Self {
            strides,
            dense,
            dense_map: if dense {
                vec![u32::MAX; total as usize]
            } else {
                Vec::new()
            },
            sparse_map: HashMap::new(),
            sums: Vec::new(),
            count: Vec::new(),
            levels: Vec::new(),
            n: 0,
        }
    }

    fn key(&self, codes: &[usize]) -> u64 {
        codes
            .iter()
            .zip(&self.strides)
            .map(|(&c, &s)| c as u64 * s)
            .sum()
    }

    /// Adds one observation with these level codes (one per factor); returns its cell.
    pub fn add(&mut self, codes: &[usize], y: f64) -> u32 {
        let key = self.key(codes);
        let slot = if self.dense {
            &mut self.dense_map[key as usize]
        } else {
            self.sparse_map.entry(key).or_insert(u32::MAX)
        };
        if *slot == u32::MAX {
            *slot = self.sums.len() as u32;
            self.sums.push(NeumaierSum::new());
            self.count.push(0);
            self.levels.push(codes.to_vec());
        }
        let c = *slot as usize;
        self.sums[c].add(y);
        self.count[c] += 1;
        self.n += 1;
        c as u32
    }

    /// The cell of an observation with these codes (None for a combination never added).
    pub fn cell_of(&self, codes: &[usize]) -> Option<u32> {
        let key = self.key(codes);
        let slot = if self.dense {
            self.dense_map[key as usize]
        } else {
            *self.sparse_map.get(&key)?
        };
        (slot != u32::MAX).then_some(slot)
    }

    /// The cell means, and the second pass that sums each observation's deviation from its
    /// cell mean.
    pub fn deviations(self) -> Result<CellDeviations, StatsError> {
        if self.n == 0 {
            return Err(StatsError::TooFewObservations {
                what: "ANOVA".into(),
                needed: 2,
                found: 0,
            });
        }
        let mean: Vec<f64> = self
            .sums
            .iter()
            .zip(&self.count)
            .map(|(s, &k)| s.total() / k as f64)
            .collect();
        let cells = mean.len();
        Ok(CellDeviations {
            sums: self,
            mean,
            ss: vec![NeumaierSum::new(); cells],
            dev: vec![NeumaierSum::new(); cells],
        })
    }
}

/// The second pass of [`cells`]: every observation's deviation from its cell mean, added in the
/// order of the first pass.
#[derive(Debug, Clone)]
pub struct CellDeviations {
    sums: CellSums,
    mean: Vec<f64>,
    ss: Vec<NeumaierSum>,
    dev: Vec<NeumaierSum>,
}

impl CellDeviations {
    /// The cell of an observation with these codes, as the first pass numbered it.
    pub fn cell_of(&self, codes: &[usize]) -> Option<u32> {
        self.sums.cell_of(codes)
    }

    /// Adds the deviation of an observation of cell `cell` (from [`CellSums::add`]).
    pub fn add(&mut self, cell: u32, y: f64) {
        let c = cell as usize;
        let e = y - self.mean[c];
        self.ss[c].add(e * e);
        self.dev[c].add(e);
    }

    /// The cells: within-cell sums of squares (corrected by the summed deviations), the grand
    /// mean and the total sum of squares.
    pub fn finish(self) -> Cells {
        let CellDeviations {
            sums,
            mean,
            ss,
            dev,
        } = self;
        let n = sums.n;
        let count = sums.count;
        let within: Vec<f64> = ss
            .iter()
            .zip(&dev)
            .zip(&count)
            .map(|((s, d), &k)| s.total() - d.total() * d.total() / k as f64)
            .collect();
        let mut g = NeumaierSum::new();
        for (m, &k) in mean.iter().zip(&count) {
            g.add(m * k as f64);
        }
        let grand_mean = g.total() / n as f64;
        let mut sst = NeumaierSum::new();
        for ((m, &k), w) in mean.iter().zip(&count).zip(&within) {
            let d = m - grand_mean;
            sst.add(*w);
            sst.add(k as f64 * d * d);
        }
        Cells {
            levels: sums.levels,
            count,
            mean,
            within,
            grand_mean,
            sst: sst.total(),
            n,
        }
    }
}

/// A model term: a main effect (one factor) or an interaction (several).
#[derive(Debug, Clone)]
struct Term {
    name: String,
    factors: Vec<usize>,
}

impl Term {
    /// True when this term's factors strictly include `other`'s (A:B contains A).
    fn contains(&self, other: &Term) -> bool {
        self.factors.len() > other.factors.len()
            && other.factors.iter().all(|f| self.factors.contains(f))
    }

    fn df(&self, factors: &[FactorColumn]) -> usize {
        self.factors
            .iter()
            .map(|&f| factors[f].n_levels() - 1)
            .product()
    }
}

/// The model fitted with one set of terms.
struct Fitted {
    term_ss: Vec<f64>,
    sse: f64,
    dfe: usize,
    model_ss: f64,
    contrasts: Vec<(String, f64)>,
    solved: Solved,
}

pub use super::lsmeans::effect_code;

/// Columns (weighted by sqrt(count)) and names for one term.
fn term_columns(
    term: &Term,
    factors: &[FactorColumn],
    cells: &Cells,
    w: &[Dd],
) -> (Vec<Vec<Dd>>, Vec<String>) {
    let dims: Vec<usize> = term
        .factors
        .iter()
        .map(|&f| factors[f].n_levels() - 1)
        .collect();
    let total: usize = dims.iter().product();
    let mut cols = Vec::with_capacity(total);
    let mut names = Vec::with_capacity(total);
    for idx in 0..total {
        let mut js = Vec::with_capacity(dims.len());
        let mut rest = idx;
        for &d in &dims {
            js.push(rest % d);
            rest /= d;
        }
        let col: Vec<Dd> = (0..cells.count.len())
            .map(|c| {
                let mut v = 1.0;
                for (&f, &j) in term.factors.iter().zip(&js) {
                    v *= effect_code(cells.levels[c][f], j, factors[f].n_levels());
                }
                w[c] * Dd::from_f64(v)
            })
            .collect();
        let label: Vec<&str> = term
            .factors
            .iter()
            .zip(&js)
            .map(|(&f, &j)| factors[f].levels[j].as_str())
            .collect();
        names.push(format!("{}[{}]", term.name, label.join(",")));
        cols.push(col);
    }
    (cols, names)
}

/// One least-squares fit of intercept + terms in a given order.
struct OrderedFit {
    /// Squared effects per term, in the order fitted.
    per_term: Vec<Vec<f64>>,
    /// SSE of the weighted cell-mean fit (lack of fit of the cell means).
    sse_cells: f64,
    /// The labelled single-df contrasts.
    contrasts: Vec<(String, f64)>,
    /// The solve.
    ls: LeastSquares,
}

/// Fits intercept + the terms in `order`; returns the squared effects per term in that order.
fn fit_in_order(
    order: &[usize],
    terms: &[Term],
    factors: &[FactorColumn],
    cells: &Cells,
) -> Result<OrderedFit, StatsError> {
    let w: Vec<Dd> = cells
        .count
        .iter()
        .map(|&k| Dd::from_f64(k as f64).sqrt())
        .collect();
    let mut cols = vec![w.clone()];
    let mut names = vec!["(Intercept)".to_string()];
    let mut spans = Vec::new();
    let mut owner = vec![None];
    for &t in order {
        let (c, nm) = term_columns(&terms[t], factors, cells, &w);
        spans.push((cols.len(), cols.len() + c.len()));
        owner.extend(std::iter::repeat_n(Some(t), c.len()));
        cols.extend(c);
        names.extend(nm);
    }
    let y: Vec<Dd> = cells
        .mean
        .iter()
        .zip(&w)
        .map(|(&m, &wc)| wc * Dd::from_f64(m - cells.grand_mean))
        .collect();
    let ls = qr::solve(&cols, &y, &names).map_err(|e| match e {
        StatsError::RankDeficient { term, .. } => {
            let k = names.iter().position(|n| *n == term).unwrap_or(0);
            let t = owner[k].unwrap_or(0);
            not_estimable(&terms[t], terms, order, factors, cells)
        }
        StatsError::TooFewObservations { needed, .. } => StatsError::TooFewCells {
            parameters: needed,
            cells: cells.count.len(),
            observations: cells.n,
            empty: super::balance::empty_cells_text(
                &all_model_factors(order, terms),
                factors,
                cells,
            ),
        },
        other => other,
    })?;
    let per_term = spans
        .iter()
        .map(|&(a, b)| ls.effects[a..b].iter().map(|e| e.sqr().to_f64()).collect())
        .collect();
    let mut contrasts = Vec::new();
    for &(a, b) in &spans {
        for (name, e) in names[a..b].iter().zip(&ls.effects[a..b]) {
            contrasts.push((name.clone(), e.to_f64()));
        }
    }
    Ok(OrderedFit {
        per_term,
        sse_cells: ls.sse.to_f64(),
        contrasts,
        ls,
    })
}

/// The factors of the terms in `order`, ascending.
fn all_model_factors(order: &[usize], terms: &[Term]) -> Vec<usize> {
    let mut fs: Vec<usize> = order
        .iter()
        .flat_map(|&t| terms[t].factors.iter().copied())
        .collect();
    fs.sort_unstable();
    fs.dedup();
    fs
}

/// The error for a term the data cannot separate from the terms before it, naming the empty
/// level combinations of an interaction.
fn not_estimable(
    term: &Term,
    terms: &[Term],
    order: &[usize],
    factors: &[FactorColumn],
    cells: &Cells,
) -> StatsError {
    let empty = if term.factors.len() > 1 {
        super::balance::empty_cells_text(&term.factors, factors, cells)
    } else {
        String::new()
    };
    let before: Vec<&str> = order
        .iter()
        .take_while(|&&t| terms[t].name != term.name)
        .map(|&t| terms[t].name.as_str())
        .collect();
    StatsError::NotEstimable {
        term: term.name.clone(),
        why: if empty.is_empty() {
            format!(
                "the data do not separate it from the terms before it ({}); missing runs or confounded columns ({} populated cells)",
                if before.is_empty() { "the mean".to_string() } else { before.join(", ") },
                cells.count.len()
            )
        } else {
            format!(
                "its level combinations are not all observed{empty}; drop the interaction or pool it"
            )
        },
    }
}

/// Sum of within-cell sums of squares.
fn within_ss(cells: &Cells) -> f64 {
    let mut s = NeumaierSum::new();
    for &w in &cells.within {
        s.add(w);
    }
    s.total()
}

/// The closed form of a model with one main effect: level means, their weighted SS about the
/// grand mean, and the error SS as the total minus that (no design matrix).
fn fit_one_way(f: usize, factors: &[FactorColumn], cells: &Cells) -> Fitted {
    let l = factors[f].n_levels();
    let mut sums = vec![NeumaierSum::new(); l];
    let mut counts = vec![0usize; l];
    for ((lv, &k), &m) in cells.levels.iter().zip(&cells.count).zip(&cells.mean) {
        sums[lv[f]].add(k as f64 * (m - cells.grand_mean));
        counts[lv[f]] += k;
    }
    let means: Vec<f64> = sums
        .iter()
        .zip(&counts)
        .map(|(s, &k)| s.total() / k as f64)
        .collect();
    let mut ss = NeumaierSum::new();
    for (&m, &k) in means.iter().zip(&counts) {
        ss.add(k as f64 * m * m);
    }
    // Error: within the level groups = within cells + the cells' spread about their level mean.
    let mut sse = NeumaierSum::new();
    sse.add(within_ss(cells));
    for ((lv, &k), &m) in cells.levels.iter().zip(&cells.count).zip(&cells.mean) {
        let d = m - cells.grand_mean - means[lv[f]];
        sse.add(k as f64 * d * d);
    }
    Fitted {
        term_ss: vec![ss.total()],
        sse: sse.total(),
        dfe: cells.n - l,
        model_ss: ss.total(),
        contrasts: Vec::new(),
        solved: Solved::OneWay {
            factor: f,
            means,
            counts,
        },
    }
}

fn fit_terms(
    active: &[usize],
    terms: &[Term],
    factors: &[FactorColumn],
    cells: &Cells,
    ss_type: SsType,
) -> Result<Fitted, StatsError> {
    if let [t] = active {
        // One main effect with error df: closed form (memory in rows plus levels).
        if terms[*t].factors.len() == 1 && cells.n > factors[terms[*t].factors[0]].n_levels() {
            return Ok(fit_one_way(terms[*t].factors[0], factors, cells));
        }
    }
    let fit = fit_in_order(active, terms, factors, cells)?;
    let within = within_ss(cells);
    let seq_ss: Vec<f64> = fit.per_term.iter().map(|v| v.iter().sum()).collect();
    let mut model = NeumaierSum::new();
    for v in &fit.per_term {
        for &x in v {
            model.add(x);
        }
    }
    let term_ss = match ss_type {
        SsType::Sequential => seq_ss,
        SsType::Partial | SsType::Hierarchical => {
            let mut out = Vec::with_capacity(active.len());
            for (i, &t) in active.iter().enumerate() {
                // Type III adjusts for every other term; type II only for the terms that do
                // not contain this one (its higher-order relatives are left out).
                let mut order: Vec<usize> = active
                    .iter()
                    .copied()
                    .filter(|&u| u != t)
                    .filter(|&u| ss_type == SsType::Partial || !terms[u].contains(&terms[t]))
                    .collect();
                if order.len() + 1 == active.len() && i + 1 == active.len() {
                    out.push(seq_ss[i]);
                    continue;
                }
                order.push(t);
                let refit = fit_in_order(&order, terms, factors, cells)?;
                out.push(refit.per_term.last().map(|v| v.iter().sum()).unwrap_or(0.0));
            }
            out
        }
    };
    let p = 1 + active.iter().map(|&t| terms[t].df(factors)).sum::<usize>();
    Ok(Fitted {
        term_ss,
        sse: within + fit.sse_cells,
        dfe: cells.n - p,
        model_ss: model.total(),
        contrasts: fit.contrasts,
        solved: Solved::Qr(fit.ls),
    })
}

fn build_terms(
    factors: &[FactorColumn],
    interactions: &[Vec<String>],
) -> Result<Vec<Term>, StatsError> {
    let index = |name: &str| -> Result<usize, StatsError> {
        factors
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| StatsError::UnknownName {
                kind: "factor",
                name: name.to_string(),
                known: factors
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    };
    let mut terms: Vec<Term> = Vec::new();
    for (i, f) in factors.iter().enumerate() {
        if f.n_levels() < 2 {
            return Err(StatsError::invalid(format!(
                "factor '{}' has only one level ({}): it cannot explain any variation",
                f.name,
                f.levels.first().map(String::as_str).unwrap_or("none")
            )));
        }
        terms.push(Term {
            name: f.name.clone(),
            factors: vec![i],
        });
    }
    for inter in interactions {
        if inter.len() < 2 {
            return Err(StatsError::invalid(format!(
                "interaction '{}' needs at least two factors",
                inter.join(":")
            )));
        }
        let idx: Vec<usize> = inter.iter().map(|n| index(n)).collect::<Result<_, _>>()?;
        let name = inter.join(":");
        for (k, &f) in idx.iter().enumerate() {
            if idx[..k].contains(&f) {
                return Err(StatsError::invalid(format!(
                    "interaction '{name}' names factor '{}' twice: an interaction is between different factors",
                    factors[f].name
                )));
            }
        }
        if let Some(t) = terms
            .iter()
            .find(|t| t.factors.len() == idx.len() && t.factors.iter().all(|f| idx.contains(f)))
        {
            return Err(StatsError::invalid(format!(
                "interaction '{name}' is the same term as '{}': name each interaction once",
                t.name
            )));
        }
        terms.push(Term { name, factors: idx });
    }
    Ok(terms)
}

/// Runs the ANOVA of `y` on the factors' main effects plus the requested interactions.
pub fn analyse(
    factors: &[FactorColumn],
    y: &[f64],
    options: &AnovaOptions,
) -> Result<AnovaTable, StatsError> {
    let terms = build_terms(factors, &options.interactions)?;
    let cells = cells(factors, y)?;
    analyse_terms(factors, &terms, &cells, options)
}

/// Runs the ANOVA of data already reduced to cells ([`cells`], or a reader's
/// [`CellSums`]): the result of [`analyse`] on the observations, bit for bit. Only the factors'
/// names and levels are read (not their codes).
pub fn analyse_cells(
    factors: &[FactorColumn],
    cells: &Cells,
    options: &AnovaOptions,
) -> Result<AnovaTable, StatsError> {
    let terms = build_terms(factors, &options.interactions)?;
    analyse_terms(factors, &terms, cells, options)
}

/// [`analyse`] after the terms are built and the cells formed.
fn analyse_terms(
    factors: &[FactorColumn],
    terms: &[Term],
    cells: &Cells,
    options: &AnovaOptions,
) -> Result<AnovaTable, StatsError> {
    if cells.sst == 0.0 {
        return Err(StatsError::Constant(
            "the response is constant (every observation has the same value): there is no variation to analyse".into(),
        ));
    }
    let mut active: Vec<usize> = (0..terms.len()).collect();
    let mut pooling = pool_named(terms, factors, cells, &mut active, options)?;
    let mut fitted = fit_terms(&active, terms, factors, cells, options.ss_type)?;
    if options.pool_auto {
        fitted = pool_automatic(
            terms,
            factors,
            cells,
            &mut active,
            &mut pooling,
            fitted,
            options,
        )?;
    }
    Ok(assemble(
        terms,
        factors,
        cells,
        &active,
        fitted,
        pooling,
        options.ss_type,
    ))
}

/// Pools the terms named in the options (their SS as in the full model) and removes them from
/// `active`.
fn pool_named(
    terms: &[Term],
    factors: &[FactorColumn],
    cells: &Cells,
    active: &mut Vec<usize>,
    options: &AnovaOptions,
) -> Result<Vec<PooledTerm>, StatsError> {
    let known = || {
        terms
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut named = Vec::new();
    for name in &options.pool {
        let t =
            terms
                .iter()
                .position(|t| &t.name == name)
                .ok_or_else(|| StatsError::UnknownName {
                    kind: "term to pool",
                    name: name.clone(),
                    known: known(),
                })?;
        named.push(t);
    }
    let mut pooling = Vec::new();
    if named.is_empty() {
        return Ok(pooling);
    }
    let before = fit_terms(active, terms, factors, cells, options.ss_type)?;
    for &t in &named {
        if let Some(pos) = active.iter().position(|&a| a == t) {
            let df = terms[t].df(factors);
            pooling.push(PooledTerm {
                source: terms[t].name.clone(),
                df,
                ss: before.term_ss[pos],
                ms: before.term_ss[pos] / df as f64,
                reason: "pooled by name".into(),
            });
        }
    }
    active.retain(|t| !named.contains(t));
    Ok(pooling)
}

/// The automatic pooling rule (module docs), one term at a time; returns the final fit.
fn pool_automatic(
    terms: &[Term],
    factors: &[FactorColumn],
    cells: &Cells,
    active: &mut Vec<usize>,
    pooling: &mut Vec<PooledTerm>,
    mut fitted: Fitted,
    options: &AnovaOptions,
) -> Result<Fitted, StatsError> {
    let total_df: usize = terms.iter().map(|t| t.df(factors)).sum();
    loop {
        let pooled_df: usize = pooling.iter().map(|p| p.df).sum();
        let mse = if fitted.dfe > 0 {
            Some(fitted.sse / fitted.dfe as f64)
        } else {
            None
        };
        let candidate = active
            .iter()
            .enumerate()
            .map(|(pos, &t)| (pos, t, fitted.term_ss[pos] / terms[t].df(factors) as f64))
            .min_by(|a, b| a.2.total_cmp(&b.2));
        let Some((pos, t, ms)) = candidate else { break };
        let df = terms[t].df(factors);
        if 2 * (pooled_df + df) > total_df {
            break;
        }
        let reason = match mse {
            Some(e) if ms < e => {
                format!("automatic: mean square {ms:.6} below the error mean square {e:.6}")
            }
            Some(_) => break,
            None => "automatic: no error degrees of freedom, pooled the smallest mean square"
                .to_string(),
        };
        pooling.push(PooledTerm {
            source: terms[t].name.clone(),
            df,
            ss: fitted.term_ss[pos],
            ms,
            reason,
        });
        active.remove(pos);
        fitted = fit_terms(active, terms, factors, cells, options.ss_type)?;
    }
    Ok(fitted)
}

/// One row per active term: SS, MS, F, p, the percent contributions and the effect sizes;
/// returns the rows and the SS the pure contributions leave with the error.
fn term_rows(
    terms: &[Term],
    factors: &[FactorColumn],
    sst: f64,
    active: &[usize],
    fitted: &Fitted,
    mse: Option<f64>,
) -> (Vec<AnovaRow>, f64) {
    let dfe = fitted.dfe;
    let mut rows = Vec::new();
    // Taguchi's pure sum of squares, SS - df MSe, is clamped at 0; what a term cannot give up
    // (its whole SS when SS < df MSe) stays with the error, so that no pure contribution is
    // negative and the column still sums to 100 %.
    let mut moved_to_error = 0.0;
    for (pos, &t) in active.iter().enumerate() {
        let df = terms[t].df(factors);
        let ss = fitted.term_ss[pos];
        if let Some(e) = mse {
            moved_to_error += ss.min(df as f64 * e);
        }
        let ms = ss / df as f64;
        let f = mse.map(|e| ms / e);
        rows.push(AnovaRow {
            source: terms[t].name.clone(),
            df,
            ss,
            ms: Some(ms),
            f,
            p: f.map(|f| f_p_value(f, df as f64, dfe as f64)),
            percent: 100.0 * ss / sst,
            percent_pure: mse.map(|e| 100.0 * (ss - df as f64 * e).max(0.0) / sst),
            partial_eta_sq: (dfe > 0).then(|| ss / (ss + fitted.sse)),
            omega_sq: mse.map(|e| (ss - df as f64 * e) / (sst + e)),
        });
    }
    (rows, moved_to_error)
}

fn assemble(
    terms: &[Term],
    factors: &[FactorColumn],
    cells: &Cells,
    active: &[usize],
    fitted: Fitted,
    pooling: Vec<PooledTerm>,
    ss_type: SsType,
) -> AnovaTable {
    let sst = cells.sst;
    let dfe = fitted.dfe;
    let mse = if dfe > 0 {
        Some(fitted.sse / dfe as f64)
    } else {
        None
    };
    let (mut rows, moved_to_error) = term_rows(terms, factors, sst, active, &fitted, mse);
    rows.push(AnovaRow {
        source: "Error".into(),
        df: dfe,
        ss: fitted.sse,
        ms: mse,
        f: None,
        p: None,
        percent: 100.0 * fitted.sse / sst,
        percent_pure: mse.map(|_| 100.0 * (fitted.sse + moved_to_error) / sst),
        partial_eta_sq: None,
        omega_sq: None,
    });
    rows.push(AnovaRow {
        source: "Total".into(),
        df: cells.n - 1,
        ss: sst,
        ms: None,
        f: None,
        p: None,
        percent: 100.0,
        percent_pure: None,
        partial_eta_sq: None,
        omega_sq: None,
    });
    let mut notes = Vec::new();
    let saturated = dfe == 0;
    let lenth = if saturated {
        notes.push(
            "saturated design: no degrees of freedom for error, so no F test; Lenth's pseudo standard error and half-normal coordinates of the single-df contrasts are given instead (or pool terms)".into(),
        );
        lenth::analyse(&fitted.contrasts).ok()
    } else {
        None
    };
    notes.extend(super::balance::notes(
        factors,
        cells,
        &terms
            .iter()
            .map(|t| (t.name.clone(), t.factors.clone()))
            .collect::<Vec<_>>(),
        active,
        ss_type,
    ));
    let model = CellFit {
        factor_names: factors.iter().map(|f| f.name.clone()).collect(),
        factor_levels: factors.iter().map(|f| f.levels.clone()).collect(),
        terms: active.iter().map(|&t| terms[t].factors.clone()).collect(),
        term_names: active.iter().map(|&t| terms[t].name.clone()).collect(),
        centre: cells.grand_mean,
        mse: mse.unwrap_or(f64::NAN),
        dfe,
        solved: fitted.solved,
    };
    AnovaTable {
        rows,
        r_squared: fitted.model_ss / (fitted.model_ss + fitted.sse),
        residual_sd: mse.map(f64::sqrt),
        pooled: pooling.iter().map(|p| p.source.clone()).collect(),
        pooling,
        ss_type: ss_type.label(),
        n: cells.n,
        cells: cells.count.len(),
        saturated,
        notes,
        lenth,
        contrasts: fitted.contrasts,
        grand_mean: cells.grand_mean,
        model,
    }
}

impl AnovaTable {
    /// The row of a source, if present.
    pub fn row(&self, source: &str) -> Option<&AnovaRow> {
        self.rows.iter().find(|r| r.source == source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 6 of the paper: L9(3^4) with nose, material, velocity in columns 1-3 (the shared
    /// fixture, its results as a vector).
    fn table6() -> (Vec<FactorColumn>, Vec<f64>) {
        let (f, y) = crate::stats::fixtures::table6_l9();
        (f, y.to_vec())
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn table6_matches_exact_rationals() {
        // Exact values from issue 3: SS 518/3, 150, 38/3, error 50/3 on 2 df, F(nose) 10.36.
        let (f, y) = table6();
        let t = analyse(&f, &y, &AnovaOptions::default()).unwrap();
        assert!(close(t.row("nose").unwrap().ss, 518.0 / 3.0));
        assert!(close(t.row("material").unwrap().ss, 150.0));
        assert!(close(t.row("velocity").unwrap().ss, 38.0 / 3.0));
        let e = t.row("Error").unwrap();
        assert_eq!(e.df, 2);
        assert!(close(e.ss, 50.0 / 3.0));
        let nose = t.row("nose").unwrap();
        assert!(close(nose.f.unwrap(), 10.36));
        assert!((nose.p.unwrap() - 0.0880281690140845).abs() < 1e-12);
        assert!(close(
            t.row("Total").unwrap().ss,
            518.0 / 3.0 + 150.0 + 38.0 / 3.0 + 50.0 / 3.0
        ));
    }

    #[test]
    fn pure_contribution_is_clamped_at_zero_with_the_rest_in_error() {
        // Table 6 unpooled: MSe = 25/3; velocity's SS 38/3 < 2 MSe = 50/3, so its pure SS is 0
        // (not -4) and its whole 38/3 stays with the error: error pure SS = 50/3 + 2 MSe (nose)
        // + 2 MSe (material) + 38/3 = 188/3, of SST = 352.
        let (f, y) = table6();
        let t = analyse(&f, &y, &AnovaOptions::default()).unwrap();
        let pure = |s: &str| t.row(s).unwrap().percent_pure.unwrap();
        assert_eq!(pure("velocity"), 0.0);
        assert!(close(pure("nose"), 100.0 * (468.0 / 3.0) / 352.0));
        assert!(close(pure("material"), 100.0 * (400.0 / 3.0) / 352.0));
        assert!(close(pure("Error"), 100.0 * (188.0 / 3.0) / 352.0));
        let total: f64 = ["nose", "material", "velocity", "Error"]
            .iter()
            .map(|s| pure(s))
            .sum();
        assert!(close(total, 100.0), "{total}");
    }

    #[test]
    fn contrasts_are_kept_with_error_df() {
        // Table 6 has 2 error df, so no Lenth analysis, but its 6 term contrasts are kept.
        let (f, y) = table6();
        let t = analyse(&f, &y, &AnovaOptions::default()).unwrap();
        assert!(t.lenth.is_none());
        assert_eq!(t.contrasts.len(), 6);
    }

    #[test]
    fn table6_velocity_pooled() {
        // Issue 3: with velocity pooled, F(nose) = 259/22, p = 0.0210872572405755.
        let (f, y) = table6();
        let opts = AnovaOptions {
            pool: vec!["velocity".into()],
            ..Default::default()
        };
        let t = analyse(&f, &y, &opts).unwrap();
        let nose = t.row("nose").unwrap();
        assert!(close(nose.f.unwrap(), 259.0 / 22.0));
        assert!((nose.p.unwrap() - 0.0210872572405755).abs() < 1e-12);
        assert_eq!(t.pooled, vec!["velocity"]);
        assert_eq!(t.row("Error").unwrap().df, 4);
        assert!(t.row("velocity").is_none());
    }

    #[test]
    fn automatic_pooling_takes_velocity_on_table6() {
        // MS(velocity) = 19/3 < MSe = 25/3, and 2 of 6 term df stay within half.
        let (f, y) = table6();
        let opts = AnovaOptions {
            pool_auto: true,
            ..Default::default()
        };
        let t = analyse(&f, &y, &opts).unwrap();
        assert_eq!(t.pooled, vec!["velocity"]);
        assert!(t.pooling[0].reason.contains("below the error mean square"));
    }

    #[test]
    fn partial_equals_sequential_when_orthogonal() {
        let (f, y) = table6();
        let opts = AnovaOptions {
            ss_type: SsType::Partial,
            ..Default::default()
        };
        let t = analyse(&f, &y, &opts).unwrap();
        assert!(close(t.row("material").unwrap().ss, 150.0));
        assert!(close(t.row("nose").unwrap().ss, 518.0 / 3.0));
    }

    #[test]
    fn saturated_design_gives_lenth_not_f() {
        // All four columns of the L9 assigned (column 4 = error column as a factor): no error df.
        let (mut f, y) = table6();
        f.push(FactorColumn::from_labels(
            "col4",
            ["1", "2", "3", "3", "1", "2", "2", "3", "1"],
        ));
        let t = analyse(&f, &y, &AnovaOptions::default()).unwrap();
        assert!(t.saturated);
        assert!(t.row("nose").unwrap().f.is_none());
        let l = t.lenth.as_ref().unwrap();
        assert_eq!(l.points.len(), 8);
        // The eight squared contrasts add up to the model SS = SST.
        let s: f64 = l.points.iter().map(|p| p.contrast * p.contrast).sum();
        assert!(close(s, t.row("Total").unwrap().ss));
    }

    #[test]
    fn missing_run_still_analyses_with_partial_ss() {
        // Drop run 9 of Table 6: 8 runs, 7 parameters, 1 error df; partial SS differ from
        // sequential but both are finite and the error SS matches for both orders.
        let (f, y) = table6();
        let rows: Vec<usize> = (0..8).collect();
        let f8: Vec<FactorColumn> = f.iter().map(|c| c.subset(&rows)).collect();
        let seq = analyse(&f8, &y[..8], &AnovaOptions::default()).unwrap();
        let part = analyse(
            &f8,
            &y[..8],
            &AnovaOptions {
                ss_type: SsType::Partial,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(seq.row("Error").unwrap().df, 1);
        assert!(close(
            seq.row("Error").unwrap().ss,
            part.row("Error").unwrap().ss
        ));
        assert!(close(
            seq.row("velocity").unwrap().ss,
            part.row("velocity").unwrap().ss
        ));
    }

    #[test]
    fn constant_response_is_refused() {
        let (f, _) = table6();
        let e = analyse(&f, &[7.0; 9], &AnovaOptions::default()).unwrap_err();
        assert!(matches!(e, StatsError::Constant(_)), "{e}");
    }

    #[test]
    fn type_ii_adjusts_a_main_effect_for_the_other_but_not_for_their_interaction() {
        // Balanced 2 x 2 with replicates: every type gives the classical SS. Cells (a1b1, a1b2,
        // a2b1, a2b2) = (1, 3), (2, 4), (5, 7), (10, 12): cell means 2, 3, 6, 11, grand 5.5;
        // SS(a): level means 2.5 and 8.5, 4 obs each: 4 (3^2 + 3^2) = 72; SS(b): level means 4
        // and 7: 4 (1.5^2 + 1.5^2) = 18; SS(a:b) = 2 sum (cell - row - col + grand)^2
        // = 2 * 4 * 1^2 = 8.
        let a = FactorColumn::from_labels("a", ["1", "1", "1", "1", "2", "2", "2", "2"]);
        let b = FactorColumn::from_labels("b", ["1", "1", "2", "2", "1", "1", "2", "2"]);
        let y = [1.0, 3.0, 2.0, 4.0, 5.0, 7.0, 10.0, 12.0];
        for ss_type in [SsType::Sequential, SsType::Hierarchical, SsType::Partial] {
            let opts = AnovaOptions {
                interactions: vec![vec!["a".into(), "b".into()]],
                ss_type,
                ..Default::default()
            };
            let t = analyse(&[a.clone(), b.clone()], &y, &opts).unwrap();
            assert!(close(t.row("a").unwrap().ss, 72.0), "{ss_type:?}");
            assert!(close(t.row("b").unwrap().ss, 18.0), "{ss_type:?}");
            assert!(close(t.row("a:b").unwrap().ss, 8.0), "{ss_type:?}");
        }
    }

    #[test]
    fn interaction_with_missing_cell_is_rank_deficient() {
        let (f, y) = table6();
        let opts = AnovaOptions {
            interactions: vec![vec!["nose".into(), "material".into()]],
            ..Default::default()
        };
        // 9 runs cannot carry 1 + 2 + 2 + 2 + 4 = 11 parameters: the message counts cells.
        let e = analyse(&f, &y, &opts).unwrap_err();
        assert!(
            matches!(
                e,
                StatsError::TooFewCells {
                    parameters: 11,
                    cells: 9,
                    ..
                }
            ),
            "{e}"
        );
    }
}
