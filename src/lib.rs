//! `ricochet`: plan and analyse firing tests of projectiles against concrete.
//!
//! The crate is one pipeline, one module per stage:
//!
//! 1. [`design`] builds and verifies orthogonal arrays and turns factors and levels into run sheets;
//! 2. [`model`] runs a design row through a rigid-projectile model of oblique penetration;
//! 3. [`data`] reads measured gun-test logs (foil-screen timers, shot outcomes) with polars;
//! 4. [`stats`] analyses responses: range (K/R), ANOVA, signal-to-noise ratios, regression;
//! 5. [`plot`] and [`report`] show the result as SVG, HTML, Markdown, JSON and CSV;
//! 6. [`cmd`] is the thin command-line layer over all of them.
//!
//! A stage knows the stages before it, never those after it.

pub mod cmd;
pub mod data;
pub mod design;
pub mod io;
pub mod model;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod report;
pub mod stats;
pub mod study;
pub mod sweep;
pub mod table;
