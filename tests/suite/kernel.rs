//! Kernel: the 2D normalisation and the discrete moments on a regular lattice.

use coldspray::sph::kernel::CubicSpline;
use coldspray::sph::tensor::{Mat2, Vec2};

/// ∫ W dA = 1 with the 2D constant 10/(7π h²), by a fine radial quadrature (midpoint rule on
/// 200 000 rings: error far below 1e-9).
#[test]
fn kernel_integrates_to_one_in_2d() {
    let k = CubicSpline::new(1.7e-6);
    let n = 200_000;
    let dr = k.support() / n as f64;
    let integral: f64 = (0..n)
        .map(|i| {
            let r = (i as f64 + 0.5) * dr;
            2.0 * std::f64::consts::PI * r * k.w(r) * dr
        })
        .sum();
    assert!((integral - 1.0).abs() < 1e-9, "∫W dA = {integral}");
}

/// dW/dr is the derivative of W (central differences, relative error < 1e-6 away from the
/// joints at q = 1, 2).
#[test]
fn kernel_gradient_is_derivative() {
    let k = CubicSpline::new(1.0);
    for &r in &[0.1, 0.5, 0.9, 1.2, 1.5, 1.9] {
        let d = 1e-6;
        let fd = (k.w(r + d) - k.w(r - d)) / (2.0 * d);
        assert!((fd - k.dw_dr(r)).abs() < 1e-6 * k.dw_dr(r).abs().max(1e-3), "r = {r}: {fd} vs {}", k.dw_dr(r));
    }
    assert_eq!(k.w(2.0), 0.0);
    assert_eq!(k.dw_dr(2.0), 0.0);
}

/// On an unbounded square lattice (particle volume Δp²), Σ V W = 1, Σ V ∇W = 0 and
/// Σ V (x_j − x_i) ⊗ ∇W = I. The gradient sum vanishes to round-off by symmetry. The other two hold
/// only up to the lattice quadrature error of the cubic spline, measured here at h/Δp = 1.3, 1.5,
/// 2.0 as −5.3e-5, 3.4e-3, −4.2e-5 (Σ V W) and 1.05e-2, 6.7e-3, −9.0e-4 (first moment). The bounds
/// (0.5 % and 1.5 %) guard those levels; the ~1 % first-moment error at the default h/Δp is why
/// the velocity gradient is corrected by B⁻¹ (exact for linear fields, tested below).
#[test]
fn kernel_moments_on_a_lattice() {
    let dp = 1.0e-6;
    for h_over_dp in [1.3, 1.5, 2.0] {
        let k = CubicSpline::new(h_over_dp * dp);
        let (mut sum_w, mut sum_g, mut moment) = (0.0, Vec2::zeros(), Mat2::zeros());
        let vol = dp * dp;
        for j in -5i32..=5 {
            for i in -5i32..=5 {
                let x_j = Vec2::new(i as f64 * dp, j as f64 * dp);
                let r_ij = -x_j; // x_i = 0
                let (w, g) = k.w_and_grad(&r_ij);
                sum_w += vol * w;
                sum_g += g * vol;
                moment += (x_j * vol) * g.transpose();
            }
        }
        eprintln!("h/Δp = {h_over_dp}: Σ V W − 1 = {:.3e}, Σ V x ⊗ ∇W − I = {:.3e}", sum_w - 1.0, moment[(0, 0)] - 1.0);
        assert!((sum_w - 1.0).abs() < 5e-3, "h/Δp = {h_over_dp}: Σ V W = {sum_w}");
        assert!(sum_g.norm() * dp < 1e-12, "Σ V ∇W = {sum_g}");
        let err = (moment - Mat2::identity()).abs().max();
        assert!(err < 1.5e-2, "h/Δp = {h_over_dp}: Σ V x ⊗ ∇W = {moment}");
    }
}

