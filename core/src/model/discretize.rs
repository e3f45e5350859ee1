//! Zero-order-hold discretization (docs/design.md §4.1): the exponential of the augmented
//! matrix [[A, B], [0, 0]]·Ts gives [[A_d, B_d], [0, 1]]. The matrix exponential is
//! Higham's (2005) scaling-and-squaring with a degree-13 Padé approximant.

use nalgebra::{DMatrix, Matrix4, SMatrix, Vector4};

use super::longitudinal::{LongitudinalModel, ModelError, continuous};

/// One discretized mode: x⁺ = a x + b u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteModel {
    pub a: Matrix4<f64>,
    pub b: Vector4<f64>,
}

/// Both modes of the longitudinal model sampled at `ts_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteModels {
    pub acc: DiscreteModel,
    pub dec: DiscreteModel,
    pub ts_s: f64,
}

impl DiscreteModels {
    /// Discretizes both modes with a zero-order hold on u = a_ref.
    pub fn from_model(model: &LongitudinalModel, ts_s: f64) -> Result<Self, ModelError> {
        model.validate()?;
        if !(ts_s.is_finite() && ts_s > 0.0) {
            return Err(ModelError::BadPeriod(ts_s));
        }
        let (aa, ba) = continuous(&model.acc);
        let (ad, bd) = continuous(&model.dec);
        let (a_acc, b_acc) = discretize_zoh(&aa, &ba, ts_s);
        let (a_dec, b_dec) = discretize_zoh(&ad, &bd, ts_s);
        Ok(Self {
            acc: DiscreteModel { a: a_acc, b: b_acc },
            dec: DiscreteModel { a: a_dec, b: b_dec },
            ts_s,
        })
    }
}

/// ZOH discretization of (A, B) at period `ts_s` via expm of the 5×5 augmented matrix.
pub fn discretize_zoh(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    ts_s: f64,
) -> (Matrix4<f64>, Vector4<f64>) {
    let mut m = SMatrix::<f64, 5, 5>::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * ts_s));
    m.fixed_view_mut::<4, 1>(0, 4).copy_from(&(b * ts_s));
    let e = expm(&m);
    (
        e.fixed_view::<4, 4>(0, 0).into_owned(),
        e.fixed_view::<4, 1>(0, 4).into_owned(),
    )
}

/// Padé-13 coefficients b_0..b_13 (Higham 2005, Table 10.4).
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];
/// Largest 1-norm for which Padé-13 is accurate to double precision.
const THETA13: f64 = 5.371_920_351_148_152;

