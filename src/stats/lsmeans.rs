//! Least-squares (estimated marginal) means of a fitted factorial model, and the optimum with
//! its confidence and prediction intervals, from the same fit.
//!
//! This module owns [`CellFit`], the fitted linear model that [`super::anova::analyse`] leaves
//! behind, and every estimate made from it: a least-squares mean is the model's prediction
//! averaged with equal weights over the levels of the factors not fixed (the reference grid of
//! Searle, Speed & Milliken 1980; R's emmeans and SAS LSMEANS), which with sum-to-zero coding is
//! the intercept plus the codes of the terms whose factors are all fixed. Its variance is
//! `sigma^2 c'(Z'Z)^-1 c`, from the QR factor of the fit. With balanced data it is the marginal
//! mean; with missing runs it is not, and the marginal mean is then biased by the levels of the
//! other factors that happen to be present.
//!
//! A one-way model (one main effect, any number of levels) is closed form: the fit is the level
//! means, `c'(Z'Z)^-1 c = sum_i c_i^2 / n_i`, and no design matrix is formed.

use super::dd::Dd;
use super::qr::{self, LeastSquares};
use super::range::Goal;
use super::{t_quantile, StatsError};
use serde::Serialize;

/// A fitted factorial model (the ANOVA's final, pooled model) on centred responses.
#[derive(Debug, Clone)]
pub struct CellFit {
    /// Factor names, in the data's order.
    pub factor_names: Vec<String>,
    /// Level labels of each factor.
    pub factor_levels: Vec<Vec<String>>,
    /// The active (unpooled) terms as lists of factor indices, in model order.
    pub terms: Vec<Vec<usize>>,
    /// The active terms' names.
    pub term_names: Vec<String>,
    /// The mean subtracted from the cell means before the fit (centred units).
    pub centre: f64,
    /// Error mean square (NaN with no error df).
    pub mse: f64,
    /// Error degrees of freedom.
    pub dfe: usize,
    /// The solved model.
    pub solved: Solved,
}

/// How the model was solved.
#[derive(Debug, Clone)]
pub enum Solved {
    /// Householder QR of the sum-to-zero coded cell design (intercept first, then each term's
    /// columns in model order, column index over the term's factors with the first fastest).
    Qr(LeastSquares),
    /// One main effect: the level means and counts of factor `factor`.
    OneWay {
        /// The factor.
        factor: usize,
        /// Level means minus [`CellFit::centre`].
        means: Vec<f64>,
        /// Level counts.
        counts: Vec<usize>,
    },
}

/// Effect code of `level` for contrast column `j` of a factor with `l` levels (sum to zero).
pub fn effect_code(level: usize, j: usize, l: usize) -> f64 {
    if level == j {
        1.0
    } else if level == l - 1 {
        -1.0
    } else {
        0.0
    }
}

/// One least-squares mean.
#[derive(Debug, Clone, Serialize)]
pub struct LsMean {
    /// The factor, or the interaction (`A:B`).
    pub factor: String,
    /// The level, or the cell's levels joined by `:` for an interaction.
    pub level: String,
    /// The least-squares mean.
    pub mean: f64,
    /// Its standard error (null with no error df).
    pub std_error: Option<f64>,
    /// Lower confidence bound (null with no error df).
    pub low: Option<f64>,
    /// Upper confidence bound.
    pub high: Option<f64>,
}

/// The prediction at the best levels, from the least-squares fit.
#[derive(Debug, Clone, Serialize)]
pub struct Optimum {
    /// The chosen (factor, level) pairs: every factor of an unpooled term.
    pub levels: Vec<(String, String)>,
    /// Predicted mean response.
    pub predicted: f64,
    /// Confidence interval of the predicted mean.
    pub ci: [f64; 2],
    /// Prediction interval of one confirmation run.
    pub pi: [f64; 2],
    /// Taguchi's effective number of replications, MSe / Var(predicted) (N / (1 + df used) for
    /// a balanced orthogonal array).
    pub n_effective: f64,
    /// The confidence level.
    pub level: f64,
}

