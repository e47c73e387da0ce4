//! Automatic choice of an array and assignment of factors to its columns.
//!
//! Given factors (name and level values) and the two-factor interactions to estimate, [`plan`]
//! tries the candidate arrays from the smallest run size up (the catalogue, the full factorial of
//! the requested levels, L18(6^1 3^6), OA(12, 3^1 2^4), the 2-/4-level replacement arrays, Bose
//! arrays for q = 7, 8, 9, 11, 13, the 128-run 2-level array, the minimum-aberration two-level
//! fractions and D-optimal designs for the request; see [`super::candidates`]) and picks the one
//! with the fewest runs that is balanced for every factor (no dummy levels, each level equally
//! often) with the requested effects clear of each other; only when no candidate is does it take
//! the smallest with clear effects, else the smallest estimable one. [`plan_with`] also
//! lists the runners-up with their runs and D-efficiency, and takes an override
//! ([`ArrayChoice`]: a named array, the full factorial, or automatic). Columns are assigned by a
//! depth-first search so that, with orthonormal contrasts, every requested interaction's contrast block is
//! orthogonal to every main effect and to every other requested interaction, and has full rank.
//! This is the general contrast test; on regular arrays it picks the same columns as the
//! interaction tables. Columns whose contrasts overlap a requested interaction are reported as
//! carrying it; the other unused columns are error columns.
//!
//! Dummy levels: a factor with fewer levels than the column it gets (when no column with its
//! exact level count fits) uses dummy levels: column level `l` (0-based) means factor level
//! `l mod s`. Its contrasts are then centred over the runs, which keeps every main effect
//! orthogonal to the others (proportional frequencies); the factor's levels are not equally
//! replicated. Columns with the exact level count are always tried first. Not done: a 4-level
//! factor on three 2-level columns.

use super::array::OrthogonalArray;
use super::properties::helmert;
use super::{candidates as cand, catalogue, DesignError};
use nalgebra::DMatrix;
use serde::Serialize;

/// A factor: a name (with units, for example `velocity_m_s`) and its level values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Factor {
    /// Name.
    pub name: String,
    /// Level values as written by the user.
    pub levels: Vec<String>,
}

