//! Regression tests, one file per bug, each opening with the story of the bug it pins: what
//! went wrong, how it showed, what the fix is. Named after the bug, not the fix.

mod log_space_bound_ulp;
mod stale_cache_key;
mod viscous_cushion;
mod zero_margin_pinned_v_max;
mod zero_tolerance_bisection;