impl CellFit {
    /// The estimate `sum_k w_k mu(levels_k)` and its variance factor `c'(Z'Z)^-1 c` (multiply by
    /// the MSe), where `levels_k[f]` fixes factor f's level or, `None`, averages over them.
    pub fn contrast(&self, parts: &[(Vec<Option<usize>>, f64)]) -> (f64, f64) {
        match &self.solved {
            Solved::Qr(ls) => {
                let mut c = vec![Dd::ZERO; ls.p];
                for (lv, w) in parts {
                    for (k, v) in self.row(lv).into_iter().enumerate() {
                        c[k] += Dd::from_f64(v * w);
                    }
                }
                let value = qr::dot(&c, &ls.coef).to_f64();
                let var = qr::dot(&ls.solve_rt(&c), &ls.solve_rt(&c)).to_f64();
                (value, var)
            }
            Solved::OneWay {
                factor,
                means,
                counts,
            } => {
                // Sparse: fixed levels' weights, plus a uniform weight over all levels (a part
                // that averages over the factor); O(parts) unless something is averaged.
                let l = means.len();
                let mut fixed: Vec<(usize, f64)> = Vec::new();
                let mut uniform = 0.0;
                for (lv, w) in parts {
                    match lv[*factor] {
                        Some(i) => match fixed.iter_mut().find(|(k, _)| *k == i) {
                            Some(e) => e.1 += w,
                            None => fixed.push((i, *w)),
                        },
                        None => uniform += w / l as f64,
                    }
                }
                let mut value = super::sum::NeumaierSum::new();
                let mut var = super::sum::NeumaierSum::new();
                if uniform != 0.0 {
                    for i in 0..l {
                        let extra = fixed.iter().find(|(k, _)| *k == i).map_or(0.0, |e| e.1);
                        let w = uniform + extra;
                        value.add(w * means[i]);
                        var.add(w * w / counts[i] as f64);
                    }
                } else {
                    for &(i, w) in &fixed {
                        value.add(w * means[i]);
                        var.add(w * w / counts[i] as f64);
                    }
                }
                (value.total(), var.total())
            }
        }
    }

    /// The model row (intercept, then the terms' coded columns) at `levels`.
    fn row(&self, levels: &[Option<usize>]) -> Vec<f64> {
        let mut row = vec![1.0];
        for term in &self.terms {
            let dims: Vec<usize> = term
                .iter()
                .map(|&f| self.factor_levels[f].len() - 1)
                .collect();
            let total: usize = dims.iter().product();
            let fixed: Option<Vec<usize>> = term.iter().map(|&f| levels[f]).collect();
            for idx in 0..total {
                let Some(fixed) = &fixed else {
                    row.push(0.0);
                    continue;
                };
                let mut rest = idx;
                let mut v = 1.0;
                for (&d, &lev) in dims.iter().zip(fixed) {
                    v *= effect_code(lev, rest % d, d + 1);
                    rest /= d;
                }
                row.push(v);
            }
        }
        row
    }

    /// The least-squares mean at `levels` (centred units) with its standard error.
    pub fn estimate(&self, levels: &[Option<usize>]) -> (f64, Option<f64>) {
        let (v, var) = self.contrast(&[(levels.to_vec(), 1.0)]);
        let se = (self.dfe > 0).then(|| (self.mse * var).sqrt());
        (v + self.centre, se)
    }

    /// Least-squares means of every level of every factor, then of every cell of each active
    /// interaction; `restore` turns a centred mean into the response's units.
    pub fn lsmeans(
        &self,
        level: f64,
        restore: &dyn Fn(f64) -> f64,
    ) -> Result<Vec<LsMean>, StatsError> {
        let t = if self.dfe > 0 {
            Some(t_quantile(level, self.dfe as f64)?)
        } else {
            None
        };
        let nf = self.factor_names.len();
        let mut out = Vec::new();
        let mut push = |factor: String, label: String, lv: Vec<Option<usize>>| {
            let (m, se) = self.estimate(&lv);
            let mean = restore(m);
            let half = se.zip(t).map(|(s, t)| s * t);
            out.push(LsMean {
                factor,
                level: label,
                mean,
                std_error: se,
                low: half.map(|h| mean - h),
                high: half.map(|h| mean + h),
            });
        };
        for f in 0..nf {
            for (i, l) in self.factor_levels[f].iter().enumerate() {
                let mut lv = vec![None; nf];
                lv[f] = Some(i);
                push(self.factor_names[f].clone(), l.clone(), lv);
            }
        }
        for (term, name) in self.terms.iter().zip(&self.term_names) {
            if term.len() < 2 {
                continue;
            }
            let dims: Vec<usize> = term.iter().map(|&f| self.factor_levels[f].len()).collect();
            let total: usize = dims.iter().product();
            for idx in 0..total {
                let mut lv = vec![None; nf];
                let mut rest = idx;
                let mut labels = Vec::new();
                for (&f, &d) in term.iter().zip(&dims) {
                    let i = rest % d;
                    rest /= d;
                    lv[f] = Some(i);
                    labels.push(self.factor_levels[f][i].as_str());
                }
                push(name.clone(), labels.join(":"), lv);
            }
        }
        Ok(out)
    }

