//! The coldspray test suite: one integration binary, a ladder from unit to validation.
//!
//! Table of contents (tests/suite/):
//! - `kernel`        kernel normalisation and lattice moments
//! - `neighbours`    cell list against brute force, pairs at exactly the support radius
//! - `material`      Mie–Grüneisen reference states and Hugoniot; Johnson–Cook return mapping
//!                   against the closed-form flow curve (hardening, rate, temperature)
//! - `conservation`  two elastic bodies collide: momentum, energy, separation
//! - `waves`         plane-strain longitudinal wave speed
//! - `conduction`    heat conduction against the 1D error-function solution
//! - `scenes`        parsing, overrides, bad input, plan snapshots, what a plan switches off,
//!                   bar-shaped particles and rigid walls
//! - `runs`          Case A smoke, determinism across thread counts, divergence diagnosis,
//!                   every study file runs, the CLI's outputs
//! - `cohesion`      cohesive zone: traction–separation work, pulling bonded blocks apart
//! - `impact`        rebound distance and shape measures on known cases; every shortcut within
//!                   its stated tolerance
//! - `analytic`      A−R reconstruction fitted to the published window; empirical v_cr
//! - `shapes`        profile format and comparison (synthetic profiles); Dykhuizen trends
//! - `reports`       report pages pinned by snapshots
//! - `window_regression`  CI regression on the recorded v_cr and v_max (seed, strong adhesion,
//!                   calibrated)
//! - `integrators`   midpoint and leapfrog: second order in time (inviscid ringing block),
//!                   the leapfrog's invariants and shapes on Case A, its refusal with bonds
//! - `restart`       checkpoint and restart: a paused run continued is bit-identical; refusals
//! - `slurm`         the Slurm executor against the local one on a one-node cluster (same answers,
//!                   resume, resubmission, requeue from a checkpoint); refusals before submitting
//! - `fuzz`          mutated scene files and random overrides: errors, never panics
//! - `converge`      observed order and Richardson estimate on a known power law
//! - `calibration`   parameter recovery (JC A; cohesive σ0), resume from cache, refusals,
//!                   particle swarm, profile targets, continuous window ends, Halton design,
//!                   calibration page snapshot
//! - `stress`        stress grid: every cell closes its energy budget or stops with a diagnosis
//! - `invariants`    energy invariants of every run; restitution ladder; artificial-stress
//!                   insensitivity
//! - `axisymmetric`  RZ: exact rates of a linear field with the hoop strain, uniform pressure in
//!                   equilibrium at the axis, ring masses, axial momentum of ring contact,
//!                   thread-count identity
//! - `regression`    one file per bug, each with its story (log-space bound ulp, stale cache
//!                   key, viscous cushion, zero margin that pinned v_max, zero bisection tolerance)

mod suite;
