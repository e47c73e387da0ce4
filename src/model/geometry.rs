//! Projectile geometry as a body of revolution: nose profiles (flat, hemispherical, tangent ogive
//! by CRH, cone by length or half-angle) on a cylindrical shank; mass, centre of mass and moments
//! of inertia from the geometry and a uniform density. Owns no force law.

use super::material::{Material, STEEL_35CRMNSI};
use super::ModelError;
use serde::Serialize;

/// Nose shape of the projectile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Nose {
    /// Flat face.
    Flat,
    /// Hemisphere of the shank's radius.
    Hemispherical,
    /// Tangent ogive with calibre-radius-head `crh` (ogive radius / diameter, >= 0.5).
    Ogive {
        /// Ogive radius over diameter.
        crh: f64,
    },
    /// Cone of length `length_calibres` diameters.
    Conical {
        /// Cone length over diameter.
        length_calibres: f64,
    },
}

/// Default CRH of an ogive nose when none is given (the prototype's and a common 10 mm design).
pub const DEFAULT_CRH: f64 = 3.0;
/// Default cone length in calibres when none is given (half-angle 18.4 deg).
pub const DEFAULT_CONE_LENGTH_CALIBRES: f64 = 1.5;

impl Nose {
    /// Parses a nose name: flat, hemispherical (hemisphere, hemi), ogive, conical (cone), with
    /// the default CRH or cone length; use [`Nose::with_psi`] to set them.
    pub fn from_name(name: &str) -> Result<Nose, ModelError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "flat" => Ok(Nose::Flat),
            "hemispherical" | "hemisphere" | "hemi" => Ok(Nose::Hemispherical),
            "ogive" | "ogival" => Ok(Nose::Ogive { crh: DEFAULT_CRH }),
            "conical" | "cone" => Ok(Nose::Conical {
                length_calibres: DEFAULT_CONE_LENGTH_CALIBRES,
            }),
            _ => Err(ModelError::Domain(format!(
                "unknown nose '{name}': expected flat, hemispherical (hemisphere), ogive or \
                 conical (cone)"
            ))),
        }
    }

    /// Returns the nose with its shape parameter psi replaced (CRH for ogives, length/diameter
    /// for cones; ignored for flat and hemispherical noses).
    pub fn with_psi(self, psi: f64) -> Nose {
        match self {
            Nose::Ogive { .. } => Nose::Ogive { crh: psi },
            Nose::Conical { .. } => Nose::Conical {
                length_calibres: psi,
            },
            other => other,
        }
    }

    /// A cone given by its half-angle in degrees.
    pub fn cone_from_half_angle_deg(half_angle_deg: f64) -> Result<Nose, ModelError> {
        if !(half_angle_deg > 0.0 && half_angle_deg < 90.0) {
            return Err(ModelError::Domain(format!(
                "cone half-angle {half_angle_deg} deg: expected 0 < angle < 90"
            )));
        }
        Ok(Nose::Conical {
            length_calibres: 0.5 / half_angle_deg.to_radians().tan(),
        })
    }

    /// Short name (flat, hemispherical, ogive, conical).
    pub fn name(&self) -> &'static str {
        match self {
            Nose::Flat => "flat",
            Nose::Hemispherical => "hemispherical",
            Nose::Ogive { .. } => "ogive",
            Nose::Conical { .. } => "conical",
        }
    }

    /// Shape parameter psi: CRH for ogives, length/diameter for cones, 0 (flat) or 0.5 (hemisphere).
    pub fn psi(&self) -> f64 {
        match *self {
            Nose::Flat => 0.0,
            Nose::Hemispherical => 0.5,
            Nose::Ogive { crh } => crh,
            Nose::Conical { length_calibres } => length_calibres,
        }
    }

    /// Nose length over diameter, H/d.
    pub fn length_calibres(&self) -> f64 {
        match *self {
            Nose::Flat => 0.0,
            Nose::Hemispherical => 0.5,
            Nose::Ogive { crh } => (crh - 0.25).sqrt(),
            Nose::Conical { length_calibres } => length_calibres,
        }
    }

    /// Closed-form nose factor N* (Li & Chen 2003, friction-free).
    pub fn nstar_closed_form(&self) -> f64 {
        match *self {
            Nose::Flat => 1.0,
            Nose::Hemispherical => 0.5,
            Nose::Ogive { crh } => 1.0 / (3.0 * crh) - 1.0 / (24.0 * crh * crh),
            Nose::Conical { length_calibres } => {
                1.0 / (1.0 + 4.0 * length_calibres * length_calibres)
            }
        }
    }

    fn validate(&self) -> Result<(), ModelError> {
        match *self {
            Nose::Ogive { crh } if !(crh.is_finite() && crh >= 0.5) => Err(ModelError::Domain(
                format!("ogive CRH {crh}: expected a finite value >= 0.5 (0.5 is a hemisphere)"),
            )),
            Nose::Conical { length_calibres }
                if !(length_calibres.is_finite() && length_calibres > 0.0) =>
            {
                Err(ModelError::Domain(format!(
                    "cone length {length_calibres} calibres: expected a finite value > 0"
                )))
            }
            _ => Ok(()),
        }
    }

    /// Nose radius at distance `s` behind the tip, for a body of radius `a` (0 <= s <= H).
    pub fn radius_at(&self, s: f64, a: f64) -> f64 {
        let d = 2.0 * a;
        let h = self.length_calibres() * d;
        let s = s.clamp(0.0, h);
        match *self {
            Nose::Flat => a,
            Nose::Hemispherical => (a * a - (a - s) * (a - s)).max(0.0).sqrt(),
            Nose::Ogive { crh } => {
                let r = crh * d;
                ((r * r - (h - s) * (h - s)).max(0.0).sqrt() - (r - a)).max(0.0)
            }
            Nose::Conical { .. } => a * s / h,
        }
    }

    /// Meridian polyline of the nose, `n + 1` points (s behind the tip, r), placed by arc angle
    /// for curved noses so that elements are even along the surface.
    pub fn meridian(&self, a: f64, n: usize) -> Vec<(f64, f64)> {
        let n = n.max(1);
        let d = 2.0 * a;
        let h = self.length_calibres() * d;
        (0..=n)
            .map(|i| {
                let u = i as f64 / n as f64;
                match *self {
                    Nose::Flat => (0.0, a * u),
                    Nose::Hemispherical => {
                        let t = u * std::f64::consts::FRAC_PI_2;
                        (a * (1.0 - t.cos()), a * t.sin())
                    }
                    Nose::Ogive { crh } => {
                        let r = crh * d;
                        let th0 = (h / r).asin();
                        let th = th0 * (1.0 - u);
                        (h - r * th.sin(), (r * th.cos() - (r - a)).max(0.0))
                    }
                    Nose::Conical { .. } => (h * u, a * u),
                }
            })
            .collect()
    }
}