impl Factor {
    /// A factor from a name and level values.
    pub fn new(name: &str, levels: &[&str]) -> Self {
        Self {
            name: name.to_string(),
            levels: levels.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// Parses `name=a,b,c`.
    pub fn parse(spec: &str) -> Result<Self, DesignError> {
        let (name, vals) = spec.split_once('=').ok_or_else(|| {
            DesignError::Spec(format!("factor '{spec}': expected NAME=level1,level2,..."))
        })?;
        let levels: Vec<String> = vals.split(',').map(|s| s.trim().to_string()).collect();
        let name = name.trim();
        if name.is_empty() || levels.len() < 2 || levels.iter().any(|l| l.is_empty()) {
            return Err(DesignError::Spec(format!(
                "factor '{spec}': expected a name and at least two non-empty levels"
            )));
        }
        let mut sorted = levels.clone();
        sorted.sort();
        sorted.dedup();
        if sorted.len() != levels.len() {
            return Err(DesignError::Spec(format!(
                "factor '{name}': repeated level value"
            )));
        }
        Ok(Self {
            name: name.to_string(),
            levels,
        })
    }
    /// Number of levels.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }
}

/// The chosen array and the role of each column.
#[derive(Debug, Clone)]
pub struct Assignment {
    /// The array used.
    pub array: OrthogonalArray,
    /// The factors, in the order given.
    pub factors: Vec<Factor>,
    /// 0-based column of each factor.
    pub columns: Vec<usize>,
    /// Requested interactions (factor indices) and the 0-based columns that carry each.
    pub interactions: Vec<(usize, usize, Vec<usize>)>,
    /// 0-based columns left for error (orthogonal to every main effect and requested interaction).
    pub error_columns: Vec<usize>,
}

impl Assignment {
    /// The 0-based factor level of factor `f` in array run `row` (dummy levels wrap, see header).
    pub fn factor_level(&self, row: usize, f: usize) -> usize {
        self.array.level(row, self.columns[f]) as usize % self.factors[f].level_count()
    }
    /// Whether factor `f` uses dummy levels.
    pub fn uses_dummy_levels(&self, f: usize) -> bool {
        self.array.levels()[self.columns[f]] as usize != self.factors[f].level_count()
    }
    /// Whether every factor holds each of its levels equally often (no dummy levels, and equal
    /// level counts: an optimal design need not have them).
    pub fn balanced(&self) -> bool {
        (0..self.factors.len()).all(|f| {
            let mut n = vec![0usize; self.factors[f].level_count()];
            for r in 0..self.array.runs() {
                n[self.factor_level(r, f)] += 1;
            }
            !self.uses_dummy_levels(f) && n.iter().all(|&c| c == n[0])
        })
    }
    /// Whether the requested effects are clear of each other: the centred contrasts of every
    /// main effect and requested interaction are orthogonal to those of every other one (true
    /// for an array the column search accepted; an optimal design is usually correlated).
    pub fn effects_clear(&self) -> bool {
        let main: Vec<DMatrix<f64>> = (0..self.factors.len())
            .map(|f| factor_contrasts(&self.array, self.columns[f], self.factors[f].level_count()))
            .collect();
        let mut blocks: Vec<DMatrix<f64>> = self
            .interactions
            .iter()
            .map(|(x, y, _)| centre(product(&main[*x], &main[*y])))
            .collect();
        blocks.extend(main);
        (0..blocks.len())
            .all(|i| ((i + 1)..blocks.len()).all(|j| orthogonal(&blocks[i], &blocks[j])))
    }
    /// The model matrix of the request: intercept, orthonormal (Helmert) contrasts of every
    /// factor's levels, and the products of those for each requested interaction.
    pub fn model_matrix(&self) -> DMatrix<f64> {
        let n = self.array.runs();
        let mut blocks: Vec<DMatrix<f64>> = vec![DMatrix::from_element(n, 1, 1.0)];
        let main: Vec<DMatrix<f64>> = (0..self.factors.len())
            .map(|f| {
                let s = self.factors[f].level_count();
                let h = helmert(s);
                DMatrix::from_fn(n, s - 1, |r, j| h[self.factor_level(r, f)][j])
            })
            .collect();
        for (x, y, _) in &self.interactions {
            blocks.push(product(&main[*x], &main[*y]));
        }
        blocks.splice(1..1, main);
        let p: usize = blocks.iter().map(|b| b.ncols()).sum();
        let mut x = DMatrix::zeros(n, p);
        let mut at = 0;
        for b in &blocks {
            x.view_mut((0, at), (n, b.ncols())).copy_from(b);
            at += b.ncols();
        }
        x
    }
    /// D-efficiency of the requested model, `det(X'X / N)^(1/p)` with the contrasts of
    /// [`Assignment::model_matrix`] (1 for a balanced orthogonal assignment), through the QR
    /// factor (no normal equations); 0 when the model is not estimable.
    pub fn d_efficiency(&self) -> f64 {
        super::properties::d_efficiency_of(&self.model_matrix())
    }
}

/// Which array [`plan_with`] uses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ArrayChoice {
    /// The fewest runs that is balanced for every factor.
    Auto,
    /// The full factorial of the factors' levels.
    Full,
    /// A named array: a catalogue name (forgiving, as `oa show`) or a candidate's full name.
    Named(String),
}

impl ArrayChoice {
    /// Parses `auto`, `full` or an array name.
    pub fn parse(s: &str) -> Self {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" | "" => Self::Auto,
            "full" | "full-factorial" | "full factorial" => Self::Full,
            _ => Self::Named(s.trim().to_string()),
        }
    }
}

/// A design that fits the request, as listed among the candidates.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Candidate {
    /// Name of the array.
    pub name: String,
    /// Runs of one replicate.
    pub runs: usize,
    /// Every factor holds each of its levels equally often.
    pub balanced: bool,
    /// D-efficiency of the requested model (see [`Assignment::d_efficiency`]): relative to an
    /// orthogonal design balanced for every factor with the same runs (which has 1).
    pub d_efficiency: f64,
    /// What the design is.
    pub kind: DesignKind,
    /// The requested effects are clear of each other (see [`Assignment::effects_clear`]).
    pub effects_clear: bool,
}

