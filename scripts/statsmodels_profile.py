#!/usr/bin/env python3
"""Reference values for the profile intervals of the covariate binary fit (src/stats/binomial.rs,
tests/stats_cli.rs): `critical-angle --data SHOTS --covariate velocity_m_s --at velocity_m_s=900`.

1. tests/data/shots_velocity.csv (events and non-events overlap): statsmodels GLM Binomial with
   the logit, probit and cloglog links (IRLS, tol 1e-14). The profile-likelihood interval of each
   coefficient and of the critical obliquity x_p at 900 m/s: for a candidate x the curve is
   forced through (x, p) with an offset, eta = F^-1(p) + b1 (obliq - x) + c (v - 900), the other
   coefficients refitted by statsmodels, and the bounds solved with brentq on
   2 (l_max - l(x)) = chi2_1(0.95).
2. tests/data/shots_separated.csv (complete separation: no maximum-likelihood estimate): Firth's
   penalised likelihood l + 1/2 log det(X'WX), w = f^2 / (F (1 - F)), written out here with
   numpy (slogdet) and maximised with scipy (BFGS, then a Powell polish), for the logit,
   probit and cloglog links; the profile penalised-likelihood intervals (logistf's) of each
   coefficient and of x_50 at 900 m/s by constrained maximisation and brentq.

Run:  pip install statsmodels scipy && python3 scripts/statsmodels_profile.py [--firth-only [LINK...]]
(statsmodels 0.15, scipy 1.17; the Firth part takes minutes: nested optimisations.)
"""
import json
import pathlib

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import optimize, special, stats

ROOT = pathlib.Path(__file__).resolve().parent.parent
CRIT = stats.chi2.ppf(0.95, 1)
LINKS = {"logit": sm.families.links.Logit(), "probit": sm.families.links.Probit(),
         "cloglog": sm.families.links.CLogLog()}
ETA50 = {"logit": 0.0, "probit": 0.0, "cloglog": float(np.log(np.log(2.0)))}


def read(name):
    sh = pd.read_csv(ROOT / "tests/data" / name, comment="#")
    y = (sh["outcome"] == "ricochet").astype(float).values
    return sh["obliquity_deg"].astype(float).values, sh["velocity_m_s"].astype(float).values, y


def glm(y, X, link, offset=None):
    m = sm.GLM(y, X, family=sm.families.Binomial(link=LINKS[link]), offset=offset)
    return m.fit(method="IRLS", tol=1e-14, maxiter=500)


def root(f, centre, step, sign):
    """The root of f on one side of centre (f < 0 there), bracketed by doubling steps."""
    inner, s = centre, step
    while s <= 2e4 * step:
        outer = centre + sign * s
        fo = f(outer)
        if np.isnan(fo):
            return None  # the optimiser failed this far out: reported as open
        if fo > 0:
            try:
                return optimize.brentq(f, min(inner, outer), max(inner, outer), xtol=1e-13, rtol=1e-15)
            except ValueError:
                return None  # the optimiser failed inside the bracket: reported as open
        inner, s = outer, 2 * s
    return None


def mle_case(link):
    x, v, y = read("shots_velocity.csv")
    X = np.column_stack([np.ones_like(x), x, v])
    r = glm(y, X, link)
    b, lmax = np.asarray(r.params), float(r.llf)
    eta = ETA50[link]
    x50 = (eta - b[0] - b[2] * 900) / b[1]

    def prof_x(xc):  # curve through (xc, p) at 900 m/s
        Z = np.column_stack([x - xc, v - 900])
        return 2 * (lmax - float(glm(y, Z, link, offset=np.full_like(x, eta)).llf)) - CRIT

    def prof_term(j, t):
        others = [k for k in range(3) if k != j]
        return 2 * (lmax - float(glm(y, X[:, others], link, offset=t * X[:, j]).llf)) - CRIT

    se = np.asarray(r.bse)
    terms = [[root(lambda t: prof_term(j, t), b[j], 0.5 * se[j], -1),
              root(lambda t: prof_term(j, t), b[j], 0.5 * se[j], 1)] for j in range(3)]
    sx = np.std(x, ddof=1)
    ci = [root(prof_x, x50, 0.05 * sx, -1), root(prof_x, x50, 0.05 * sx, 1)]
    return {"params": b.tolist(), "llf": lmax, "term_ci": terms, "x50_900": float(x50), "x50_ci": ci}


