//! Exact decimal input: a number read from its text as an integer mantissa and a power of ten,
//! and centring on an exact reference value before anything becomes floating point.
//!
//! Why: NIST SmLs07-09 hold values such as `1000000000000.4` whose spread is in the 13th digit.
//! Parsed straight to f64 they keep about 4 digits of that spread; parsed exactly, centred on the
//! first value in integer arithmetic and only then converted, every datum is correct to the last
//! bit and the analysis keeps 13 or more digits.

use super::dd::Dd;

/// A decimal number `mantissa * 10^exponent`, exactly as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimal {
    /// The digits as an integer, with the sign.
    pub mantissa: i128,
    /// The power of ten.
    pub exponent: i32,
}

/// Most significant digits an i128 mantissa holds without overflow.
const MAX_DIGITS: usize = 37;

/// Powers of ten that are exact in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

impl Decimal {
    /// Parses `-12.5`, `+3`, `.5`, `1e-3`, `0.33E-02` (also Fortran `D` exponents); `None` for
    /// anything else (including NaN and infinities, and more than 37 significant digits).
    pub fn parse(text: &str) -> Option<Decimal> {
        let s = text.trim().as_bytes();
        let mut i = 0;
        let mut negative = false;
        if i < s.len() && (s[i] == b'+' || s[i] == b'-') {
            negative = s[i] == b'-';
            i += 1;
        }
        let mut mantissa: i128 = 0;
        let mut digits = 0usize;
        let mut any_digit = false;
        let mut exponent: i32 = 0;
        let mut seen_point = false;
        while i < s.len() {
            let c = s[i];
            if c.is_ascii_digit() {
                any_digit = true;
                if digits > 0 || c != b'0' {
                    digits += 1;
                    if digits > MAX_DIGITS {
                        return None;
                    }
                }
                mantissa = mantissa * 10 + i128::from(c - b'0');
                if seen_point {
                    exponent -= 1;
                }
            } else if c == b'.' && !seen_point {
                seen_point = true;
            } else {
                break;
            }
            i += 1;
        }
        if !any_digit {
            return None;
        }
        if i < s.len() {
            if !matches!(s[i], b'e' | b'E' | b'd' | b'D') {
                return None;
            }
            i += 1;
            let rest = std::str::from_utf8(&s[i..]).ok()?;
            if rest.is_empty() {
                return None;
            }
            let e: i32 = rest.parse().ok()?;
            exponent = exponent.checked_add(e)?;
        }
        Some(Decimal {
            mantissa: if negative { -mantissa } else { mantissa },
            exponent,
        })
    }

    /// The value in double-double (exact for up to 31 digits when the exponent is small).
    pub fn to_dd(self) -> Dd {
        let m = Dd::from_i128(self.mantissa);
        if self.exponent >= 0 {
            m * Dd::pow10(self.exponent as u32)
        } else {
            m / Dd::pow10(self.exponent.unsigned_abs())
        }
    }

    /// The value correctly rounded to f64 when the mantissa has at most 15 digits and
    /// |exponent| <= 22 (one exact operand, one rounding); within 1 ulp otherwise.
    pub fn to_f64(self) -> f64 {
        if self.mantissa.unsigned_abs() < (1u128 << 53) && self.exponent.abs() <= 22 {
            let m = self.mantissa as f64;
            let p = POW10[self.exponent.unsigned_abs() as usize];
            return if self.exponent >= 0 { m * p } else { m / p };
        }
        let v = self.to_dd().to_f64();
        if self.mantissa != 0 && !(v.is_normal()) {
            // Beyond double-double's reach (|exponent| near 300): Rust's correctly rounded
            // parser of the same decimal.
            return format!("{}e{}", self.mantissa, self.exponent)
                .parse()
                .unwrap_or(v);
        }
        v
    }

    /// `self - other` as f64, computed in integer arithmetic at a common exponent when it fits
    /// (then correctly rounded), in double-double otherwise.
    pub fn minus_to_f64(self, other: Decimal) -> f64 {
        let e = self.exponent.min(other.exponent);
        let scale = |d: Decimal| -> Option<i128> {
            let k = u32::try_from(d.exponent - e).ok()?;
            d.mantissa.checked_mul(10i128.checked_pow(k)?)
        };
        if let (Some(a), Some(b)) = (scale(self), scale(other)) {
            if let Some(diff) = a.checked_sub(b) {
                return Decimal {
                    mantissa: diff,
                    exponent: e,
                }
                .to_f64();
            }
        }
        let r = (self.to_dd() - other.to_dd()).to_f64();
        if r.is_finite() && (r == 0.0) == (self == other) {
            return r;
        }
        // Exponents beyond double-double's range: the values differ by many orders of
        // magnitude, so the difference of the correctly rounded values is as good.
        self.to_f64() - other.to_f64()
    }
}