/// Where a candidate of [`plan_with`] comes from.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DesignKind {
    /// A catalogue or constructed orthogonal array.
    OrthogonalArray,
    /// The full factorial of the requested levels.
    FullFactorial,
    /// A minimum-aberration two-level fraction 2^(k-p).
    Fraction,
    /// A D-optimal exact design for the requested model.
    DOptimal,
}

/// How [`Candidate::d_efficiency`] is defined, as printed beside it.
pub const D_EFFICIENCY_BASIS: &str = "det(X'X/N)^(1/p) of the requested model with orthonormal contrasts, relative to an orthogonal design balanced for every factor with the same runs (1)";

/// The result of [`plan_with`]: the assignment, why it was chosen, and the designs that fit.
#[derive(Debug, Clone)]
pub struct Choice {
    /// The chosen array and its columns.
    pub assignment: Assignment,
    /// One sentence: why this array.
    pub reason: String,
    /// The designs that fit, fewest runs first (the chosen one among them).
    pub candidates: Vec<Candidate>,
    /// The designs with fewer runs than the chosen one that the automatic rule passed over
    /// (unbalanced, or effects not clear of each other), fewest runs first.
    pub excluded_cheaper: Vec<Candidate>,
}

/// The fixed arrays [`plan`] considers, smallest first (the full factorial of the request is
/// added by [`plan_with`]).
pub fn candidates() -> Vec<OrthogonalArray> {
    cand::fixed()
}

/// Orthonormal contrasts of each column (N x (s - 1)).
fn contrasts(a: &OrthogonalArray, c: usize) -> DMatrix<f64> {
    let s = a.levels()[c] as usize;
    let h = helmert(s);
    DMatrix::from_fn(a.runs(), s - 1, |r, j| h[a.level(r, c) as usize][j])
}

/// Orthonormal contrasts of a factor with `s` levels on column `c` (dummy levels wrap), centred.
fn factor_contrasts(a: &OrthogonalArray, c: usize, s: usize) -> DMatrix<f64> {
    let h = helmert(s);
    centre(DMatrix::from_fn(a.runs(), s - 1, |r, j| {
        h[a.level(r, c) as usize % s][j]
    }))
}

/// Subtracts each column's mean.
fn centre(mut x: DMatrix<f64>) -> DMatrix<f64> {
    for mut col in x.column_iter_mut() {
        let m = col.mean();
        col.add_scalar_mut(-m);
    }
    x
}

fn product(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(x.nrows(), x.ncols() * y.ncols(), |r, k| {
        x[(r, k / y.ncols())] * y[(r, k % y.ncols())]
    })
}

fn orthogonal(x: &DMatrix<f64>, y: &DMatrix<f64>) -> bool {
    let tol = 1e-8 * x.nrows() as f64;
    (x.transpose() * y).iter().all(|v| v.abs() < tol)
}

fn full_rank(x: &DMatrix<f64>) -> bool {
    if x.ncols() > x.nrows() {
        return false;
    }
    let r = x.clone().qr().r();
    (0..x.ncols()).all(|i| r[(i, i)].abs() > 1e-8 * (x.nrows() as f64).sqrt())
}

struct Search<'a> {
    a: &'a OrthogonalArray,
    factors: &'a [Factor],
    inter: &'a [(usize, usize)],
    order: Vec<usize>,
    cols: Vec<Option<usize>>,
    fcon: Vec<Option<DMatrix<f64>>>,
    budget: usize,
}

