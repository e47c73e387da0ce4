//! Constructions of orthogonal arrays, each a type behind [`Construction`]. Every `build` checks
//! the strength it promises (by the exact GWLP test of [`crate::design::gwlp::strength`]) before
//! returning, so a construction never hands out an array that is not what its name says.

mod addelman;
mod difference;
pub(crate) mod hadamard;
mod polynomial;
mod replacement;

pub use addelman::AddelmanKempthorne;
pub use difference::{DifferenceScheme, MixedSpec};
pub use hadamard::{supported_orders, Hadamard, HadamardMethod, PlackettBurman};
pub use polynomial::{Bose, Bush, RaoHamming};
pub use replacement::{max_four_level, ExpansiveReplacement, FourLevelGrouping};

use super::{array::OrthogonalArray, gwlp, DesignError};

/// A construction of an orthogonal array.
pub trait Construction {
    /// The name of the array it produces, for example `OA(81, 3^40, 2)`.
    fn name(&self) -> String;
    /// The strength the construction guarantees.
    fn strength(&self) -> usize;
    /// Builds the array without checking it.
    fn generate(&self) -> Result<OrthogonalArray, DesignError>;
    /// Builds the array and checks that it has the promised strength (capped at the number of
    /// columns: a one-column array such as Hadamard N = 2 has strength 1 at most).
    fn build(&self) -> Result<OrthogonalArray, DesignError> {
        let a = self.generate()?.with_name(self.name());
        let t = self.strength().min(a.columns());
        verify(a, t)
    }
}

/// Returns the array when it has at least strength `t`, else a [`DesignError::Verification`].
pub fn verify(a: OrthogonalArray, t: usize) -> Result<OrthogonalArray, DesignError> {
    let got = gwlp::strength(&a);
    if got >= t {
        Ok(a)
    } else {
        Err(DesignError::Verification {
            name: a.name().to_string(),
            expected: t,
            got,
        })
    }
}

/// `OA(N, spec, t)` naming used by the constructions (t capped at the number of columns).
pub(crate) fn oa_name(a_runs: usize, levels: &[u8], t: usize) -> String {
    let t = t.min(levels.len());
    let tmp = OrthogonalArray::new("", levels.to_vec(), vec![0; levels.len()])
        .map(|a| a.level_spec())
        .unwrap_or_default();
    format!("OA({a_runs}, {tmp}, {t})")
}
