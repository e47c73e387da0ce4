#!/usr/bin/env python3
"""Issue 12's must-holds and physics-only targets for one parameter set, measured through the
ricochet binary (no numbers of its own): python3 params/must_holds.py BINARY [PARAMS.toml].

Prints, for the set: the Li & Chen and Forrestal depths at normal incidence, the warnings of the
default L9 study's nine runs and of the Table 1 and Table 4 shots (at their critical angles),
the material order and the velocity rise per nose and material over 800-1000 m/s, the Table 1
RMS and rises, the Table 4 cells within 2 deg, and `model validate`'s summary."""
import json, math, subprocess, sys

BIN = sys.argv[1]
PARAMS = sys.argv[2:3]


def run(args):
    a = [BIN] + args + (["--params", PARAMS[0]] if PARAMS else []) + ["--format", "json"]
    out = subprocess.run(a, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(a)}: {out.stderr}")
    return json.loads(out.stdout)


def li_chen(m, d, v, sfc, rho, nstar, h):
    i = m * v * v / (sfc * d ** 3)
    n = m / (nstar * rho * d ** 3)
    k = 0.707 + h
    deep = (2 / math.pi) * n * math.log((1 + i / n) / (1 + k * math.pi / (4 * n))) + k
    xd = deep if deep > k else math.sqrt((4 * k * i / math.pi) * (1 + k * math.pi / (4 * n)) / (1 + i / n))
    return xd * d


def crit(nose, material, v):
    return run(["critical-angle", "--nose", nose, "--material", material, "--velocity-m-s", str(v)])


sfc = 82.6 * 40 ** -0.544 * 40e6
noses = [("flat", 1.0, 0.0), ("hemispherical", 0.5, 0.5),
         ("ogive", 1 / 9 - 1 / 216, math.sqrt(2.75)), ("conical", 0.1, 1.5)]
print("## depths at normal incidence (model / closed form - 1)")
worst = 0.0
for nose, nstar, h in noses:
    row = []
    for v in (300, 600, 1000):
        s = run(["simulate", "--nose", nose, "--velocity-m-s", str(v), "--obliquity-deg", "0"])
        e = s["depth_m"] / li_chen(0.08, 0.01, v, sfc, 2400, nstar, h) - 1
        worst = max(worst, abs(e))
        row.append(f"{v}: {s['depth_m']*1e3:.0f} mm ({100*e:+.1f} %)")
    print(f"{nose}: " + ", ".join(row))
s = run(["simulate", "--nose", "ogive", "--crh", "2", "--diameter-mm", "26.9", "--mass-g", "906",
         "--velocity-m-s", "277", "--obliquity-deg", "0", "--target-fc-mpa", "35.2",
         "--target-density-kg-m3", "2370", "--target-s", "12"])
print(f"Li & Chen worst {100*worst:.1f} %; Forrestal shot {s['depth_m']*1e3:.0f} mm "
      f"({100*(s['depth_m']/0.173-1):+.1f} % of 173 mm); warnings {s['warnings']}")

print("## warnings at the critical angle")
l9 = [("conical", "aluminium", 800), ("conical", "35CrMnSi", 900), ("conical", "tungsten", 1000),
      ("hemispherical", "aluminium", 900), ("hemispherical", "35CrMnSi", 1000),
      ("hemispherical", "tungsten", 800), ("ogive", "aluminium", 1000), ("ogive", "35CrMnSi", 800),
      ("ogive", "tungsten", 900)]
t1 = [("flat", "35CrMnSi", v) for v in (805, 925, 1020)] + [("ogive", "35CrMnSi", v) for v in (805, 925, 1020)]
t4 = [(n, "35CrMnSi", v) for n in ("hemispherical", "conical") for v in (800, 900, 1000)]
bad = mono = 0
for label, rows in (("L9", l9), ("Table 1", t1), ("Table 4", t4)):
    for nose, mat, v in rows:
        c = crit(nose, mat, v)
        w = [x for x in c["warnings"] if "outside its domain" in x or "yaw at impact" in x]
        bad += bool(w)
        mono += not c["monotone"]
        print(f"{label} {nose} {mat} {v}: {c['critical_obliquity_deg']} deg; domain/yaw warnings {w}"
              f"{'' if c['monotone'] else '; not monotone'}")