impl Search<'_> {
    fn eligible(&self, f: usize) -> Vec<usize> {
        let s = self.factors[f].level_count();
        let lv = self.a.levels();
        let mut exact: Vec<usize> = (0..lv.len()).filter(|&c| lv[c] as usize == s).collect();
        let mut bigger: Vec<usize> = (0..lv.len()).filter(|&c| lv[c] as usize > s).collect();
        bigger.sort_by_key(|&c| lv[c]);
        exact.extend(bigger);
        exact
    }

    fn block(&self, i: usize) -> Option<DMatrix<f64>> {
        let (x, y) = self.inter[i];
        Some(centre(product(
            self.fcon[x].as_ref()?,
            self.fcon[y].as_ref()?,
        )))
    }

    /// Checks every constraint that involves factor `f` and only assigned factors.
    fn consistent(&self, f: usize) -> bool {
        let blocks: Vec<Option<DMatrix<f64>>> =
            (0..self.inter.len()).map(|i| self.block(i)).collect();
        for (i, &(x, y)) in self.inter.iter().enumerate() {
            let Some(b) = &blocks[i] else { continue };
            let touches = x == f || y == f;
            if touches && !full_rank(b) {
                return false;
            }
            for (g, c) in self.fcon.iter().enumerate() {
                if let Some(c) = c {
                    if (touches || g == f) && !orthogonal(b, c) {
                        return false;
                    }
                }
            }
            for (j, &(u, v)) in self.inter.iter().enumerate().skip(i + 1) {
                let Some(b2) = &blocks[j] else { continue };
                if (touches || u == f || v == f) && !orthogonal(b, b2) {
                    return false;
                }
            }
        }
        true
    }

    fn go(&mut self, depth: usize) -> bool {
        if depth == self.order.len() {
            return true;
        }
        let f = self.order[depth];
        for c in self.eligible(f) {
            if self.cols.contains(&Some(c)) {
                continue;
            }
            if self.budget == 0 {
                return false;
            }
            self.budget -= 1;
            self.cols[f] = Some(c);
            self.fcon[f] = Some(factor_contrasts(self.a, c, self.factors[f].level_count()));
            if self.consistent(f) && self.go(depth + 1) {
                return true;
            }
            self.cols[f] = None;
            self.fcon[f] = None;
        }
        false
    }
}

fn try_array(
    a: &OrthogonalArray,
    factors: &[Factor],
    inter: &[(usize, usize)],
) -> Option<Assignment> {
    let dof = request_dof(factors, inter);
    if dof + 1 > a.runs() || factors.len() > a.columns() {
        return None;
    }
    let degree = |f: usize| inter.iter().filter(|&&(x, y)| x == f || y == f).count();
    let mut order: Vec<usize> = (0..factors.len()).collect();
    order.sort_by_key(|&f| std::cmp::Reverse(degree(f)));
    let mut s = Search {
        a,
        factors,
        inter,
        order,
        cols: vec![None; factors.len()],
        fcon: vec![None; factors.len()],
        budget: 20_000,
    };
    let con: Vec<DMatrix<f64>> = (0..a.columns()).map(|c| contrasts(a, c)).collect();
    if !s.go(0) {
        return None;
    }
    let columns: Vec<usize> = s
        .cols
        .iter()
        .map(|c| c.expect("search assigned every factor"))
        .collect();
    let blocks: Vec<DMatrix<f64>> = (0..inter.len()).filter_map(|i| s.block(i)).collect();
    let free: Vec<usize> = (0..a.columns()).filter(|c| !columns.contains(c)).collect();
    let interactions = inter
        .iter()
        .zip(&blocks)
        .map(|(&(x, y), b)| {
            (
                x,
                y,
                free.iter()
                    .copied()
                    .filter(|&c| !orthogonal(b, &con[c]))
                    .collect(),
            )
        })
        .collect();
    let error_columns = free
        .iter()
        .copied()
        .filter(|&c| blocks.iter().all(|b| orthogonal(b, &con[c])))
        .collect();
    Some(Assignment {
        array: a.clone(),
        factors: factors.to_vec(),
        columns,
        interactions,
        error_columns,
    })
}

/// Resolves `a:b` interaction names to factor indices.
pub fn resolve_interactions(
    factors: &[Factor],
    pairs: &[(String, String)],
) -> Result<Vec<(usize, usize)>, DesignError> {
    let idx = |n: &str| {
        factors.iter().position(|f| f.name == n).ok_or_else(|| {
            let names: Vec<&str> = factors.iter().map(|f| f.name.as_str()).collect();
            DesignError::Spec(format!(
                "interaction names unknown factor '{n}'; factors are {}",
                names.join(", ")
            ))
        })
    };
    let mut out = Vec::new();
    for (a, b) in pairs {
        let (x, y) = (idx(a)?, idx(b)?);
        if x == y {
            return Err(DesignError::Spec(format!(
                "interaction {a}:{b} pairs a factor with itself"
            )));
        }
        let key = (x.min(y), x.max(y));
        if !out.contains(&key) {
            out.push(key);
        }
    }
    Ok(out)
}