/// What the user gives for a projectile; the rest is derived by [`Projectile::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectileSpec {
    /// Nose shape.
    pub nose: Nose,
    /// Material (density for derived mass, yield strength for the validity check).
    pub material: Material,
    /// Shank diameter in m.
    pub diameter_m: f64,
    /// Total mass in kg, if given.
    pub mass_kg: Option<f64>,
    /// Total length (tip to tail) in m, if given.
    pub length_m: Option<f64>,
    /// Centre of mass behind the tip in m, if given (otherwise the uniform-density centroid).
    pub cg_from_tip_m: Option<f64>,
}

/// Diameter of the paper's test projectile, m (Xue et al. 2016 section 3).
pub const PAPER_DIAMETER_M: f64 = 0.010;
/// Mass of the paper's steel test projectile, kg (Xue et al. 2016 section 3).
pub const PAPER_MASS_KG: f64 = 0.080;

impl ProjectileSpec {
    /// The paper's projectile: 10 mm, 80 g of 35CrMnSiA, with the given nose.
    pub fn paper(nose: Nose) -> Self {
        Self {
            nose,
            material: STEEL_35CRMNSI,
            diameter_m: PAPER_DIAMETER_M,
            mass_kg: None,
            length_m: None,
            cg_from_tip_m: None,
        }
    }
}