print(f"shots with a domain or yaw warning: {bad}; not monotone in obliquity: {mono}")

print("## material order and rise, 800-1000 m/s")
mp = run(["model", "map", "--velocity-lo-m-s", "800", "--velocity-hi-m-s", "1000", "--velocities", "11"])
rows = mp if isinstance(mp, list) else mp.get("rows", mp)
ang = {}
for r in rows:
    c = r["critical"]
    ang[(r["nose"], r["material"], round(c["velocity_m_s"]))] = c["critical_obliquity_deg"]
order_fail = dip_fail = 0
for nose, *_ in noses:
    for v in (800, 900, 1000):
        a = [ang.get((nose, m, v)) for m in ("aluminium", "35CrMnSiA", "tungsten")]
        ok = None not in a and a[0] < a[1] < a[2]
        order_fail += not ok
        print(f"order {nose} {v}: al / steel / W = {a} {'ok' if ok else 'FAILS'}")
    for m in ("aluminium", "35CrMnSiA", "tungsten"):
        seq = [ang.get((nose, m, v)) for v in range(800, 1001, 20)]
        if None in seq:
            dip_fail += 1
            print(f"rise {nose} {m}: no ricochet somewhere {seq}")
            continue
        dip = max(max(seq[:i + 1]) - seq[i] for i in range(len(seq)))
        dip_fail += dip > 0.5
        print(f"rise {nose} {m}: {seq[0]:.1f} -> {seq[-1]:.1f} deg, largest dip {dip:.2f}")
print(f"order failures {order_fail} of 12; rise failures {dip_fail} of 12")

print("## physics-only targets")
meas = {("flat", 805): 51, ("flat", 925): 57, ("flat", 1020): 64,
        ("ogive", 805): 58, ("ogive", 925): 64, ("ogive", 1020): 69}
mod = {k: crit(k[0], "35CrMnSi", k[1])["critical_obliquity_deg"] or 90.0 for k in meas}
rms = math.sqrt(sum((mod[k] - meas[k]) ** 2 for k in meas) / 6)
for nose in ("flat", "ogive"):
    r_mod = (mod[(nose, 1020)] - mod[(nose, 805)]) / 2.15
    r_meas = (meas[(nose, 1020)] - meas[(nose, 805)]) / 2.15
    print(f"rise {nose}: model {r_mod:.2f}, measured {r_meas:.2f} deg per 100 m/s")
rng = {("hemispherical", 800): (51, 56), ("hemispherical", 900): (54, 58), ("hemispherical", 1000): (57, 62),
       ("conical", 800): (49, 54), ("conical", 900): (53, 58), ("conical", 1000): (58, 63)}
val = run(["model", "validate"])
for h in val["holdout"]:
    rng[(h["nose"], round(h["velocity_m_s"]))] = (h["range_low_deg"], h["range_high_deg"])
within = 0
for (nose, v), (lo, hi) in rng.items():
    a = crit(nose, "35CrMnSi", v)["critical_obliquity_deg"] or 90.0
    gap = max(lo - a, a - hi, 0)
    within += gap <= 2
    print(f"Table 4 {nose} {v}: {a:.1f} in [{lo}, {hi}]: gap {gap:.1f}")
print(f"Table 1 RMS {rms:.2f} deg; Table 4 cells within 2 deg: {within} of 6")
cov = sum(1 for r in val["loo"] if r["low_deg"] <= r["measured_deg"] <= r["high_deg"])
ov = sum(1 for h in val["holdout"] if h["low_deg"] <= h["range_high_deg"] and h["high_deg"] >= h["range_low_deg"])
print(f"validate: LOO RMS {val['rms_deg']:.2f} deg, covered {cov} of {len(val['loo'])}, "
      f"hold-out overlapped {ov} of {len(val['holdout'])}")