/// Picks the array with the fewest runs that is balanced for every factor and fits the factors
/// and the requested interactions, and assigns the columns (see the module header); a clear
/// [`DesignError::NoFit`] when nothing in reach fits.
pub fn plan(
    factors: &[Factor],
    interactions: &[(String, String)],
) -> Result<Assignment, DesignError> {
    plan_with(factors, interactions, &ArrayChoice::Auto).map(|c| c.assignment)
}

/// How many fitting designs [`plan_with`] lists besides the chosen one.
const RUNNERS_UP: usize = 5;

fn summary((kind, a): &(DesignKind, Assignment)) -> Candidate {
    Candidate {
        name: a.array.name().to_string(),
        runs: a.array.runs(),
        balanced: a.balanced(),
        d_efficiency: a.d_efficiency(),
        kind: *kind,
        effects_clear: a.effects_clear(),
    }
}

/// Degrees of freedom of the request (main effects and interactions, without the intercept).
fn request_dof(factors: &[Factor], inter: &[(usize, usize)]) -> usize {
    factors.iter().map(|f| f.level_count() - 1).sum::<usize>()
        + inter
            .iter()
            .map(|&(x, y)| (factors[x].level_count() - 1) * (factors[y].level_count() - 1))
            .sum::<usize>()
}

/// Factor `f` on column `f` of a design built for the request (an optimal design): no
/// carrying or error columns; `None` when the model is not estimable on it.
fn direct(a: &OrthogonalArray, factors: &[Factor], inter: &[(usize, usize)]) -> Option<Assignment> {
    let fit = Assignment {
        array: a.clone(),
        factors: factors.to_vec(),
        columns: (0..factors.len()).collect(),
        interactions: inter.iter().map(|&(x, y)| (x, y, Vec::new())).collect(),
        error_columns: Vec::new(),
    };
    (fit.d_efficiency() > 1e-9).then_some(fit)
}

/// The arrays for the request, fewest runs first: the fixed ones, the full factorial after
/// the arrays of its run count, and (every factor at two levels) the fractions after those.
fn array_candidates(
    counts: Option<&[u8]>,
    full: Option<&OrthogonalArray>,
    dof: usize,
) -> Vec<(DesignKind, OrthogonalArray)> {
    let mut cands: Vec<(DesignKind, OrthogonalArray)> = candidates()
        .into_iter()
        .map(|a| (DesignKind::OrthogonalArray, a))
        .collect();
    let mut add = |kind: DesignKind, a: OrthogonalArray| {
        let at = cands.partition_point(|(_, c)| c.runs() <= a.runs());
        cands.insert(at, (kind, a));
    };
    if let Some(f) = full {
        add(DesignKind::FullFactorial, f.clone());
    }
    if let Some(c) = counts.filter(|c| c.iter().all(|&s| s == 2)) {
        for fr in cand::fractions(c.len(), dof + 1) {
            add(DesignKind::Fraction, fr);
        }
    }
    cands
}

/// Whether the automatic rule may take the design: balanced and the effects clear.
fn eligible(c: &Candidate) -> bool {
    c.balanced && c.effects_clear
}

/// What keeps a candidate from the automatic choice, for the reason sentence.
fn flaws(c: &Candidate) -> String {
    let mut v = Vec::new();
    if !c.balanced {
        v.push("not balanced");
    }
    if !c.effects_clear {
        v.push("effects correlated");
    }
    v.join(", ")
}

/// The automatic choice among `list` (fewest runs first): the first balanced design with the
/// effects clear, else the first with the effects clear, else the first; with the reason.
fn auto_pick(list: &[Candidate]) -> Option<(usize, String)> {
    if let Some(i) = list.iter().position(eligible) {
        let c = &list[i];
        let mut why = format!(
            "{} has the fewest runs ({}) of the designs that estimate the requested effects clear of each other with every factor balanced",
            c.name, c.runs
        );
        if let Some(x) = list.iter().find(|x| x.runs < c.runs) {
            why.push_str(&format!(
                "; the balance rule excluded the cheaper {} ({} runs, D-efficiency {:.4}: {})",
                x.name,
                x.runs,
                x.d_efficiency,
                flaws(x)
            ));
        }
        return Some((i, why));
    }
    if let Some(i) = list.iter().position(|c| c.effects_clear) {
        let c = &list[i];
        let why = format!(
            "no candidate is balanced for every factor; {} has the fewest runs ({}) with the requested effects clear of each other and uses dummy levels",
            c.name, c.runs
        );
        return Some((i, why));
    }
    list.first().map(|c| {
        (
            0,
            format!(
                "no candidate estimates the requested effects clear of each other; {} has the fewest runs ({}) and estimates them correlated (D-efficiency {:.4})",
                c.name, c.runs, c.d_efficiency
            ),
        )
    })
}