/// A rigid projectile: geometry and mass properties.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Projectile {
    /// Nose shape.
    pub nose: Nose,
    /// Material.
    pub material: Material,
    /// Shank diameter, m.
    pub diameter_m: f64,
    /// Total length, m.
    pub length_m: f64,
    /// Nose length, m.
    pub nose_length_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass behind the tip, m.
    pub cg_from_tip_m: f64,
    /// Moment of inertia about the axis of symmetry, kg m^2.
    pub polar_inertia_kg_m2: f64,
    /// Moment of inertia about a transverse axis through the centre of mass, kg m^2.
    pub transverse_inertia_kg_m2: f64,
}

/// Volume integrals of a nose of revolution about its tip: (V, int s dV, int s^2 dV,
/// int r^2 dV), s the distance behind the tip, r the radius (composite Simpson on the profile).
fn nose_moments(nose: &Nose, a: f64) -> [f64; 4] {
    let h = nose.length_calibres() * 2.0 * a;
    let mut acc = [0.0; 4];
    let n = 2000;
    if h > 0.0 {
        let ds = h / n as f64;
        for i in 0..=n {
            let s = i as f64 * ds;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            } * ds
                / 3.0;
            let r = nose.radius_at(s, a);
            let area = std::f64::consts::PI * r * r;
            acc[0] += w * area;
            acc[1] += w * area * s;
            acc[2] += w * area * s * s;
            acc[3] += w * area * r * r;
        }
    }
    acc
}

/// Adds the exact moments of a cylinder of radius `a` from `s0` to `s1` behind the tip to `acc`
/// (the same integrals as [`nose_moments`]).
fn add_shank_moments(mut acc: [f64; 4], a: f64, s0: f64, s1: f64) -> [f64; 4] {
    let area = std::f64::consts::PI * a * a;
    acc[0] += area * (s1 - s0);
    acc[1] += area * (s1 * s1 - s0 * s0) / 2.0;
    acc[2] += area * (s1.powi(3) - s0.powi(3)) / 3.0;
    acc[3] += area * a * a * (s1 - s0);
    acc
}

/// Volume integrals of a body of revolution: (V, int s dV, int s^2 dV, int r^2 dV).
fn volume_moments(nose: &Nose, a: f64, length_m: f64) -> [f64; 4] {
    let h = nose.length_calibres() * 2.0 * a;
    add_shank_moments(nose_moments(nose, a), a, h, length_m)
}

/// Transverse moment of inertia about a point `cg` behind the tip, of a body of uniform density
/// `rho` with volume moments `mom`: thin-disc slices, r^2 / 4 + (s - cg)^2 per unit mass.
fn transverse_inertia(mom: &[f64; 4], rho: f64, cg: f64) -> f64 {
    rho * (mom[3] / 4.0 + mom[2] - 2.0 * cg * mom[1] + cg * cg * mom[0])
}

impl Projectile {
    /// Builds a projectile from a spec. Length from mass and density when only the mass is given;
    /// mass from length and density when only the length is given; with neither, the length of
    /// the paper's 80 g steel projectile of this nose and the mass of this material at that length.
    pub fn new(spec: &ProjectileSpec) -> Result<Projectile, ModelError> {
        spec.nose.validate()?;
        let d = spec.diameter_m;
        if !(d.is_finite() && d > 0.0) {
            return Err(ModelError::Domain(format!(
                "diameter {d} m: expected a finite value > 0"
            )));
        }
        if let Some(m) = spec.mass_kg {
            if !(m.is_finite() && m > 0.0) {
                return Err(ModelError::Domain(format!(
                    "mass {m} kg: expected a finite value > 0"
                )));
            }
        }
        let a = d / 2.0;
        let h = spec.nose.length_calibres() * d;
        let shank_area = std::f64::consts::PI * a * a;
        let nose_volume = volume_moments(&spec.nose, a, h)[0];
        let rho = spec.material.density_kg_m3;
        let length_m = match (spec.length_m, spec.mass_kg) {
            (Some(l), _) => l,
            (None, Some(m)) => h + (m / rho - nose_volume) / shank_area,
            (None, None) => {
                h + (PAPER_MASS_KG / STEEL_35CRMNSI.density_kg_m3 - nose_volume) / shank_area
            }
        };
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(ModelError::Domain(format!(
                "length {length_m} m: expected a finite value > 0"
            )));
        }
        if length_m < h * (1.0 + 1e-9) {
            return Err(ModelError::Domain(format!(
                "nose length {:.2} mm is not shorter than the projectile length {:.2} mm \
                 (a lighter or shorter body than its own nose)",
                h * 1e3,
                length_m * 1e3
            )));
        }
        let mom = volume_moments(&spec.nose, a, length_m);
        let volume = mom[0];
        let mass_kg = spec.mass_kg.unwrap_or(rho * volume);
        let rho_eff = mass_kg / volume;
        let cg_geom = mom[1] / volume;
        let cg = spec.cg_from_tip_m.unwrap_or(cg_geom);
        if !(cg.is_finite() && cg > 0.0 && cg < length_m) {
            return Err(ModelError::Domain(format!(
                "centre of mass {cg} m behind the tip: expected inside the body (0, {length_m})"
            )));
        }
        let i_t = transverse_inertia(&mom, rho_eff, cg);
        // Polar inertia: a disc of radius r has r^2 / 2 per unit mass.
        let i_p = rho_eff * mom[3] / 2.0;
        Ok(Projectile {
            nose: spec.nose,
            material: spec.material,
            diameter_m: d,
            length_m,
            nose_length_m: h,
            mass_kg,
            cg_from_tip_m: cg,
            polar_inertia_kg_m2: i_p,
            transverse_inertia_kg_m2: i_t,
        })
    }
}

