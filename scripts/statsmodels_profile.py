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

3. `--check FILE.csv LINK` with ricochet's JSON on stdin: each reported end of the Firth fit
   checked on this script's own penalised profile (trust-region Newton from many starts,
   polished by Nelder-Mead, BFGS and Powell), and moved by one Newton step on it.

Run:  pip install statsmodels scipy && python3 scripts/statsmodels_profile.py [--firth-only [LINK...] [FILE.csv...]]
      ricochet critical-angle --data tests/data/F.csv --covariate velocity_m_s --at velocity_m_s=900 \
        --link L --format json | python3 scripts/statsmodels_profile.py --check F.csv L
(statsmodels 0.15, scipy 1.17; the Firth part takes minutes: nested optimisations.)
"""
import json
import pathlib
import warnings

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import optimize, special, stats

warnings.filterwarnings("ignore", category=RuntimeWarning)  # exp overflow in far tails: w = 0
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
        # scipy.special's ufuncs, which scipy.stats.norm calls underneath (ten times faster).
        ll = float(np.sum(special.log_ndtr(np.where(y > 0, eta, -eta))))
        return ll, np.exp(2 * norm_logpdf(eta) - special.log_ndtr(eta) - special.log_ndtr(-eta))
    u = np.exp(eta)
    return float(np.sum(np.where(y > 0, np.log(-np.expm1(-u)), -u))), u * u / np.expm1(u)


def norm_logpdf(eta):
    """ln phi(eta), the standard normal density."""
    return -0.5 * eta * eta - 0.5 * np.log(2 * np.pi)


def penalised(link, X, y, b):
    ll, w = loglik_weight(link, X @ b, y)
    sign, logdet = np.linalg.slogdet(X.T @ (w[:, None] * X))
    value = ll + 0.5 * logdet if sign > 0 else -np.inf
    return value if np.isfinite(value) else -np.inf


def penalised_gradient(link, X, y, b):
    """The gradient of the penalised likelihood: X'(dl/deta + h (d ln w / d eta) / 2), h the
    leverages of X'WX; dl/deta and d ln w / d eta by central differences in eta (1-D, h = 1e-6)."""
    eta = X @ b
    d = 1e-6 * (1 + np.abs(eta))

    def ll_terms(e):
        if link == "logit":
            return y * e - np.logaddexp(0.0, e)
        if link == "probit":
            return special.log_ndtr(np.where(y > 0, e, -e))
        u = np.exp(e)
        return np.where(y > 0, np.log(-np.expm1(-u)), -u)
    dl = (ll_terms(eta + d) - ll_terms(eta - d)) / (2 * d)
    w = loglik_weight(link, eta, y)[1]
    dlogw = (np.log(loglik_weight(link, eta + d, y)[1]) - np.log(loglik_weight(link, eta - d, y)[1])) / (2 * d)
    info = X.T @ (w[:, None] * X)
    h = w * np.einsum("ij,jk,ik->i", X, np.linalg.inv(info), X)
    return X.T @ (dl + 0.5 * h * dlogw)


def newton_maximise(fun, grad, start):
    """scipy's trust-region Newton (trust-exact) on -fun, the Hessian by central differences
    of the gradient."""
    def hess(t):
        q = len(t)
        H = np.zeros((q, q))
        for k in range(q):
            e = np.zeros(q)
            e[k] = 1e-5 * (1 + abs(t[k]))
            H[:, k] = (grad(t + e) - grad(t - e)) / (2 * e[k])
        return -(H + H.T) / 2
    r = optimize.minimize(lambda t: -fun(t), start, jac=lambda t: -grad(t), hess=hess,
                          method="trust-exact", options={"gtol": 1e-10, "maxiter": 2000})
    return r.x, -r.fun


