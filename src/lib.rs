//! `ricochet`: plan and analyse firing tests of projectiles against concrete.
//!
//! The crate is one pipeline, one module per stage:
//!
//! 1. [`design`] builds and verifies orthogonal arrays and turns factors and levels into run sheets;
//! 2. [`model`] runs a design row through a rigid-projectile model of oblique penetration;
//! 3. [`data`] reads measured gun-test logs (foil-screen timers, shot outcomes) with polars;
//! 4. [`stats`] analyses responses: range (K/R), ANOVA, signal-to-noise ratios, regression;
//! 5. [`plan`] designs sequential critical-angle tests and the range day's run sheets;
//! 6. [`plot`] and [`report`] show the result as SVG, HTML, Markdown, JSON and CSV;
//! 7. [`study`] joins the stages for one study file: design, responses, analysis, report;
//! 8. [`cmd`] is the thin command-line layer over all of them.
//!
//! Beside the stages: [`table`] reads CSV and Parquet with line numbers, [`mod@format`] holds the
//! output primitives (CSV quoting, escaping, numbers for reading), [`io`] writes files atomically,
//! [`error`] tells input errors from internal failures by type, [`progress`] draws progress bars,
//! [`mod@sum`] holds the compensated sum every stage adds with.
//!
//! A stage knows the stages before it, never those after it.
//!
//! ```
//! // The paper's L9 array, verified: 9 runs of four 3-level factors, strength 2.
//! let l9 = ricochet::design::catalogue::get("L9").unwrap();
//! assert_eq!((l9.runs(), l9.columns()), (9, 4));
//! ```

#![warn(missing_docs)]

pub mod cmd;
pub mod data;
pub mod design;
pub mod error;
pub mod format;
pub mod io;
pub mod model;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod report;
pub mod stats;
pub mod study;
pub mod sum;
pub mod sweep;
pub mod table;
