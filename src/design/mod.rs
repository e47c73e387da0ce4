//! The orthogonal-array engine: Galois fields, constructions, the named catalogue, properties
//! (strength, balance, GWLP, D-efficiency), interaction tables, automatic choice and column
//! assignment, and run sheets. It knows nothing of the later stages.
//!
//! Public API in brief:
//! - [`OrthogonalArray`]: runs x columns of 0-based level indices (`runs()`, `columns()`,
//!   `levels()`, `level(row, col)`, `to_csv()` with 1-based levels).
//! - [`catalogue::get`]`(name) -> Option<OrthogonalArray>` (forgiving: `L18`, `l18`,
//!   `L18(2^1 3^7)`), [`catalogue::list`]`()` with name, runs, levels and strength of each entry.
//! - [`construct`]: `RaoHamming`, `Bose`, `Bush`, `Hadamard`, `PlackettBurman`,
//!   `AddelmanKempthorne`, `ExpansiveReplacement`, `FourLevelGrouping`, `DifferenceScheme`, all
//!   behind [`construct::Construction`] whose `build()` verifies the result.
//! - [`properties::properties`]`(&array)` and [`gwlp::gwlp`], [`gwlp::strength`].
//! - [`interaction::table`]`(&array)`: which columns carry the interaction of two columns.
//! - [`assign::plan`]`(&factors, &interactions) -> Result<Assignment, DesignError>`: the smallest
//!   array that fits, the column of each factor and the error columns.
//! - [`assign::plan_with`]: the same with an override (`--array NAME|full|auto`) and the list of
//!   designs that fit (runs, balance, D-efficiency); [`candidates`] holds the arrays, fractions
//!   and D-optimal designs it weighs.
//! - [`runsheet::RunSheet::build`]: real values, replicates, blocks and a seeded random order.
//! - [`fractional`]: regular 2^(k-p) fractions, minimum aberration, aliases, blocks, fold-over.
//! - [`rsm`]: central composite and Box-Behnken designs, the second-order fit and its
//!   stationary point. [`dsd`]: definitive screening designs. [`optimal`]: D-/I-optimal exact
//!   designs from a candidate set with exclusions. [`power`]: power of a two-level contrast.
//!
//! ```
//! use ricochet::design::{assign, catalogue, runsheet};
//! let l9 = catalogue::get("L9").unwrap();
//! assert_eq!((l9.runs(), l9.columns()), (9, 4));
//! let factors = vec![
//!     assign::Factor::new("nose", &["flat", "ogive", "conical"]),
//!     assign::Factor::new("velocity_m_s", &["800", "900", "1000"]),
//! ];
//! let plan = assign::plan(&factors, &[]).unwrap();
//! assert_eq!(plan.array.name(), "L9(3^4)");
//! let sheet = runsheet::RunSheet::build(&plan, &runsheet::Options { replicates: 2, blocks: 1, seed: 7 }).unwrap();
//! assert_eq!(sheet.rows.len(), 18);
//! ```

pub mod array;
pub mod assign;
pub mod candidates;
pub mod catalogue;
pub mod construct;
pub mod csv;
pub mod dsd;
pub mod fold;
pub mod fractional;
pub mod galois;
pub mod gwlp;
pub mod interaction;
pub mod matrix;
pub mod optimal;
pub mod power;
pub mod properties;
pub mod rsm;
pub mod runsheet;

pub use array::OrthogonalArray;

/// Errors of the design engine.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// A field order that is not a prime power.
    #[error("{0} is not a prime power, expected q = p^n (2, 3, 4, 5, 7, 8, 9, 11, ...)")]
    NotPrimePower(usize),
    /// A prime power beyond the tabulated fields.
    #[error("GF({0}) is not available, expected a prime power q <= 32 (or 49, 81, 121, 169, ...)")]
    FieldTooLarge(usize),
    /// Data that do not form an array.
    #[error("array {name}: {detail}")]
    Shape {
        /// Array name.
        name: String,
        /// What was wrong.
        detail: String,
    },
    /// A construction asked for parameters it does not cover.
    #[error("{construction}: {detail}")]
    Parameters {
        /// The construction.
        construction: String,
        /// What is not covered and what is.
        detail: String,
    },
    /// A construction produced an array below its promised strength (a bug, reported not hidden).
    #[error("construction {name} produced strength {got}, expected {expected}")]
    Verification {
        /// Array name.
        name: String,
        /// Promised strength.
        expected: usize,
        /// Measured strength.
        got: usize,
    },
    /// A malformed array file.
    #[error("{file}{}: {detail}", if *line == 0 { String::new() } else { format!(":{line}") })]
    Parse {
        /// The file.
        file: String,
        /// 1-based line number (0 for the whole file).
        line: usize,
        /// What was wrong and what was expected.
        detail: String,
    },
    /// A factor or interaction specification that cannot be used.
    #[error("{0}")]
    Spec(String),
    /// No array in reach fits the factors and interactions.
    #[error("{0}")]
    NoFit(String),
}
#[cfg(test)]
mod reference_tests;
