#!/usr/bin/env python3
"""Reference values for tests/design_study_cli.rs, computed with statsmodels (OLS by QR/pinv).

1. Montgomery (2001) Example 11-1, the CCD of datasets/montgomery_ex11_1_ccd.csv: the full
   quadratic in coded units x = (X - centre) / half-range, with the axial runs at the values
   written in the file (77.93 = 85 - 1.414 * 5, so coded -1.414): coefficients, standard errors,
   residual SS and df, lack of fit against the centre runs' pure error, and each factor's
   partial F (all its terms dropped together).
2. The 2^(4-1) fraction D = ABC with the response y = 10 + 3 A - 2 B + 0.5 C + 1 D + 0.25 A B
   (A..D coded -1/+1): main effects fitted; AB = CD is in the residual.
3. The orthogonally blocked CCD of two factors with 6 centre runs (block 1: 4 cube + 4 centre,
   block 2: 4 axial at alpha = sqrt(1.5) + 2 centre), natural levels 80/90 and 170/180 with the
   axial runs at the values a study writes (rounded to two decimals: 78.88, 91.12, 168.88,
   181.12): a known quadratic plus a block shift plus seeded noise, fitted with a block
   column (-1 block 1, +1 block 2) first and the full quadratic.
4. The 2^(5-2) fraction D = AB, E = AC (the principal fraction: D = A*B, E = A*C in every run)
   (resolution III) followed by its full fold-over as block 2: block, main effects and the clear two-factor interactions AB, AC, AD, AE
   (I = BCDE after the fold).
   For 3 and 4 the data rows (rounded to 3 decimals, the values the test writes) are printed,
   then each term's adjusted SS (the rise in the residual SS when the term is dropped), F, p
   and the coefficients.
Run: python3 scripts/statsmodels_design_study.py
"""
import itertools

import numpy as np
import statsmodels.api as sm
from scipy import stats


def ols(X, y):
    return sm.OLS(y, sm.add_constant(X, has_constant="add")).fit()


def montgomery():
    rows = [
        (80, 170, 76.5), (80, 180, 77.0), (90, 170, 78.0), (90, 180, 79.5),
        (85, 175, 79.9), (85, 175, 80.3), (85, 175, 80.0), (85, 175, 79.7), (85, 175, 79.8),
        (92.07, 175, 78.4), (77.93, 175, 75.6), (85, 182.07, 78.5), (85, 167.93, 77.0),
    ]
    a = np.array(rows)
    x1 = (a[:, 0] - 85) / 5
    x2 = (a[:, 1] - 175) / 5
    y = a[:, 2]
    X = np.column_stack([x1, x2, x1**2, x2**2, x1 * x2])
    f = ols(X, y)
    print("montgomery coefficients", list(f.params))
    print("montgomery std errors", list(f.bse))
    print("montgomery sse", f.ssr, "df", f.df_resid, "r2", f.rsquared, "adj", f.rsquared_adj)
    centre = y[4:9]
    ss_pe = float(((centre - centre.mean()) ** 2).sum())
    df_pe = 4
    ss_lof = f.ssr - ss_pe
    df_lof = int(f.df_resid) - df_pe
    F = (ss_lof / df_lof) / (ss_pe / df_pe)
    print("montgomery lof ss", ss_lof, "df", df_lof, "pe", ss_pe, "F", F, "p", stats.f.sf(F, df_lof, df_pe))
    for name, keep in [("time", [1, 3]), ("temperature", [0, 2])]:
        r = ols(X[:, keep], y)
        df = 3
        F = ((r.ssr - f.ssr) / df) / (f.ssr / f.df_resid)
        print("montgomery partial F", name, F, stats.f.sf(F, df, f.df_resid))
    # Stationary point (coded) and in natural units.
    b = f.params[1:3]
    B = np.array([[f.params[3], f.params[5] / 2], [f.params[5] / 2, f.params[4]]])
    xs = -0.5 * np.linalg.solve(B, b)
    print("montgomery stationary coded", list(xs), "natural", [85 + 5 * xs[0], 175 + 5 * xs[1]],
          "response", f.params[0] + 0.5 * b @ xs, "eig", list(np.linalg.eigvalsh(B)))