/// Like [`plan`], with an override of the choice and the list of designs that fit. Besides the
/// arrays, the candidates are the minimum-aberration fractions (every factor at two levels)
/// and D-optimal designs at the model's run count and at the smallest balanced multiple of
/// the level counts (when cheaper than every balanced design with clear effects).
pub fn plan_with(
    factors: &[Factor],
    interactions: &[(String, String)],
    choice: &ArrayChoice,
) -> Result<Choice, DesignError> {
    let inter = check_request(factors, interactions)?;
    // More than 255 levels fit no array (levels are bytes), the full factorial included.
    let counts: Option<Vec<u8>> = factors
        .iter()
        .map(|f| u8::try_from(f.level_count()).ok())
        .collect();
    let full = counts.as_deref().and_then(cand::full_factorial);
    let dof = request_dof(factors, &inter);
    let cands = array_candidates(counts.as_deref(), full.as_ref(), dof);
    // The fits, fewest runs first, until an eligible one and the runners-up are in.
    let mut fits: Vec<(DesignKind, Assignment)> = Vec::new();
    let mut list: Vec<Candidate> = Vec::new();
    for (kind, a) in &cands {
        if list.iter().any(eligible) && fits.len() > RUNNERS_UP {
            break;
        }
        if let Some(fit) = try_array(a, factors, &inter) {
            let f = (*kind, fit);
            list.push(summary(&f));
            fits.push(f);
        }
    }
    if let Some(c) = &counts {
        let cheapest = list
            .iter()
            .find(|c| eligible(c))
            .map_or(usize::MAX, |c| c.runs);
        let step = cand::balanced_run_step(c);
        let mut runs = vec![dof + 1, (dof + 1).div_ceil(step) * step];
        runs.dedup();
        runs.retain(|&n| n < cheapest);
        for d in cand::d_optimal(c, &inter, &runs) {
            if let Some(fit) = direct(&d, factors, &inter) {
                let f = (DesignKind::DOptimal, fit);
                let at = list.partition_point(|c| c.runs <= d.runs());
                list.insert(at, summary(&f));
                fits.insert(at, f);
            }
        }
    }
    let (pos, reason) = match choice {
        ArrayChoice::Auto => auto_pick(&list).ok_or_else(|| no_fit(factors, &inter, &cands))?,
        ArrayChoice::Full => {
            let f = full.as_ref().ok_or_else(|| {
                DesignError::NoFit(format!(
                    "the full factorial of these factors has more than {} runs",
                    cand::MAX_FULL_FACTORIAL_RUNS
                ))
            })?;
            let fit = try_array(f, factors, &inter).ok_or_else(|| {
                DesignError::NoFit(format!("{} does not fit the request", f.name()))
            })?;
            let why = "the full factorial, asked for with --array full".to_string();
            (
                place(&mut fits, &mut list, DesignKind::FullFactorial, fit),
                why,
            )
        }
        ArrayChoice::Named(name) => {
            let (kind, fit) = named_fit(name, &fits, &cands, factors, &inter)?;
            let why = format!("{}, asked for by name", fit.array.name());
            (place(&mut fits, &mut list, kind, fit), why)
        }
    };
    let chosen_runs = list[pos].runs;
    Ok(Choice {
        assignment: fits.swap_remove(pos).1,
        reason,
        excluded_cheaper: list
            .iter()
            .filter(|c| c.runs < chosen_runs)
            .cloned()
            .collect(),
        candidates: list,
    })
}

/// The index of `fit` among the fits, added in run order when it is not listed yet.
fn place(
    fits: &mut Vec<(DesignKind, Assignment)>,
    list: &mut Vec<Candidate>,
    kind: DesignKind,
    fit: Assignment,
) -> usize {
    if let Some(i) = list.iter().position(|c| c.name == fit.array.name()) {
        return i;
    }
    let f = (kind, fit);
    let at = list.partition_point(|c| c.runs <= f.1.array.runs());
    list.insert(at, summary(&f));
    fits.insert(at, f);
    at
}