/// Matrix exponential by scaling and squaring with a Padé-13 approximant.
/// Non-finite input gives a non-finite output (no panic).
pub fn expm<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    let norm1 = (0..N)
        .map(|j| m.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm1.is_finite() {
        return SMatrix::from_element(f64::NAN);
    }
    let squarings = if norm1 > THETA13 {
        // ceil(log2(norm/θ)) is small and non-negative here, so the cast is exact.
        (norm1 / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let a = m * 2f64.powi(-squarings);
    let id = SMatrix::<f64, N, N>::identity();
    let a2 = a * a;
    let a4 = a2 * a2;
    let a6 = a4 * a2;
    let b = &PADE13;
    let u_inner =
        a6 * (a6 * b[13] + a4 * b[11] + a2 * b[9]) + a6 * b[7] + a4 * b[5] + a2 * b[3] + id * b[1];
    let u = a * u_inner;
    let v =
        a6 * (a6 * b[12] + a4 * b[10] + a2 * b[8]) + a6 * b[6] + a4 * b[4] + a2 * b[2] + id * b[0];
    // (V − U) is well conditioned for ‖A‖ ≤ θ13; a failed LU means non-finite data.
    // The solve runs on dynamic matrices: nalgebra's LU is not generic over const N.
    let lhs = DMatrix::from_column_slice(N, N, (v - u).as_slice());
    let rhs = DMatrix::from_column_slice(N, N, (v + u).as_slice());
    let mut r = match lhs.lu().solve(&rhs) {
        Some(r) => SMatrix::<f64, N, N>::from_column_slice(r.as_slice()),
        None => return SMatrix::from_element(f64::NAN),
    };
    for _ in 0..squarings {
        r = r * r;
    }
    r
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    /// Independent reference 1: Taylor series with 60 terms (‖A Ts‖ < 1 here).
    fn expm_taylor<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut term = SMatrix::<f64, N, N>::identity();
        let mut sum = term;
        for k in 1..60 {
            term = term * m / f64::from(k);
            sum += term;
        }
        sum
    }

    /// Independent reference 2: RK4 integration of ẋ = A x + B u from x0 with u
    /// held over one period, at a fine step of Ts/2000.
    fn rk4_step(
        a: &Matrix4<f64>,
        b: &Vector4<f64>,
        x0: Vector4<f64>,
        u: f64,
        ts: f64,
    ) -> Vector4<f64> {
        let n = 2000;
        let h = ts / f64::from(n);
        let f = |x: &Vector4<f64>| a * x + b * u;
        let mut x = x0;
        for _ in 0..n {
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (h / 2.0)));
            let k3 = f(&(x + k2 * (h / 2.0)));
            let k4 = f(&(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        x
    }

    #[test]
    fn zoh_matches_taylor_and_rk4_to_1e9() {
        let models = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        let paper = LongitudinalModel::paper();
        for (tf, dm) in [(paper.acc, models.acc), (paper.dec, models.dec)] {
            let (a, b) = continuous(&tf);
            // Taylor on the augmented matrix.
            let mut m = SMatrix::<f64, 5, 5>::zeros();
            m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * 0.1));
            m.fixed_view_mut::<4, 1>(0, 4).copy_from(&(b * 0.1));
            let e = expm_taylor(&m);
            let diff_a = (e.fixed_view::<4, 4>(0, 0) - dm.a).abs().max();
            let diff_b = (e.fixed_view::<4, 1>(0, 4) - dm.b).abs().max();
            assert!(
                diff_a < 1e-9 && diff_b < 1e-9,
                "taylor diff {diff_a} {diff_b}"
            );
            // RK4: columns of A_d from unit initial states, B_d from a unit input.
            for i in 0..4 {
                let x = rk4_step(&a, &b, Vector4::ith(i, 1.0), 0.0, 0.1);
                let d = (x - dm.a.column(i)).abs().max();
                assert!(d < 1e-9, "rk4 column {i} diff {d}");
            }
            let x = rk4_step(&a, &b, Vector4::zeros(), 1.0, 0.1);
            assert!((x - dm.b).abs().max() < 1e-9);
            // docs/design.md §4.1 structure: row 1 of A_d = [1 0 0 0], B_d[0] = Ts.
            assert_eq!(
                dm.a.row(0).clone_owned(),
                Matrix4::identity().row(0).clone_owned()
            );
            assert!((dm.b[0] - 0.1).abs() < 1e-15);
        }
    }

    #[test]
    fn expm_scaling_branch_matches_nalgebra_and_closed_form() {
        // Large norm forces squarings. Closed form for a rotation generator:
        // exp([[0, -w], [w, 0]]) = [[cos w, -sin w], [sin w, cos w]].
        let w = 40.0_f64;
        let m = nalgebra::Matrix2::new(0.0, -w, w, 0.0);
        let e = expm(&m);
        let expected = nalgebra::Matrix2::new(w.cos(), -w.sin(), w.sin(), w.cos());
        assert!((e - expected).abs().max() < 1e-11, "{e}");
        // Second method on a non-normal matrix: nalgebra's own expm, 1e-10 relative.
        let (a, _) = continuous(&LongitudinalModel::paper().dec);
        let big = a * 3.0;
        let ours = expm(&big);
        let theirs = big.exp();
        assert!((ours - theirs).abs().max() / theirs.abs().max() < 1e-10);
    }

    #[test]
    fn bad_inputs_give_errors_or_nan() {
        assert_eq!(
            DiscreteModels::from_model(&LongitudinalModel::paper(), 0.0),
            Err(ModelError::BadPeriod(0.0))
        );
        let e = expm(&nalgebra::Matrix2::new(f64::NAN, 0.0, 0.0, 1.0));
        assert!(e[(0, 0)].is_nan());
    }
}