def fraction():
    runs = []
    for c, b, a in itertools.product([-1, 1], repeat=3):
        runs.append((a, b, c, a * b * c))
    A = np.array(runs, dtype=float)
    y = 10 + 3 * A[:, 0] - 2 * A[:, 1] + 0.5 * A[:, 2] + 1 * A[:, 3] + 0.25 * A[:, 0] * A[:, 1]
    f = ols(A, y)
    print("fraction y", list(y))
    print("fraction coefficients", list(f.params), "sse", f.ssr, "df", f.df_resid)
    for j, name in enumerate("ABCD"):
        keep = [i for i in range(4) if i != j]
        r = ols(A[:, keep], y)
        F = (r.ssr - f.ssr) / (f.ssr / f.df_resid)
        print("fraction F", name, F, stats.f.sf(F, 1, f.df_resid))


def drop_one(X, y, names):
    f = ols(X, y)
    print("  sse", repr(f.ssr), "df", int(f.df_resid), "r2", repr(f.rsquared))
    for j, name in enumerate(names):
        keep = [i for i in range(X.shape[1]) if i != j]
        r = ols(X[:, keep], y)
        ss = r.ssr - f.ssr
        F = ss / (f.ssr / f.df_resid)
        print("  term", name, "ss", repr(ss), "F", repr(F), "p", repr(stats.f.sf(F, 1, f.df_resid)))
    for name, b, se in zip(["(Intercept)"] + names, f.params, f.bse):
        print("  coef", name, repr(b), "se", repr(se))


def blocked_ccd():
    rng = np.random.default_rng(18)
    cube = [(a, b, 1) for b in (-1, 1) for a in (-1, 1)]
    rows = cube + [(0, 0, 1)] * 4
    axial = [(-1.224, 0, 2), (1.224, 0, 2), (0, -1.224, 2), (0, 1.224, 2)]
    rows += axial + [(0, 0, 2)] * 2
    out = []
    for x1, x2, blk in rows:
        y = 80 + 1.0 * x1 + 0.5 * x2 - 1.2 * x1**2 - 0.8 * x2**2 + 0.3 * x1 * x2
        y += (1.5 if blk == 2 else 0.0) + rng.normal(0, 0.3)
        out.append((round(85 + 5 * x1, 2), round(175 + 5 * x2, 2), blk, round(y, 3)))
    print("blocked ccd rows (time, temp, block, y)")
    for r in out:
        print("  %s,%s,%d,%s" % r)
    a = np.array(out, dtype=float)
    x1, x2 = (a[:, 0] - 85) / 5, (a[:, 1] - 175) / 5
    blk = np.where(a[:, 2] == 1, -1.0, 1.0)
    X = np.column_stack([blk, x1, x2, x1**2, x2**2, x1 * x2])
    drop_one(X, a[:, 3], ["block", "time", "temp", "time^2", "temp^2", "time:temp"])


def folded_fraction():
    rng = np.random.default_rng(7)
    half = []
    # The principal fraction, as the design engine fires ["D = AB", "E = AC"]: D = A*B and
    # E = A*C in every run, in Yates order (A changes fastest).
    for c, b, a in itertools.product([-1, 1], repeat=3):
        half.append((a, b, c, a * b, a * c))
    runs = [(r, 1) for r in half] + [(tuple(-v for v in r), 2) for r in half]
    out = []
    for (A, B, C, D, E), blk in runs:
        y = 50 + 2 * A - 1.5 * B + 1 * C + 0.5 * D + 0.8 * E + 1.2 * A * B - 0.7 * A * D
        y += (2.0 if blk == 2 else 0.0) + rng.normal(0, 0.5)
        out.append((A, B, C, D, E, blk, round(y, 3)))
    print("folded fraction rows (A..E coded, block, y)")
    for r in out:
        print("  %d,%d,%d,%d,%d,%d,%s" % r)
    a = np.array(out, dtype=float)
    blk = np.where(a[:, 5] == 1, -1.0, 1.0)
    A, B, C, D, E = (a[:, i] for i in range(5))
    X = np.column_stack([blk, A, B, C, D, E, A * B, A * C, A * D, A * E])
    drop_one(X, a[:, 6], ["block", "A", "B", "C", "D", "E", "AB", "AC", "AD", "AE"])


if __name__ == "__main__":
    montgomery()
    fraction()
    blocked_ccd()
    folded_fraction()
