//! Cell list against the O(N²) search.

use coldspray::sph::neighbours::Neighbours;
use coldspray::sph::tensor::Vec2;

/// A deterministic pseudo-random sequence in [0, 1) (64-bit LCG, Knuth's constants).
fn lcg(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Scattered points in two bodies: identical pair lists.
#[test]
fn cell_list_equals_brute_force_on_scattered_points() {
    let mut s = 42;
    let x: Vec<Vec2> = (0..1500).map(|_| Vec2::new(lcg(&mut s) * 40.0, lcg(&mut s) * 25.0)).collect();
    let body: Vec<u32> = (0..x.len()).map(|i| (i % 3 == 0) as u32).collect();
    let fast = Neighbours::build(&x, &body, 1.7);
    let slow = Neighbours::brute_force(&x, &body, 1.7);
    assert_eq!(fast.same, slow.same);
    assert_eq!(fast.cross, slow.cross);
    assert!(fast.same.len() > 10_000 && fast.cross.len() > 5_000, "the test must exercise both lists");
}

/// A lattice of spacing 0.5 searched at radius exactly 1.0: pairs two spacings apart on an axis
/// lie exactly on the support radius (exact in binary) and must be included.
#[test]
fn pairs_at_exactly_the_support_radius_are_included() {
    let mut x = Vec::new();
    for j in 0..12 {
        for i in 0..12 {
            x.push(Vec2::new(i as f64 * 0.5, j as f64 * 0.5));
        }
    }
    let body = vec![0u32; x.len()];
    let fast = Neighbours::build(&x, &body, 1.0);
    let slow = Neighbours::brute_force(&x, &body, 1.0);
    assert_eq!(fast.same, slow.same);
    // An interior particle has 12 neighbours within r ≤ 2Δp: 4 + 4 + 4 at Δp, √2 Δp and 2Δp.
    let i = 5 * 12 + 5;
    assert_eq!(fast.same.range(i).len(), 12);
    let at_radius =
        fast.same.range(i).filter(|&k| ((x[i] - x[fast.same.j()[k] as usize]).norm() - 1.0).abs() == 0.0).count();
    assert_eq!(at_radius, 4);
}
