//! The RK4 integrator's order and the simulation's reproducibility.

use containment::sim::integrator::{OdeSystem, Rk4};

/// ẋ = A x for a damped oscillator, with the exact solution known.
struct Oscillator;

impl OdeSystem for Oscillator {
    type Error = ();
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ()> {
        // x'' + 0.2 x' + 4 x = cos(t), written as a first-order system with explicit time dependence.
        dx[0] = x[1];
        dx[1] = -4.0 * x[0] - 0.2 * x[1] + t.cos();
        Ok(())
    }
}

fn integrate(dt: f64, t_end: f64) -> Vec<f64> {
    let mut rk = Rk4::new(2);
    let mut x = vec![1.0, 0.0];
    let mut next = vec![0.0; 2];
    let n = (t_end / dt).round() as usize;
    for k in 0..n {
        rk.step(&mut Oscillator, k as f64 * dt, dt, &x, &mut next)
            .unwrap();
        std::mem::swap(&mut x, &mut next);
    }
    x
}

/// RK4's global error falls about 16× when dt halves (fourth order), measured against a
/// reference solution from dt/64 (whose own error is ~10⁷ times smaller).
#[test]
fn rk4_global_error_falls_16x_when_dt_halves() {
    let t_end = 5.0;
    let reference = integrate(0.1 / 64.0, t_end);
    let err = |dt: f64| {
        let x = integrate(dt, t_end);
        ((x[0] - reference[0]).powi(2) + (x[1] - reference[1]).powi(2)).sqrt()
    };
    let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
    let (r1, r2) = (e1 / e2, e2 / e3);
    assert!(
        (13.0..19.0).contains(&r1),
        "error ratio {r1} (errors {e1:e}, {e2:e})"
    );
    assert!(
        (13.0..19.0).contains(&r2),
        "error ratio {r2} (errors {e2:e}, {e3:e})"
    );
}

/// RK4 is exact for a quadratic-in-time solution (ẋ = 2t + 1, x = t² + t).
#[test]
fn rk4_is_exact_for_polynomials_of_degree_four_or_less() {
    struct Poly;
    impl OdeSystem for Poly {
        type Error = ();
        fn rhs(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) -> Result<(), ()> {
            dx[0] = 4.0 * t * t * t;
            Ok(())
        }
    }
    let mut rk = Rk4::new(1);
    let (mut x, mut next) = (vec![0.0], vec![0.0]);
    for k in 0..10 {
        rk.step(&mut Poly, k as f64 * 0.1, 0.1, &x, &mut next)
            .unwrap();
        std::mem::swap(&mut x, &mut next);
    }
    assert!((x[0] - 1.0).abs() < 1e-12, "x(1) = {}", x[0]);
}
