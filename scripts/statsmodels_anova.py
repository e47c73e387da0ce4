#!/usr/bin/env python3
"""Reference values for the ANOVA, least-squares means, comparisons, diagnostics and regression
tests (src/stats/*.rs, tests/stats_cli.rs).

Reads tests/data/anova_unbalanced.csv, tests/data/l9_missing_run.csv, tests/data/oneway_tukey.csv
and tests/data/regress_lof.csv and prints, with statsmodels and scipy:
- type I, II and III sums of squares (anova_lm typ=1/2/3, sum-to-zero coding for type III);
- least-squares means: the OLS prediction averaged with equal weights over the other factors'
  levels (the reference grid of emmeans), with standard errors from the parameter covariance;
- Tukey HSD (pairwise_tukeyhsd, one-way) and the studentized range (scipy.stats.studentized_range);
- OLSInfluence (standardized and studentized residuals, leverage, Cook's distance), normal_ad,
  scipy.stats.levene (center='mean' and 'median');
- WLS, variance_inflation_factor and the lack-of-fit F (anova_lm of the fit against C(x)).

Run:  pip install statsmodels scipy && python3 scripts/statsmodels_anova.py
"""
import itertools
import json
import pathlib

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import stats
from statsmodels.formula.api import ols, wls
from statsmodels.stats.anova import anova_lm
from statsmodels.stats.multicomp import pairwise_tukeyhsd
from statsmodels.stats.outliers_influence import OLSInfluence, variance_inflation_factor
from statsmodels.stats.diagnostic import normal_ad

ROOT = pathlib.Path(__file__).resolve().parent.parent
D = ROOT / "tests/data"
out = {}


def read(name):
    return pd.read_csv(D / name, comment="#", dtype=str)


def lsmeans(model, df, factors, target, level):
    """Equal-weight average of predictions over the grid of the other factors."""
    levels = {f: list(dict.fromkeys(df[f])) for f in factors}
    res = []
    for lv in levels[target]:
        grid = [dict(zip(factors, combo)) for combo in itertools.product(*[levels[f] if f != target else [lv] for f in factors])]
        g = pd.DataFrame(grid)
        from patsy import build_design_matrices
        dm = np.asarray(build_design_matrices([model.model.data.model_spec], g)[0])
        c = dm.mean(axis=0)
        est = float(c @ model.params.values)
        se = float(np.sqrt(c @ model.cov_params().values @ c))
        t = stats.t.ppf(0.5 + level / 2, model.df_resid)
        res.append({"level": lv, "mean": est, "se": se, "low": est - t * se, "high": est + t * se})
    return res


# 1. Unbalanced 3 x 2 with interaction: types I, II, III.
df = read("anova_unbalanced.csv")
df["y"] = df["y"].astype(float)
m_ab = ols("y ~ C(a, Sum) * C(b, Sum)", data=df).fit()
m_ba = ols("y ~ C(b, Sum) * C(a, Sum)", data=df).fit()
out["unbalanced"] = {
    "type1_ab": anova_lm(m_ab, typ=1)["sum_sq"].tolist(),
    "type1_ba": anova_lm(m_ba, typ=1)["sum_sq"].tolist(),
    "type2": anova_lm(m_ab, typ=2)["sum_sq"].tolist(),
    "type3": anova_lm(m_ab, typ=3)["sum_sq"].tolist(),
    "type3_F": anova_lm(m_ab, typ=3)["F"].tolist(),
    "mse": float(m_ab.mse_resid),
    "lsmeans_a": lsmeans(m_ab, df, ["a", "b"], "a", 0.95),
    "lsmeans_b": lsmeans(m_ab, df, ["a", "b"], "b", 0.95),
}
# Main effects only: diagnostics.
m_main = ols("y ~ C(a) + C(b)", data=df).fit()
inf = OLSInfluence(m_main)
cells = [g["y"].values for _, g in df.groupby(["a", "b"])]
out["diagnostics_main"] = {
    "type2_main": anova_lm(m_main, typ=2)["sum_sq"].tolist(),
    "standardized": inf.resid_studentized_internal.tolist()[:3],
    "studentized": inf.resid_studentized_external.tolist()[:3],
    "leverage": inf.hat_matrix_diag.tolist()[:3],
    "cooks": inf.cooks_distance[0].tolist()[:3],
    "ad": list(normal_ad(m_main.resid.values)),
    "levene": list(stats.levene(*cells, center="mean")),
    "brown_forsythe": list(stats.levene(*cells, center="median")),
}

# 2. L9 with run 9 missing: type I order dependence and the least-squares optimum.
l9 = read("l9_missing_run.csv")
l9["y"] = l9["y"].astype(float)
m1 = ols("y ~ C(nose) + C(material) + C(velocity)", data=l9).fit()
m2 = ols("y ~ C(material) + C(velocity) + C(nose)", data=l9).fit()
best = {"nose": "3", "material": "3", "velocity": "3"}
g = pd.DataFrame([best])
pr = m1.get_prediction(g).summary_frame(alpha=0.05)
out["l9_missing"] = {
    "type1_nose_first": float(anova_lm(m1, typ=1).loc["C(nose)", "sum_sq"]),
    "type1_nose_last": float(anova_lm(m2, typ=1).loc["C(nose)", "sum_sq"]),
    "type2": anova_lm(m1, typ=2)["sum_sq"].tolist(),
    "predicted_333": float(pr["mean"].iloc[0]),
    "ci": [float(pr["mean_ci_lower"].iloc[0]), float(pr["mean_ci_upper"].iloc[0])],
    "pi": [float(pr["obs_ci_lower"].iloc[0]), float(pr["obs_ci_upper"].iloc[0])],
    "all_cells": {f"{a}{b}{c}": float(m1.predict(pd.DataFrame([{"nose": a, "material": b, "velocity": c}])).iloc[0])
                  for a in "123" for b in "123" for c in "123"},
}