/// The mass properties of a body shortened by erosion ([`Shortening::at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortenedBody {
    /// Length left, m.
    pub length_m: f64,
    /// Mass left, kg.
    pub mass_kg: f64,
    /// Centre of mass ahead of the original one along the body axis, m (+ toward the nose;
    /// negative: the centre of mass has moved aft).
    pub cg_ahead_of_original_m: f64,
    /// Moment of inertia about a transverse axis through the new centre of mass, kg m^2.
    pub transverse_inertia_kg_m2: f64,
}

/// What the mass properties of an eroded body need, computed once from a [`Projectile`].
///
/// The model of the shortened body (issue 12): Tate's eroding rod loses material at its head,
/// and the nose of this model keeps its shape (the force law erodes mass, not the profile). So
/// an eroded volume dV is taken off the front of the shank, just behind the nose, and the nose
/// moves aft by the eroded length l_e = dV / (pi a^2): the body left is the same nose on a shank
/// l_e shorter, of the same uniform density, from the same tail. With L the original length, h
/// the nose length and s the distance behind the original tip, the body left spans
/// s in [l_e, L]; behind its own tip (s' = s - l_e) it is the original body of length
/// L' = L - l_e. Its volume moments are those of the nose (fixed, by Simpson on the profile)
/// plus the exact cylinder from h to L':
///
///   V' = V_n + A (L' - h),  S1' = S1_n + A (L'^2 - h^2) / 2,  S2' = S2_n + A (L'^3 - h^3) / 3,
///   R' = R_n + A a^2 (L' - h),
///
/// A = pi a^2. Its mass is rho V' (= the mass left, since rho V' = m - rho A l_e), its centre of
/// mass cg' = S1' / V' behind its tip, l_e + cg' behind the original tip, and its transverse
/// inertia about cg' is rho (R' / 4 + S2' - 2 cg' S1' + cg'^2 V') (thin discs, as for the
/// whole body). For a cylinder (flat nose, h = 0) these reduce to m' = m L' / L, the centre of
/// mass l_e / 2 aft of the original one, and I' = m' (3 a^2 + L'^2) / 12.
///
/// A body built with a given centre of mass (`cg_from_tip_m`) keeps its offset from the uniform
/// body's. The eroded length is capped at the shank's length (the nose itself is never eroded in
/// this model; see the domain warning in src/model/validity.rs).
#[derive(Debug, Clone, PartialEq)]
pub struct Shortening {
    nose: [f64; 4],
    a: f64,
    h: f64,
    length_m: f64,
    rho: f64,
    volume_m3: f64,
    cg_from_tip_m: f64,
    cg_offset_m: f64,
}