/// The fit of a design named with `--array`: a listed fit (an optimal design among them), a
/// candidate array, or a catalogue name (forgiving, as `oa show`).
fn named_fit(
    name: &str,
    fits: &[(DesignKind, Assignment)],
    cands: &[(DesignKind, OrthogonalArray)],
    factors: &[Factor],
    inter: &[(usize, usize)],
) -> Result<(DesignKind, Assignment), DesignError> {
    if let Some(f) = fits
        .iter()
        .find(|(_, f)| f.array.name().eq_ignore_ascii_case(name))
    {
        return Ok(f.clone());
    }
    let (kind, named) = match cands
        .iter()
        .find(|(_, a)| a.name().eq_ignore_ascii_case(name))
    {
        Some((k, a)) => (*k, a.clone()),
        None => (DesignKind::OrthogonalArray, catalogue::lookup(name)?),
    };
    let fit = try_array(&named, factors, inter).ok_or_else(|| {
        DesignError::NoFit(format!(
            "{} cannot hold these factors with the requested interactions clear of the main effects and of each other",
            named.name()
        ))
    })?;
    Ok((kind, fit))
}

/// Checks names and resolves the interactions.
fn check_request(
    factors: &[Factor],
    interactions: &[(String, String)],
) -> Result<Vec<(usize, usize)>, DesignError> {
    if factors.is_empty() {
        return Err(DesignError::Spec(
            "no factors given; expected at least one --factor NAME=a,b".into(),
        ));
    }
    let mut names: Vec<&str> = factors.iter().map(|f| f.name.as_str()).collect();
    names.sort_unstable();
    if names.windows(2).any(|w| w[0] == w[1]) {
        return Err(DesignError::Spec("two factors share a name".into()));
    }
    resolve_interactions(factors, interactions)
}