# 3. One-way Tukey.
ow = read("oneway_tukey.csv")
ow["angle_deg"] = ow["angle_deg"].astype(float)
order = list(dict.fromkeys(ow["nose"]))
tk = pairwise_tukeyhsd(ow["angle_deg"], ow["nose"], alpha=0.05)
m_ow = ols("angle_deg ~ C(nose)", data=ow).fit()
means = ow.groupby("nose")["angle_deg"].mean()
counts = ow.groupby("nose")["angle_deg"].count()
k, dfe, mse = len(order), m_ow.df_resid, m_ow.mse_resid
pairs = []
for i, a in enumerate(order):
    for b in order[i + 1:]:
        d = means[b] - means[a]
        se = np.sqrt(mse / 2 * (1 / counts[a] + 1 / counts[b]))
        q = abs(d) / se
        p = stats.studentized_range.sf(q, k, dfe)
        crit = stats.studentized_range.ppf(0.95, k, dfe)
        m = k * (k - 1) / 2
        t = d / (se * np.sqrt(2))
        pb = min(1.0, m * 2 * stats.t.sf(abs(t), dfe))
        tb = stats.t.ppf(1 - 0.05 / (2 * m), dfe)
        pairs.append({"a": a, "b": b, "diff": d, "low": d - crit * se, "high": d + crit * se, "p": p,
                      "bonf_low": d - tb * se * np.sqrt(2), "bonf_high": d + tb * se * np.sqrt(2), "bonf_p": pb})
out["oneway"] = {"order": order, "pairs": pairs, "statsmodels_tukey": str(tk.summary())}
out["ptukey"] = {f"{q}_{k}_{df}": float(stats.studentized_range.sf(q, k, df))
                 for q, k, df in [(3.5, 3, 10), (2.0, 5, 20), (4.2, 4, 14), (1.0, 2, 3), (6.0, 10, 60)]}
out["qtukey"] = {f"{k}_{df}": float(stats.studentized_range.ppf(0.95, k, df)) for k, df in [(3, 10), (4, 14), (5, 100)]}

# 4. Regression: WLS, VIF, lack of fit.
rg = read("regress_lof.csv").astype(float)
w_fit = wls("y ~ x", data=rg, weights=rg["w"]).fit()
X = sm.add_constant(rg[["x", "z"]])
o_fit = ols("y ~ x", data=rg).fit()
full = ols("y ~ C(x)", data=rg).fit()
lof = anova_lm(o_fit, full)
out["regress"] = {
    "wls_params": w_fit.params.tolist(), "wls_bse": w_fit.bse.tolist(), "wls_r2": float(w_fit.rsquared),
    "vif_x_z": [variance_inflation_factor(X.values, 1), variance_inflation_factor(X.values, 2)],
    "lof_F": float(lof["F"][1]), "lof_p": float(lof["Pr(>F)"][1]),
}
print(json.dumps(out, indent=1))

# 5. Binary fit with a velocity covariate (tests/data/shots_velocity.csv): Logit, Probit and the
# complementary log-log GLM, deviance, Hosmer-Lemeshow (10 groups by np.array_split of the shots
# sorted by fitted p) and x50 at 900 m/s with its delta-method (Wald) interval; every fit by Newton
# with the observed information (as ricochet), also for the cloglog GLM.
sh = pd.read_csv(D / "shots_velocity.csv", comment="#")
y = (sh["outcome"] == "ricochet").astype(float).values
X = sm.add_constant(sh[["obliquity_deg", "velocity_m_s"]].astype(float))
binres = {}
for name, model in [("logit", lambda: sm.Logit(y, X)), ("probit", lambda: sm.Probit(y, X)),
                    ("cloglog", lambda: sm.GLM(y, X, family=sm.families.Binomial(link=sm.families.links.CLogLog())))]:
    r = model().fit(**({"disp": 0, "method": "newton", "tol": 1e-12, "maxiter": 200} if name != "cloglog" else {"method": "newton", "tol": 1e-13, "maxiter": 200}))
    b = np.asarray(r.params); cov = np.asarray(r.cov_params())
    eta50 = {"logit": 0.0, "probit": 0.0, "cloglog": np.log(-np.log(0.5))}[name]
    x50 = (eta50 - b[0] - b[2] * 900) / b[1]
    g = np.array([-1, -x50, -900]) / b[1]
    se = float(np.sqrt(g @ cov @ g))
    z = stats.norm.ppf(0.975)
    p_fit = np.asarray(r.predict(X))
    order = np.argsort(p_fit, kind="stable")
    hl = 0.0
    for idx in np.array_split(order, 10):
        o, e, m = y[idx].sum(), p_fit[idx].sum(), len(idx)
        hl += (o - e) ** 2 / (e * (1 - e / m))
    llf = float(r.llf)
    binres[name] = {"params": b.tolist(), "bse": np.sqrt(np.diag(cov)).tolist(), "deviance": -2 * llf,
                    "x50_900": x50, "ci": [x50 - z * se, x50 + z * se], "hl": hl, "hl_p": float(stats.chi2.sf(hl, 8))}
out["binary_velocity"] = binres
print(json.dumps(out["binary_velocity"], indent=1))