def robust_maximise(fun, grad, starts, polish=False):
    """The best of trust-region Newton runs from several starts; with polish (or where Newton
    fails), each is also restarted by Nelder-Mead (derivative-free, so it walks a flat ridge
    without trusting a gradient), BFGS and Powell until the value stops rising by 1e-13 (at
    most 5 rounds)."""
    best = (None, -np.inf)
    for s0 in starts:
        if not np.isfinite(fun(s0)):
            continue
        try:
            x, v = newton_maximise(fun, grad, np.asarray(s0, float))
            ok = np.isfinite(v) and np.all(np.isfinite(grad(x)))
        except ValueError:  # a Hessian with a weight that underflowed to 0
            ok = False
        if not ok:
            x, v = np.asarray(s0, float), fun(s0)
        for _ in range(5 if polish or not ok else 0):
            before = v
            for method, opts in (("Nelder-Mead", {"xatol": 1e-12, "fatol": 1e-15, "maxiter": 40000,
                                                  "adaptive": True}),
                                 ("BFGS", {"gtol": 1e-11, "maxiter": 10000}),
                                 ("Powell", {"xtol": 1e-12, "ftol": 1e-15})):
                r = optimize.minimize(lambda t: -fun(t), x, method=method, options=opts)
                if np.isfinite(r.fun) and -r.fun >= v:
                    x, v = r.x, -r.fun
            if v - before <= 1e-13 * max(1.0, abs(v)):
                break
        if v > best[1]:
            best = (x, v)
    return best


def scaled_firth_fit(link, name):
    """The Firth fit of `name` on centred and scaled columns (the estimate is mapped back by T):
    the data, the scaled design Xs, T, the penalised likelihood and its gradient, and the
    maximum found from starts along the ray through the first maximum (the cloglog penalised
    likelihood has two local maxima along the separating direction)."""
    x, v, y = read(name)
    mx, sx, mv, sv = x.mean(), x.std(ddof=1), v.mean(), v.std(ddof=1)
    Xs = np.column_stack([np.ones_like(x), (x - mx) / sx, (v - mv) / sv])
    T = np.array([[1, -mx / sx, -mv / sv], [0, 1 / sx, 0], [0, 0, 1 / sv]])
    fun = lambda b: penalised(link, Xs, y, b)
    grad = lambda b: penalised_gradient(link, Xs, y, b)
    b1, _ = robust_maximise(fun, grad, [np.zeros(3)], polish=True)
    bs, lmax = robust_maximise(fun, grad, [b1] + [f * b1 for f in (0.5, 1.5, 2, 3)], polish=True)
    return x, v, y, Xs, T, fun, grad, bs, lmax


def firth_case(link, name="shots_separated.csv"):
    x, v, y, Xs, T, fun, grad, bs, lmax = scaled_firth_fit(link, name)
    b = T @ bs
    eta = ETA50[link]
    x50 = (eta - b[0] - b[2] * 900) / b[1]
    solved = {}  # profile -> {t: the constrained maximiser}, for warm starts along it

    def constrained(u, t, polish=False):  # max of the penalised likelihood with u' beta = t
        r = T.T @ u
        k = int(np.argmax(np.abs(r)))
        free = [j for j in range(3) if j != k]

        def full(th):
            bb = np.zeros(3)
            bb[free] = th
            bb[k] = (t - r[free] @ th) / r[k]
            return bb
        key = tuple(u)
        near = sorted(solved.get(key, {}).items(), key=lambda kv: abs(kv[0] - t))[:2]
        starts = [bs[free], np.zeros(2)] + [th for _, th in near]
        along = r @ bs
        if along != 0 and t / along > 0:
            starts += [f * t / along * bs[free] for f in (0.5, 1, 2)]
        # The gradient in the free coordinates: d beta / d theta = e_free - r_free / r_k e_k.
        basis = np.zeros((3, 2))
        for c, j in enumerate(free):
            basis[j, c] = 1
            basis[k, c] = -r[j] / r[k]
        th, val = robust_maximise(lambda th: fun(full(th)), lambda th: basis.T @ grad(full(th)),
                                  starts, polish)
        solved.setdefault(key, {})[t] = th
        return val

    def prof_term(j, t, polish=False):
        u = np.zeros(3)
        u[j] = 1
        return 2 * (lmax - constrained(u, t, polish)) - CRIT

    def prof_x(xc, polish=False):
        return 2 * (lmax - constrained(np.array([1.0, xc, 900.0]), eta, polish)) - CRIT

    # The Fisher information's inverse (logistf's standard errors) on the original scale.
    w = loglik_weight(link, Xs @ bs, y)[1]
    cov = T @ np.linalg.inv(Xs.T @ (w[:, None] * Xs)) @ T.T
    se = np.sqrt(np.diag(cov))
    terms = [[root(lambda t: prof_term(j, t), b[j], 0.5 * se[j], -1),
              root(lambda t: prof_term(j, t), b[j], 0.5 * se[j], 1)] for j in range(3)]
    ci = [root(prof_x, x50, 0.05 * x.std(ddof=1), -1), root(prof_x, x50, 0.05 * x.std(ddof=1), 1)]
    # Check: at every end the Nelder-Mead/BFGS/Powell polish finds no higher constrained
    # maximum (the statistic there stays at chi2_1(0.95) to the digits given).
    check = [[None if e is None else prof_term(j, e, True) for e in ends] for j, ends in enumerate(terms)]
    check.append([None if e is None else prof_x(e, True) for e in ci])
    return {"params": b.tolist(), "bse": se.tolist(), "penalised_llf": lmax, "term_ci": terms,
            "x50_900": float(x50), "x50_ci": ci, "polished_excess_at_ends": check}