/// The corrected velocity gradient is exact for a linear velocity field, inside a body and at its
/// free surfaces and corners, where the kernel support is cut (to 1e-9 relative).
#[test]
fn corrected_velocity_gradient_is_exact_for_linear_fields() {
    use coldspray::sph::neighbours::{Neighbours, PairKernel};
    use coldspray::sph::terms::velocity_gradient;
    let dp = 1e-6;
    let k = CubicSpline::new(1.3 * dp);
    let mut x = Vec::new();
    for j in 0..12 {
        for i in 0..15 {
            x.push(Vec2::new(i as f64 * dp, j as f64 * dp));
        }
    }
    let g = Mat2::new(3.0e5, -1.0e5, 2.0e5, 0.5e5);
    let v: Vec<Vec2> = x.iter().map(|x| g * x + Vec2::new(10.0, -3.0)).collect();
    let body = vec![0u32; x.len()];
    let nbrs = Neighbours::build(&x, &body, k.support());
    let mut kern = PairKernel::default();
    kern.compute(&nbrs.same, &x, &k);
    let volume = vec![dp * dp; x.len()];
    let mut l = vec![Mat2::zeros(); x.len()];
    let mut b_inv = vec![Mat2::identity(); l.len()];
    velocity_gradient::compute(
        &coldspray::sph::terms::hoop::Flat,
        &nbrs.same,
        &kern,
        &x,
        &v,
        &volume,
        None,
        &mut l,
        &mut b_inv,
    );
    for (i, l_i) in l.iter().enumerate() {
        let err = (l_i - g).abs().max() / g.abs().max();
        assert!(err < 1e-9, "particle {i} at {:?}: L = {l_i}", x[i]);
    }
}

/// The kernel-averaged pressure (Shepard) of the surface impulse gives back a uniform pressure to
/// round-off everywhere, free surfaces and corners included, and a linear one exactly at interior
/// particles of a regular lattice (symmetric support), while a pressure that alternates from one
/// particle to the next (the pattern of a stair-stepped contact) is flattened to within 15 % of
/// its mean in the interior.
#[test]
fn kernel_averaged_pressure_keeps_uniform_and_linear_fields_and_flattens_an_alternating_one() {
    use coldspray::sph::neighbours::{Neighbours, PairKernel};
    use coldspray::sph::terms::smoothed_pressure;
    let dp = 1e-6;
    let k = CubicSpline::new(1.3 * dp);
    let (nx, ny) = (15, 12);
    let x: Vec<Vec2> = (0..ny).flat_map(|j| (0..nx).map(move |i| Vec2::new(i as f64 * dp, j as f64 * dp))).collect();
    let nbrs = Neighbours::build(&x, &vec![0u32; x.len()], k.support());
    let mut kern = PairKernel::default();
    kern.compute(&nbrs.same, &x, &k);
    let (m, rho) = (vec![2700.0 * dp * dp; x.len()], vec![2700.0; x.len()]);
    let smooth = |p: &[f64]| {
        let mut out = vec![0.0; p.len()];
        smoothed_pressure::compute(&nbrs.same, &kern, p, &m, &rho, k.w(0.0), &mut out);
        out
    };
    let uniform = smooth(&vec![2e9; x.len()]);
    assert!(uniform.iter().all(|p| (p / 2e9 - 1.0).abs() < 1e-14), "uniform");
    let interior = |i: usize| (3..nx - 3).contains(&(i % nx)) && (3..ny - 3).contains(&(i / nx));
    let linear: Vec<f64> = x.iter().map(|x| 1e9 + 3e14 * x.x - 1e14 * x.y).collect();
    for (i, p) in smooth(&linear).iter().enumerate().filter(|(i, _)| interior(*i)) {
        assert!((p / linear[i] - 1.0).abs() < 1e-12, "linear at {i}: {p} against {}", linear[i]);
    }
    let alternating: Vec<f64> = (0..x.len()).map(|i| if (i % nx + i / nx) % 2 == 0 { 3e9 } else { 0.0 }).collect();
    for (i, p) in smooth(&alternating).iter().enumerate().filter(|(i, _)| interior(*i)) {
        assert!((p / 1.5e9 - 1.0).abs() < 0.15, "alternating at {i}: {p}");
    }
}
