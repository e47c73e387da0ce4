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


def tate_flat(m, d, v0, sfc, rho, y, rho_p, ramp_calibres=0.707, v_stop=5.0):
    """Tate-Alekseevskii depth of a flat-ended rod at normal incidence, m, integrated here (RK4):
    the rigid rear of length l decelerates under the flow stress, rho_b l dv/dt = -Y; the
    interface speed u solves Y + rho_p (v - u)^2 / 2 = g (R + rho u^2) (R = S fc, Forrestal's
    B = 1, g = min(P / (ramp d), 1) Li & Chen's crater ramp over 0.707 calibres); the rear loses
    length at rho_p (v - u) / rho_b; the depth P grows at u. Once g (R + rho v^2) <= Y the rod
    is rigid: rho_b l dv/dt = -g (R + rho v^2), dP/dt = v. Returns (depth, eroded length), m."""
    area = math.pi * d * d / 4
    l0 = m / (rho_p * area)
    rho_b = m / (area * l0)

    def f(z):
        v, l, pen = z
        g = min(max(pen, 0.0) / (ramp_calibres * d), 1.0)
        r, k = g * sfc, g * rho
        if r + k * v * v <= y:
            return (-(r + k * v * v) / (rho_b * l), 0.0, v)
        a, b, c = 0.5 * rho_p - k, -rho_p * v, 0.5 * rho_p * v * v + y - r
        u = -c / b if abs(a) < 1e-9 else (-b - math.sqrt(max(b * b - 4 * a * c, 0.0))) / (2 * a)
        u = min(max(u, 0.0), v)
        return (-y / (rho_b * l), -rho_p * (v - u) / rho_b, u)

    z, dt = (v0, l0, 0.0), 2e-8
    while z[0] > v_stop:
        k1 = f(z)
        k2 = f(tuple(z[i] + dt / 2 * k1[i] for i in range(3)))
        k3 = f(tuple(z[i] + dt / 2 * k2[i] for i in range(3)))
        k4 = f(tuple(z[i] + dt * k3[i] for i in range(3)))
        z = tuple(z[i] + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(3))
    return z[2], l0 - z[1]


def crit(nose, material, v):
    return run(["critical-angle", "--nose", nose, "--material", material, "--velocity-m-s", str(v)])


sfc = 82.6 * 40 ** -0.544 * 40e6
noses = [("flat", 1.0, 0.0), ("hemispherical", 0.5, 0.5),
         ("ogive", 1 / 9 - 1 / 216, math.sqrt(2.75)), ("conical", 0.1, 1.5)]
print("## depths at normal incidence (model / closed form - 1)")
worst = 0.0
eroding = []
for nose, nstar, h in noses:
    row = []
    for v in (300, 600, 1000):
        s = run(["simulate", "--nose", nose, "--velocity-m-s", str(v), "--obliquity-deg", "0"])
        e = s["depth_m"] / li_chen(0.08, 0.01, v, sfc, 2400, nstar, h) - 1
        worst = max(worst, abs(e))
        # Eroded shank, calibres: the eroded mass over the body's mass per calibre of length.
        le = s["eroded_mass_kg"] / (s["mass_kg"] / s["length_m"]) / s["diameter_m"]
        text = f"{v}: {s['depth_m']*1e3:.0f} mm ({100*e:+.1f} %)"
        if s["eroded_mass_kg"] > 0.01 * s["mass_kg"]:
            eroding.append((nose, v, s, e, le))
            text += f" [eroded {s['eroded_mass_kg']*1e3:.2f} g = {le:.2f} cal]"
        row.append(text)
    print(f"{nose}: " + ", ".join(row))
# Rows whose body erodes (more than 1 % of its mass): the rigid closed form does not apply to
# them. Against the eroding rod's depth (Tate-Alekseevskii, flat-ended: the flat nose only) and
# the rigid form's worst over the rows that stay rigid.
rigid_worst = 0.0
for nose, nstar, h in noses:
    for v in (300, 600, 1000):
        if not any(r[0] == nose and r[1] == v for r in eroding):
            s = run(["simulate", "--nose", nose, "--velocity-m-s", str(v), "--obliquity-deg", "0"])
            e = s["depth_m"] / li_chen(0.08, 0.01, v, sfc, 2400, nstar, h) - 1
            rigid_worst = max(rigid_worst, abs(e))
for nose, v, s, e, le in eroding:
    text = (f"eroding row {nose} {v}: depth {s['depth_m']*1e3:.1f} mm, eroded {le:.2f} cal, "
            f"depth + eroded {s['depth_m']*1e3 + le*s['diameter_m']*1e3:.1f} mm, Li & Chen "
            f"{li_chen(0.08, 0.01, v, sfc, 2400, dict((n[0], n[1]) for n in noses)[nose], dict((n[0], n[2]) for n in noses)[nose])*1e3:.1f} mm ({100*e:+.1f} %)")
    if nose == "flat" and s["material"].lower().startswith("35crmnsi"):
        # 35CrMnSiA: Y 1500 MPa, 7850 kg/m^3 (src/model/material.rs, Xue et al. 2016).
        pt, lt = tate_flat(s["mass_kg"], s["diameter_m"], v, sfc, 2400, 1500e6, 7850)
        text += (f"; Tate-Alekseevskii rod {pt*1e3:.1f} mm, eroded {lt/s['diameter_m']:.2f} cal "
                 f"(model {100*(s['depth_m']/pt-1):+.1f} %)")
    print(text)
print(f"Li & Chen worst over the rows that stay rigid: {100*rigid_worst:.1f} %")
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