def check_ends(name, link, fit):
    """ricochet's Firth fit of `name` (its JSON group `fit`) checked end by end: the penalised
    maximum found here from many starts, and at every reported end the likelihood-ratio
    statistic (constrained maximum from many starts, polished) and its slope by central
    differences; the end here is the reported one moved by one Newton step on this script's
    own profile, t - (LR(t) - chi2) / LR'(t)."""
    x, v, y, Xs, T, fun, grad, bs, lmax = scaled_firth_fit(link, name)
    b = T @ bs

    def constrained(u, t):
        r = T.T @ u
        k = int(np.argmax(np.abs(r)))
        free = [j for j in range(3) if j != k]
        basis = np.zeros((3, 2))
        for c, j in enumerate(free):
            basis[j, c] = 1
            basis[k, c] = -r[j] / r[k]
        full = lambda th: basis @ th + np.eye(3)[k] * t / r[k]
        along = r @ bs
        starts = [bs[free], np.zeros(2)]
        if along != 0 and t / along > 0:
            starts += [f * t / along * bs[free] for f in (1, 2)]
        return robust_maximise(lambda th: fun(full(th)), lambda th: basis.T @ grad(full(th)),
                               starts, polish=True)[1]

    def end(u_of, t):
        lr = lambda s: 2 * (lmax - constrained(*u_of(s)))
        h = 1e-5 * max(1.0, abs(t))
        value, slope = lr(t), (lr(t + h) - lr(t - h)) / (2 * h)
        return {"reported": t, "lr": value, "slope": slope, "end": t - (value - CRIT) / slope}

    w = loglik_weight(link, Xs @ bs, y)[1]
    se = np.sqrt(np.diag(T @ np.linalg.inv(Xs.T @ (w[:, None] * Xs)) @ T.T))
    out = {"params": b.tolist(), "bse": se.tolist(), "penalised_llf_scaled": lmax, "terms": [],
           "at": []}
    for j, term in enumerate(fit["terms"]):
        u = np.eye(3)[j]
        out["terms"].append([None if term[e] is None else end(lambda s: (u, s), term[e])
                             for e in ("ci_low", "ci_high")])
    eta = ETA50[link]
    for a in fit["at"]:
        vz = a["velocity_m_s"]
        out["at"].append({"critical": float((eta - b[0] - b[2] * vz) / b[1]), "ends": [
            None if a[e] is None else end(lambda s: (np.array([1.0, s, vz]), eta), a[e])
            for e in ("ci_low", "ci_high")]})
    return out


import sys
if "--check" in sys.argv:
    # ricochet critical-angle --data tests/data/F.csv --covariate velocity_m_s \
    #   --at velocity_m_s=900 --link L --format json | statsmodels_profile.py --check F.csv L
    i = sys.argv.index("--check")
    fit = json.load(sys.stdin)[0]
    print(json.dumps(check_ends(sys.argv[i + 1], sys.argv[i + 2], fit), indent=1))
    sys.exit(0)
if "--firth-only" not in sys.argv:
    print(json.dumps({"mle": {k: mle_case(k) for k in LINKS}}, indent=1), flush=True)
links = [a for a in sys.argv[1:] if a in LINKS] or list(LINKS)
names = [a for a in sys.argv[1:] if a.endswith(".csv")] or ["shots_separated.csv", "shots_quasi_separated.csv"]
for name in names:
    print(json.dumps({"firth": {name: {k: firth_case(k, name) for k in links}}}, indent=1), flush=True)
