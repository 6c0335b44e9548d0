//! coldspray: 2D SPH simulation of a cold-spray powder particle hitting a substrate.
//!
//! Crate map (imports point down only; `ARCHITECTURE.md` has the data flow and where to add
//! things):
//! - [`cli`]: the command-line tool: clap schema, dispatch, one file per command family, one
//!   error type mapped to exit codes. Runs studies, hands their results to `report`.
//! - [`calibrate`]: fits scene values to targets with argmin (cached, resumable).
//! - [`report`]: turns results into `reports/`: Markdown pages, plotters figures, polars tables.
//!   Runs no simulation.
//! - [`study`]: what is done with simulations: one judged impact, the window search, Case A,
//!   convergence ladders, trends, stress grid, shortcuts, benchmarks, observables, references.
//! - [`analytic`]: closed-form models (A−R energy balance, empirical critical velocities).
//! - [`output`]: what a run writes: `summary.json`, the time-history CSV, VTK snapshots.
//! - [`scene`]: scene files (TOML) as written, the parameter table, `--set` overrides, materials
//!   from `reference-data/`, geometry, and resolution into a [`scene::Study`] (a [`sph::Plan`]
//!   and every study section, typed).
//! - [`sph`]: the solver. Knows nothing of files or studies.

pub mod analytic;
pub mod calibrate;
pub mod cli;
pub mod output;
pub mod report;
pub mod scene;
pub mod sph;
pub mod study;