/// Values centred on an exact reference: `value[i] = x[i] - offset` computed before rounding.
#[derive(Debug, Clone)]
pub struct Centred {
    /// The reference value subtracted (the first datum).
    pub offset: Decimal,
    /// The centred values.
    pub values: Vec<f64>,
}

impl Centred {
    /// Centres decimals on the first one (an empty input gives offset 0 and no values).
    pub fn new(xs: &[Decimal]) -> Centred {
        let offset = xs.first().copied().unwrap_or(Decimal {
            mantissa: 0,
            exponent: 0,
        });
        let values = xs.iter().map(|x| x.minus_to_f64(offset)).collect();
        Centred { offset, values }
    }

    /// Wraps values already in f64 (offset 0), for callers without decimal text.
    pub fn from_f64(xs: &[f64]) -> Centred {
        Centred {
            offset: Decimal {
                mantissa: 0,
                exponent: 0,
            },
            values: xs.to_vec(),
        }
    }

    /// Adds the offset back to a centred quantity such as a mean, in double-double, then rounds.
    pub fn restore(&self, centred: f64) -> f64 {
        (self.offset.to_dd() + Dd::from_f64(centred)).to_f64()
    }
}

/// Streaming centring: the first value seen becomes the exact reference for all later ones.
#[derive(Debug, Clone, Copy, Default)]
pub struct Offset {
    reference: Option<Decimal>,
}

impl Offset {
    /// Centres one value (the first call fixes the reference and returns 0).
    #[inline]
    pub fn centre(&mut self, d: Decimal) -> f64 {
        let r = *self.reference.get_or_insert(d);
        self.centre_on(r, d)
    }

    /// Centres one value on a reference fixed earlier (for parallel use); fixes it if unset.
    #[inline]
    pub fn centre_fixed(&self, d: Decimal) -> f64 {
        match self.reference {
            Some(r) => self.centre_on(r, d),
            None => d.to_f64(),
        }
    }

    #[inline]
    fn centre_on(&self, r: Decimal, d: Decimal) -> f64 {
        // Fast path: same exponent (the usual case of a column printed with fixed decimals).
        if d.exponent == r.exponent {
            if let Some(m) = d.mantissa.checked_sub(r.mantissa) {
                return Decimal {
                    mantissa: m,
                    exponent: d.exponent,
                }
                .to_f64();
            }
        }
        d.minus_to_f64(r)
    }

    /// An offset whose reference is `d`.
    pub fn at(d: Decimal) -> Offset {
        Offset { reference: Some(d) }
    }

    /// The reference value in double-double (exact for up to 31 digits; 0 before any value).
    pub fn to_dd(&self) -> Dd {
        self.reference.map(Decimal::to_dd).unwrap_or(Dd::ZERO)
    }

    /// The reference value as f64 (0 before any value).
    pub fn value(&self) -> f64 {
        self.reference.map(Decimal::to_f64).unwrap_or(0.0)
    }

    /// Adds the reference back to a centred quantity, in double-double, then rounds.
    pub fn restore(&self, centred: f64) -> f64 {
        match self.reference {
            Some(r) => (r.to_dd() + Dd::from_f64(centred)).to_f64(),
            None => centred,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_forms_in_strd_files() {
        assert_eq!(
            Decimal::parse("1000000000000.4"),
            Some(Decimal {
                mantissa: 10_000_000_000_004,
                exponent: -1
            })
        );
        assert_eq!(
            Decimal::parse("-0.33E-02"),
            Some(Decimal {
                mantissa: -33,
                exponent: -4
            })
        );
        assert_eq!(Decimal::parse(" 60323 ").map(|d| d.to_f64()), Some(60323.0));
        assert_eq!(Decimal::parse(".5").map(|d| d.to_f64()), Some(0.5));
        for bad in ["", "-", "1.2.3", "abc", "1e", "nan", "inf", "1,5", "12x"] {
            assert_eq!(Decimal::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn centring_keeps_the_thirteenth_digit() {
        // 1000000000000.4 - 1000000000000.3 is 0.1 exactly in decimal; as f64 inputs the
        // difference comes out as 0.10009765625 (the spacing of doubles near 1e12 is 2^-8).
        let a = Decimal::parse("1000000000000.4").unwrap();
        let b = Decimal::parse("1000000000000.3").unwrap();
        assert_eq!(b.minus_to_f64(a), -0.1);
        assert_ne!(1000000000000.3f64 - 1000000000000.4f64, -0.1);
        let c = Centred::new(&[a, b]);
        assert_eq!(c.values, vec![0.0, -0.1]);
        assert_eq!(c.restore(-0.1), 1000000000000.3);
    }
}
