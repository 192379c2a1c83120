//! A secant estimate of the part of the projected cost's Hessian that the
//! Gauss–Newton matrix `JᵀMJ` leaves out (the residual-weighted second
//! derivatives), for a site whose linearisation mispredicts its steps.
//!
//! Along a combination the shared surface nearly absorbs (the boresight
//! heading with the yaw misalignment on a reciprocal pair), what is left of
//! `JᵀMJ` is small, and the left-out terms, weighted by the residuals, are
//! no longer small beside it: measured along such steps the cost curved
//! by 0.4 of what `JᵀMJ` said, and more than it said along roll scale with
//! the sound speed. Gauss–Newton then creeps along the one and zigzags
//! across the other. The update is the structured secant of Dennis, Gay
//! and Welsch (NL2SOL): after a step `s` whose gradient changed by `y`,
//! the left-out part `S` is changed by the least (in the metric `y`
//! defines) that makes `(JᵀMJ + S)·s = y`, after shrinking `S` by what the
//! step says of its size.

/// `S`, u×u row-major, for the unknowns of one refinement.
pub(super) struct SecondOrder {
    unknowns: usize,
    values: Vec<f64>,
}

impl SecondOrder {
    /// No correction for `unknowns` unknowns.
    pub(super) fn new(unknowns: usize) -> Self {
        Self {
            unknowns,
            values: vec![0.0; unknowns * unknowns],
        }
    }

    /// The model's Hessian `JᵀMJ + S`.
    pub(super) fn model(&self, reduced_jtj: &[f64]) -> Vec<f64> {
        reduced_jtj.iter().zip(&self.values).map(|(a, s)| a + s).collect()
    }

    /// The update after the step `step`, with `rhs_before` and `rhs_after`
    /// the linearisations' right-hand sides before and after it (the
    /// gradient of half the cost is `−rhs`) and `reduced_jtj` the one after.
    /// Left as it is when the gradient's change does not curve upwards
    /// along the step.
    pub(super) fn update(&mut self, step: &[f64], rhs_before: &[f64], rhs_after: &[f64], reduced_jtj: &[f64]) {
        let u = self.unknowns;
        let times =
            |m: &[f64], v: &[f64]| -> Vec<f64> { (0..u).map(|i| (0..u).map(|j| m[i * u + j] * v[j]).sum()).collect() };
        let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
        let y: Vec<f64> = (0..u).map(|i| rhs_before[i] - rhs_after[i]).collect();
        let ys = dot(&y, step);
        if !(ys > 0.0) {
            return;
        }
        let a_s = times(reduced_jtj, step);
        // What the new Gauss–Newton matrix does not explain of the change.
        let y_left: Vec<f64> = (0..u).map(|i| y[i] - a_s[i]).collect();
        let s_s = times(&self.values, step);
        let ss = dot(step, &s_s);
        let shrink = if ss.abs() > 0.0 {
            (dot(step, &y_left).abs() / ss.abs()).min(1.0)
        } else {
            1.0
        };
        for v in &mut self.values {
            *v *= shrink;
        }
        let miss: Vec<f64> = (0..u).map(|i| y_left[i] - shrink * s_s[i]).collect();
        let ms = dot(&miss, step);
        for i in 0..u {
            for j in 0..u {
                self.values[i * u + j] += (miss[i] * y[j] + y[i] * miss[j]) / ys - ms * y[i] * y[j] / (ys * ys);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::SecondOrder;

    #[test]
    fn after_an_update_the_model_reproduces_the_gradients_change_along_the_step() {
        // A quadratic with Hessian H = A + T: the secant condition holds
        // exactly after one update, whatever S was before.
        let a = [4.0, 1.0, 1.0, 3.0];
        let t = [-1.5, 0.5, 0.5, 2.0];
        let h: Vec<f64> = a.iter().zip(&t).map(|(x, y)| x + y).collect();
        let mut s = SecondOrder::new(2);
        s.values = vec![0.3, -0.2, -0.2, 0.1];
        let step = [0.7, -0.4];
        let rhs_before = [1.0, 2.0];
        // rhs = −gradient, so it falls by H·s.
        let hs = [h[0] * step[0] + h[1] * step[1], h[2] * step[0] + h[3] * step[1]];
        let rhs_after = [rhs_before[0] - hs[0], rhs_before[1] - hs[1]];
        s.update(&step, &rhs_before, &rhs_after, &a);
        let m = s.model(&a);
        let ms = [m[0] * step[0] + m[1] * step[1], m[2] * step[0] + m[3] * step[1]];
        assert!(
            (ms[0] - hs[0]).abs() < 1e-12 && (ms[1] - hs[1]).abs() < 1e-12,
            "{ms:?} {hs:?}"
        );
        assert!((m[1] - m[2]).abs() < 1e-12, "symmetric");
    }

    #[test]
    fn a_change_that_does_not_curve_upwards_leaves_it_alone() {
        let mut s = SecondOrder::new(1);
        s.update(&[1.0], &[0.0], &[1.0], &[2.0]);
        assert_eq!(s.model(&[2.0]), vec![2.0]);
    }
}