impl Shortening {
    /// The shortening data of a projectile.
    pub fn new(p: &Projectile) -> Shortening {
        let a = p.diameter_m / 2.0;
        let nose = nose_moments(&p.nose, a);
        let mom = add_shank_moments(nose, a, p.nose_length_m, p.length_m);
        Shortening {
            nose,
            a,
            h: p.nose_length_m,
            length_m: p.length_m,
            rho: p.mass_kg / mom[0],
            volume_m3: mom[0],
            cg_from_tip_m: p.cg_from_tip_m,
            cg_offset_m: p.cg_from_tip_m - mom[1] / mom[0],
        }
    }

    /// Length of shank lost when `mass_fraction_left` of the mass is left, m:
    /// (1 - fraction) V / (pi a^2), capped at the shank's length (0 for a fraction of 1).
    pub fn eroded_length_m(&self, mass_fraction_left: f64) -> f64 {
        let area = std::f64::consts::PI * self.a * self.a;
        ((1.0 - mass_fraction_left) * self.volume_m3 / area).clamp(0.0, self.max_eroded_length_m())
    }

    /// Length of shank whose mass is `mass_kg` at the body's mean density, m (not capped).
    pub fn shank_length_of_mass_m(&self, mass_kg: f64) -> f64 {
        mass_kg / (self.rho * std::f64::consts::PI * self.a * self.a)
    }

    /// The longest shank that can erode, m: the whole shank (L - h).
    pub fn max_eroded_length_m(&self) -> f64 {
        self.length_m - self.h
    }