def loglik_weight(link, eta, y):
    """The log-likelihood and the Fisher weights f^2 / (F (1 - F)), in forms that do not
    overflow in the tails."""
    if link == "logit":
        F = special.expit(eta)
        return float(np.sum(y * eta - np.logaddexp(0.0, eta))), F * (1 - F)
    if link == "probit":
        ll = float(np.sum(stats.norm.logcdf(np.where(y > 0, eta, -eta))))
        return ll, np.exp(2 * stats.norm.logpdf(eta) - stats.norm.logcdf(eta) - stats.norm.logsf(eta))
    u = np.exp(eta)
    return float(np.sum(np.where(y > 0, np.log(-np.expm1(-u)), -u))), u * u / np.expm1(u)


def penalised(link, X, y, b):
    ll, w = loglik_weight(link, X @ b, y)
    sign, logdet = np.linalg.slogdet(X.T @ (w[:, None] * X))
    value = ll + 0.5 * logdet if sign > 0 else -np.inf
    return value if np.isfinite(value) else -np.inf


def maximise(fun, start):
    r = optimize.minimize(lambda t: -fun(t), start, method="BFGS", options={"gtol": 1e-11, "maxiter": 10000})
    r = optimize.minimize(lambda t: -fun(t), r.x, method="Powell", options={"xtol": 1e-12, "ftol": 1e-15})
    return r.x, -r.fun


def firth_case(link):
    x, v, y = read("shots_separated.csv")
    # Centred and scaled columns for the optimiser (the estimate is mapped back).
    mx, sx, mv, sv = x.mean(), x.std(ddof=1), v.mean(), v.std(ddof=1)
    Xs = np.column_stack([np.ones_like(x), (x - mx) / sx, (v - mv) / sv])
    T = np.array([[1, -mx / sx, -mv / sv], [0, 1 / sx, 0], [0, 0, 1 / sv]])
    bs, lmax = maximise(lambda b: penalised(link, Xs, y, b), np.zeros(3))
    b = T @ bs
    eta = ETA50[link]
    x50 = (eta - b[0] - b[2] * 900) / b[1]

    def constrained(u, t):  # max of the penalised likelihood with u' beta = t (original scale)
        r = T.T @ u
        k = int(np.argmax(np.abs(r)))
        free = [j for j in range(3) if j != k]

        def full(th):
            bb = np.zeros(3)
            bb[free] = th
            bb[k] = (t - r[free] @ th) / r[k]
            return bb
        th, val = maximise(lambda th: penalised(link, Xs, y, full(th)), bs[free])
        return val

    def prof_term(j, t):
        u = np.zeros(3)
        u[j] = 1
        return 2 * (lmax - constrained(u, t)) - CRIT

    def prof_x(xc):
        return 2 * (lmax - constrained(np.array([1.0, xc, 900.0]), eta)) - CRIT

    # The Fisher information's inverse (logistf's standard errors) on the original scale.
    w = loglik_weight(link, Xs @ bs, y)[1]
    cov = T @ np.linalg.inv(Xs.T @ (w[:, None] * Xs)) @ T.T
    se = np.sqrt(np.diag(cov))
    terms = [[root(lambda t: prof_term(j, t), b[j], 0.5 * se[j], -1),
              root(lambda t: prof_term(j, t), b[j], 0.5 * se[j], 1)] for j in range(3)]
    ci = [root(prof_x, x50, 0.05 * sx, -1), root(prof_x, x50, 0.05 * sx, 1)]
    return {"params": b.tolist(), "bse": se.tolist(), "penalised_llf": lmax, "term_ci": terms,
            "x50_900": float(x50), "x50_ci": ci}


import sys
if "--firth-only" not in sys.argv:
    print(json.dumps({"mle": {k: mle_case(k) for k in LINKS}}, indent=1), flush=True)
links = [a for a in sys.argv[1:] if a in LINKS] or list(LINKS)
print(json.dumps({"firth": {k: firth_case(k) for k in links}}, indent=1))