/// The error when nothing fits, with what would fit with one interaction fewer.
fn no_fit(
    factors: &[Factor],
    inter: &[(usize, usize)],
    cands: &[(DesignKind, OrthogonalArray)],
) -> DesignError {
    let cands: Vec<&OrthogonalArray> = cands.iter().map(|(_, a)| a).collect();
    let dof = request_dof(factors, inter);
    let biggest = cands.last().map_or(0, |a| a.runs());
    let mut msg = format!(
        "no array of up to {biggest} runs fits {} factors with {} interactions ({dof} degrees of freedom, so at least {} runs)",
        factors.len(),
        inter.len(),
        dof + 1
    );
    let mut hints = Vec::new();
    for i in 0..inter.len() {
        let fewer: Vec<(usize, usize)> = inter
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &p)| p)
            .collect();
        if let Some(a) = cands.iter().find_map(|a| try_array(a, factors, &fewer)) {
            let (x, y) = inter[i];
            hints.push(format!(
                "without {}:{} it fits {}",
                factors[x].name,
                factors[y].name,
                a.array.name()
            ));
        }
    }
    if !inter.is_empty() && hints.is_empty() {
        if let Some(a) = cands.iter().find_map(|a| try_array(a, factors, &[])) {
            hints.push(format!("main effects only fit {}", a.array.name()));
        }
    }
    if hints.is_empty() {
        hints.push("split the study or use fewer levels per factor: more runs than the catalogue holds are needed".into());
    }
    msg.push_str("; ");
    msg.push_str(&hints.join("; "));
    DesignError::NoFit(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f2(name: &str) -> Factor {
        Factor::new(name, &["lo", "hi"])
    }

    #[test]
    fn two_level_factors_with_interaction_follow_the_l8_table() {
        // L8 interaction table (reference file): 1x2 -> 3. A:B needs 3 columns, so L8 is smallest
        // (L4 has 3 columns but then C has none left).
        let fs = vec![f2("a"), f2("b"), f2("c")];
        let p = plan(&fs, &[("a".into(), "b".into())]).unwrap();
        assert_eq!(p.array.name(), "L8(2^7)");
        assert_eq!(p.columns[..2], [0, 1]);
        assert_eq!(p.interactions[0].2, vec![2]);
        assert!(!p.error_columns.contains(&2));
        assert_eq!(p.error_columns.len(), 7 - 3 - 1);
    }

    #[test]
    fn nose_and_velocity_take_the_twelve_run_full_factorial() {
        let fs = vec![
            Factor::new("nose", &["flat", "hemispherical", "ogive", "conical"]),
            Factor::new("velocity_m_s", &["800", "900", "1000"]),
        ];
        // Main effects and with nose:velocity (3 + 2 + 6 = 11 degrees of freedom): the 4 x 3
        // full factorial, 12 runs, balanced; L16(4^5) would put velocity on dummy levels.
        for inter in [
            vec![],
            vec![("nose".to_string(), "velocity_m_s".to_string())],
        ] {
            let c = plan_with(&fs, &inter, &ArrayChoice::Auto).unwrap();
            assert_eq!(c.assignment.array.name(), "full factorial 4x3");
            assert!(c.assignment.balanced());
            assert!((c.assignment.d_efficiency() - 1.0).abs() < 1e-9);
            let l16 = c.candidates.iter().find(|x| x.name == "L16(4^5)").unwrap();
            assert!(!l16.balanced && l16.d_efficiency < 1.0, "{l16:?}");
        }
        // The override still gives L16(4^5) with a dummy level.
        let c = plan_with(&fs, &[], &ArrayChoice::parse("L16(4^5)")).unwrap();
        assert!(c.assignment.uses_dummy_levels(1));
        assert!(plan_with(&fs, &[], &ArrayChoice::parse("L9")).is_err());
    }

    #[test]
    fn the_smaller_designs_of_issue_18_are_found() {
        let lv = |n: usize| (1..=n).map(|i| i.to_string()).collect::<Vec<_>>();
        let fac = |name: &str, n: usize| Factor {
            name: name.into(),
            levels: lv(n),
        };
        let cases: Vec<(Vec<Factor>, &str)> = vec![
            (vec![fac("a", 6)], "full factorial 6"),
            (vec![fac("a", 6), fac("b", 3)], "L18(6^1 3^6)"),
            (vec![fac("a", 8), fac("b", 2)], "full factorial 8x2"),
            (
                vec![
                    fac("a", 4),
                    fac("b", 2),
                    fac("c", 2),
                    fac("d", 2),
                    fac("e", 2),
                ],
                "OA(8, 2^4 4^1, 2)",
            ),
            (
                vec![
                    fac("a", 3),
                    fac("b", 2),
                    fac("c", 2),
                    fac("d", 2),
                    fac("e", 2),
                ],
                "OA(12, 3^1 2^4, 2)",
            ),
        ];
        for (fs, want) in cases {
            let c = plan_with(&fs, &[], &ArrayChoice::Auto).unwrap();
            assert_eq!(c.assignment.array.name(), want);
            assert!(c.assignment.balanced(), "{want}");
        }
    }

    #[test]
    fn three_level_interaction_takes_two_columns_in_l27() {
        let fs: Vec<Factor> = ["a", "b", "c", "d"]
            .iter()
            .map(|n| Factor::new(n, &["1", "2", "3"]))
            .collect();
        let p = plan(&fs, &[("a".into(), "b".into())]).unwrap();
        // L9 has 8 degrees of freedom; 4 x 2 + 4 = 12 are needed, so L27.
        assert_eq!(p.array.name(), "L27(3^13)");
        let carried = &p.interactions[0].2;
        let t = crate::design::interaction::table(&p.array).unwrap();
        let mut want: Vec<usize> = t
            .get(p.columns[0] + 1, p.columns[1] + 1)
            .unwrap()
            .iter()
            .map(|c| c - 1)
            .collect();
        want.sort_unstable();
        assert_eq!(carried, &want);
    }

    #[test]
    fn nothing_fits_says_what_would() {
        let fs: Vec<Factor> = (0..10)
            .map(|i| {
                Factor::new(
                    &format!("f{i}"),
                    &[
                        "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11", "12", "13", "14",
                        "15", "16", "17",
                    ],
                )
            })
            .collect();
        let e = plan(&fs, &[]).unwrap_err().to_string();
        assert!(e.contains("no array") && e.contains("161 runs"), "{e}");
        assert!(plan(&[f2("a")], &[("a".into(), "z".into())]).is_err());
    }
}