    /// The body left after `eroded_length_m` of shank has eroded (see the type's documentation).
    pub fn at(&self, eroded_length_m: f64) -> ShortenedBody {
        let le = eroded_length_m.clamp(0.0, self.max_eroded_length_m());
        let length_m = self.length_m - le;
        let mom = add_shank_moments(self.nose, self.a, self.h, length_m);
        let cg = mom[1] / mom[0] + self.cg_offset_m;
        ShortenedBody {
            length_m,
            mass_kg: self.rho * mom[0],
            cg_ahead_of_original_m: self.cg_from_tip_m - (le + cg),
            transverse_inertia_kg_m2: transverse_inertia(&mom, self.rho, cg),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_projectile_is_about_thirteen_calibres() {
        // 80 g of steel at 7850 kg/m^3 is 1.019e-5 m^3; over pi*(5 mm)^2 that is 129.7 mm of
        // cylinder, so a flat-nosed body is 129.7 mm long.
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
        assert!((p.length_m - 0.1297).abs() < 2e-4, "{}", p.length_m);
        assert!((p.mass_kg - 0.080).abs() < 1e-9);
        assert!((p.cg_from_tip_m - p.length_m / 2.0).abs() < 1e-9);
    }

    #[test]
    fn cylinder_inertia_matches_textbook() {
        // Solid cylinder: I_t = m (3 a^2 + L^2) / 12, I_p = m a^2 / 2.
        let spec = ProjectileSpec {
            length_m: Some(0.1),
            mass_kg: Some(0.5),
            ..ProjectileSpec::paper(Nose::Flat)
        };
        let p = Projectile::new(&spec).unwrap();
        let a: f64 = 0.005;
        let it = 0.5 * (3.0 * a * a + 0.01) / 12.0;
        assert!((p.transverse_inertia_kg_m2 / it - 1.0).abs() < 1e-9);
        assert!((p.polar_inertia_kg_m2 / (0.5 * a * a / 2.0) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_shortened_body_with_no_erosion_is_the_body_bit_for_bit() {
        for nose in [Nose::Flat, Nose::Hemispherical, Nose::Ogive { crh: 3.0 }] {
            let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
            let sh = Shortening::new(&p);
            let b = sh.at(0.0);
            assert_eq!(sh.eroded_length_m(1.0), 0.0);
            assert_eq!(b.length_m.to_bits(), p.length_m.to_bits());
            assert_eq!(b.mass_kg.to_bits(), p.mass_kg.to_bits());
            assert_eq!(b.cg_ahead_of_original_m, 0.0);
            assert_eq!(
                b.transverse_inertia_kg_m2.to_bits(),
                p.transverse_inertia_kg_m2.to_bits()
            );
        }
    }

    #[test]
    fn a_shortened_cylinder_by_hand() {
        // Flat nose: a solid cylinder of radius a = 5 mm, L = 129.7 mm, m = 80 g. With
        // l_e = 20 mm eroded off its front: L' = L - l_e, m' = m L' / L, the centre of mass at
        // L' / 2 behind the new tip, i.e. l_e + L' / 2 = L / 2 + l_e / 2 behind the old one:
        // l_e / 2 = 10 mm aft. I' = m' (3 a^2 + L'^2) / 12 about it.
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
        let sh = Shortening::new(&p);
        let (a, l, m, le) = (0.005, p.length_m, p.mass_kg, 0.020);
        let b = sh.at(le);
        let (l1, m1) = (l - le, m * (l - le) / l);
        assert!((b.length_m - l1).abs() < 1e-15);
        assert!((b.mass_kg / m1 - 1.0).abs() < 1e-12, "{b:?}");
        assert!((b.cg_ahead_of_original_m + le / 2.0).abs() < 1e-12, "{b:?}");
        let it = m1 * (3.0 * a * a + l1 * l1) / 12.0;
        assert!(
            (b.transverse_inertia_kg_m2 / it - 1.0).abs() < 1e-9,
            "{b:?}"
        );
        // The eroded length of a mass fraction: 10 % of the mass is 10 % of the length.
        assert!((sh.eroded_length_m(0.9) - 0.1 * l).abs() < 1e-12);
        // Capped at the whole shank.
        assert_eq!(sh.eroded_length_m(-1.0), sh.max_eroded_length_m());
    }

    #[test]
    fn a_shortened_hemispherical_body_by_hand() {
        // Hemispherical nose of radius a on a shank: volume moments about the tip are those of
        // a hemisphere (V_n = 2/3 pi a^3, S1_n = int_0^a pi (2 a s - s^2) s ds = 5/12 pi a^4)
        // plus a cylinder from a to L'. Its centre of mass from the tip is S1 / V. Check the
        // shift of the centre of mass and the mass against that, at l_e = 3 calibres.
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Hemispherical)).unwrap();
        let sh = Shortening::new(&p);
        let (a, le) = (0.005_f64, 0.030);
        let pi = std::f64::consts::PI;
        let cg = |l: f64| {
            let v = 2.0 / 3.0 * pi * a.powi(3) + pi * a * a * (l - a);
            let s1 = 5.0 / 12.0 * pi * a.powi(4) + pi * a * a * (l * l - a * a) / 2.0;
            (v, s1 / v)
        };
        let (v0, cg0) = cg(p.length_m);
        let (v1, cg1) = cg(p.length_m - le);
        let b = sh.at(le);
        assert!(
            (b.mass_kg / (p.mass_kg * v1 / v0) - 1.0).abs() < 1e-8,
            "{b:?}"
        );
        let ahead = cg0 - (le + cg1);
        assert!(
            (b.cg_ahead_of_original_m - ahead).abs() < 1e-8,
            "{b:?} vs {ahead}"
        );
        assert!(b.transverse_inertia_kg_m2 < p.transverse_inertia_kg_m2);
    }

    #[test]
    fn hemisphere_volume_and_ogive_length() {
        // A hemisphere of radius a has volume 2/3 pi a^3; nose length of an ogive is d sqrt(psi - 1/4).
        let a: f64 = 0.005;
        let v = volume_moments(&Nose::Hemispherical, a, a)[0];
        assert!((v / (2.0 / 3.0 * std::f64::consts::PI * a.powi(3)) - 1.0).abs() < 1e-6);
        let o = Nose::Ogive { crh: 3.0 };
        assert!((o.length_calibres() - 2.75f64.sqrt()).abs() < 1e-12);
        assert!((o.radius_at(o.length_calibres() * 2.0 * a, a) - a).abs() < 1e-12);
        assert!(o.radius_at(0.0, a).abs() < 1e-12);
    }

    #[test]
    fn domain_errors() {
        let long_cone = ProjectileSpec {
            length_m: Some(0.01),
            ..ProjectileSpec::paper(Nose::Conical {
                length_calibres: 3.0,
            })
        };
        assert!(Projectile::new(&long_cone).is_err());
        let neg = ProjectileSpec {
            mass_kg: Some(-1.0),
            ..ProjectileSpec::paper(Nose::Flat)
        };
        assert!(Projectile::new(&neg).is_err());
        assert!(Nose::from_name("spike").is_err());
        assert!(Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 0.3 })).is_err());
    }
}