    /// The factors of the active terms, in factor order.
    fn model_factors(&self) -> Vec<usize> {
        let mut fs: Vec<usize> = self.terms.iter().flatten().copied().collect();
        fs.sort_unstable();
        fs.dedup();
        fs
    }

    /// The best combination of levels of the active terms' factors under `goal` (the largest
    /// or smallest least-squares prediction; main effects only are maximised factor by factor,
    /// with interactions every combination is tried, at most a million).
    pub fn best_levels(&self, goal: Goal) -> Result<Vec<Option<usize>>, StatsError> {
        let nf = self.factor_names.len();
        let fs = self.model_factors();
        let better = |a: f64, b: f64| match goal {
            Goal::Larger => a > b,
            Goal::Smaller => a < b,
        };
        let mut lv = vec![None; nf];
        if self.terms.iter().all(|t| t.len() == 1) {
            for &f in &fs {
                let mut best = (0, f64::NAN);
                for i in 0..self.factor_levels[f].len() {
                    let mut one = vec![None; nf];
                    one[f] = Some(i);
                    let (v, _) = self.contrast(&[(one, 1.0)]);
                    if best.1.is_nan() || better(v, best.1) {
                        best = (i, v);
                    }
                }
                lv[f] = Some(best.0);
            }
            return Ok(lv);
        }
        let dims: Vec<usize> = fs.iter().map(|&f| self.factor_levels[f].len()).collect();
        let total = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
        let total = total.filter(|&t| t <= 1_000_000).ok_or_else(|| {
            StatsError::invalid(
                "--optimum: the interactions' factors have more than a million level combinations; fit fewer interactions",
            )
        })?;
        let mut best: Option<(f64, Vec<Option<usize>>)> = None;
        for idx in 0..total {
            let mut cand = vec![None; nf];
            let mut rest = idx;
            for (&f, &d) in fs.iter().zip(&dims) {
                cand[f] = Some(rest % d);
                rest /= d;
            }
            let (v, _) = self.contrast(&[(cand.clone(), 1.0)]);
            if best.as_ref().is_none_or(|(b, _)| better(v, *b)) {
                best = Some((v, cand));
            }
        }
        Ok(best.map(|(_, c)| c).unwrap_or(lv))
    }

    /// The optimum: the best levels, the least-squares prediction there, its confidence
    /// interval and the prediction interval of one confirmation run.
    pub fn optimum(
        &self,
        goal: Goal,
        level: f64,
        restore: &dyn Fn(f64) -> f64,
    ) -> Result<Optimum, StatsError> {
        if self.dfe == 0 {
            return Err(StatsError::invalid(
                "--optimum needs error degrees of freedom: pool terms (--pool or --pool-auto)",
            ));
        }
        let t = t_quantile(level, self.dfe as f64)?;
        let lv = self.best_levels(goal)?;
        let (v, var) = self.contrast(&[(lv.clone(), 1.0)]);
        let predicted = restore(v + self.centre);
        let se = (self.mse * var).sqrt();
        let sp = (self.mse + se * se).sqrt();
        let levels = lv
            .iter()
            .enumerate()
            .filter_map(|(f, l)| {
                l.map(|i| {
                    (
                        self.factor_names[f].clone(),
                        self.factor_levels[f][i].clone(),
                    )
                })
            })
            .collect();
        Ok(Optimum {
            levels,
            predicted,
            ci: [predicted - t * se, predicted + t * se],
            pi: [predicted - t * sp, predicted + t * sp],
            n_effective: 1.0 / var,
            level,
        })
    }
}
