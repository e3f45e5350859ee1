//! Closed-loop tests of the distance controllers on the switching plant (docs/design.md §4.3):
//! (a) d0 steps with a standing user, (b) a walking user with a noisy speed
//! estimate, (c) a biased speed estimate. Gains: the robust H2 design with
//! `--features lmi`, otherwise the Riccati (LQR) fallback, so these always run.

#![allow(clippy::unwrap_used)] // a failing unwrap is a failing test

use budde_core::control::{
    ControllerKind, DistanceController, DistanceGains, DistanceScenario, StepMetrics, Trace,
    Weights, simulate, step_metrics,
};
use budde_core::model::{DiscreteModels, LongitudinalModel};

const TS_S: f64 = 0.1;
const V_MAX_MPS: f64 = 1.5;
const K5: f64 = -0.3;

fn gains() -> DistanceGains {
    let models = DiscreteModels::from_model(&LongitudinalModel::paper(), TS_S).unwrap();
    #[cfg(feature = "lmi")]
    let k = budde_core::control::design(&models, &Weights::default())
        .unwrap()
        .k;
    #[cfg(not(feature = "lmi"))]
    let k = budde_core::control::fallback_gains(&models, &Weights::default()).unwrap();
    DistanceGains::new(k, K5).unwrap()
}

fn run(scenario: &DistanceScenario, kind: ControllerKind) -> Trace {
    let mut c = DistanceController::new(gains(), kind, TS_S, V_MAX_MPS).unwrap();
    simulate(scenario, &LongitudinalModel::paper(), &mut c).unwrap()
}

fn mean_tail(t: &[f64], y: &[f64], from_s: f64, to_s: f64) -> f64 {
    let sel: Vec<f64> = t
        .iter()
        .zip(y)
        .filter(|(t, _)| **t >= from_s && **t < to_s)
        .map(|(_, y)| *y)
        .collect();
    sel.iter().sum::<f64>() / sel.len() as f64
}

#[test]
fn a_standing_user_d0_steps_settle_without_error() {
    for kind in [ControllerKind::One, ControllerKind::Two] {
        let tr = run(&DistanceScenario::d0_steps_standing_user(TS_S), kind);
        for (t0, t1, from, to) in [(20.0, 40.0, 1.5, 2.5), (40.0, 80.0, 2.5, 1.5)] {
            let m: StepMetrics = step_metrics(&tr.t_s, &tr.d_m, from, to, t0, t1);
            let i_seg_end = tr.t_s.iter().position(|t| *t >= t0 + 19.9).unwrap();
            println!(
                "(a) {kind:?} step {from}->{to} m: settling(2%) {:?} s, overshoot {:.1} %, RMS {:.3} m, error after 20 s {:.4} m",
                m.settling_time_s,
                m.overshoot_pct,
                m.rms_error,
                tr.d_m[i_seg_end] - to
            );
            // After 20 s both are within 10 cm of the new reference.
            assert!(
                (tr.d_m[i_seg_end] - to).abs() < 0.1,
                "{kind:?} d = {}",
                tr.d_m[i_seg_end]
            );
            // The final segment (40 s) must settle into the 2% band; Controller 2's
            // integral mode (ρ ≈ 0.986 per tick) can need more than 20 s.
            if t1 - t0 > 20.0 {
                assert!(m.settling_time_s.is_some(), "{kind:?} never settled: {m:?}");
            }
        }
        // Zero steady-state error: at the end the state rests on the reference
        // (tolerance 5 mm, 5 mm/s, 5 mm/s for v_ref).
        let last = tr.d_m.len() - 1;
        assert!(
            (tr.d_m[last] - 1.5).abs() < 5e-3,
            "{kind:?} d = {}",
            tr.d_m[last]
        );
        assert!(
            tr.v_robot_mps[last].abs() < 5e-3,
            "{kind:?} v = {}",
            tr.v_robot_mps[last]
        );
        assert!(
            tr.v_ref_mps[last].abs() < 5e-3,
            "{kind:?} v_ref = {}",
            tr.v_ref_mps[last]
        );
    }
}

#[test]
fn b_walking_user_noisy_estimate_bounded_error() {
    for kind in [ControllerKind::One, ControllerKind::Two] {
        let tr = run(&DistanceScenario::walking_user_noisy_estimate(TS_S), kind);
        let errors: Vec<f64> = tr.d_m.iter().zip(&tr.d0_m).map(|(d, d0)| d - d0).collect();
        let max_abs = errors.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
        let m = step_metrics(&tr.t_s, &tr.d_m, 1.5, 1.5, 0.0, 60.0);
        println!(
            "(b) {kind:?}: max |d - d0| {max_abs:.3} m, RMS {:.3} m",
            m.rms_error
        );
        // Bound: 0.75 m over the whole run, speed-up transient included (below the
        // 1.0 m "user too far" margin of docs/design.md §4.14); RMS below 0.35 m.
        assert!(max_abs < 0.75, "{kind:?} max error {max_abs}");
        assert!(m.rms_error < 0.35, "{kind:?} RMS {}", m.rms_error);
        assert!(tr.v_ref_mps.iter().all(|v| v.is_finite()));
    }
}

/// Test (c)'s steady errors, measured and by closed form:
/// (C1, C1 closed form, C2, C2 closed form), metres.
fn biased_errors() -> (f64, f64, f64, f64) {
    let g = gains();
    let [k1, k2, k3, _] = g.k;
    let bias = 0.1;
    let tr1 = run(
        &DistanceScenario::biased_estimate(TS_S),
        ControllerKind::One,
    );
    let tr2 = run(
        &DistanceScenario::biased_estimate(TS_S),
        ControllerKind::Two,
    );
    let e1 = mean_tail(&tr1.t_s, &tr1.d_m, 100.0, 120.0) - 1.5;
    let e2 = mean_tail(&tr2.t_s, &tr2.d_m, 100.0, 120.0) - 1.5;
    // Independent reference, the equilibrium of the §4.3 difference equations with
    // v = v_ref = v_VI and estimate v_VI + b: Controller 1 e = b(k1 + k3)/k2; Controller 2
    // e = 0 unless the integrator needs more than its clamp v_MAX/(3|k5|), then
    // e = (b(k1 + k3) − k5·i_sat)/k2 with i_sat at the clamp on the error's side.
    let e1_ref = bias * (k1 + k3) / k2;
    let i_needed = bias * (k1 + k3) / g.k5;
    let i_limit = V_MAX_MPS / (3.0 * g.k5.abs());
    let i_sat = i_needed.clamp(-i_limit, i_limit);
    let e2_ref = (bias * (k1 + k3) - g.k5 * i_sat) / k2;
    (e1, e1_ref, e2, e2_ref)
}

#[test]
fn c_biased_estimate_controller_two_has_smaller_error() {
    let (e1, e1_ref, e2, e2_ref) = biased_errors();
    println!(
        "(c) steady error: C1 {e1:.4} m (closed form {e1_ref:.4}), C2 {e2:.4} m (closed form {e2_ref:.4})"
    );
    assert!((e1 - e1_ref).abs() < 1e-3, "C1 {e1} vs {e1_ref}");
    assert!((e2 - e2_ref).abs() < 1e-3, "C2 {e2} vs {e2_ref}");
    assert!(e2.abs() < e1.abs());
}

#[test]
fn same_seed_gives_identical_traces() {
    assert_eq!(
        run(
            &DistanceScenario::walking_user_noisy_estimate(TS_S),
            ControllerKind::Two
        ),
        run(
            &DistanceScenario::walking_user_noisy_estimate(TS_S),
            ControllerKind::Two
        )
    );
}

#[test]
fn noise_through_mode_switching_biases_controller_one_only() {
    // Zero-mean noise makes v_ref dither around v, switching between the asymmetric
    // acc/dec dynamics: the mean distance drifts for Controller 1 (measured about
    // −0.09 m LQR / −0.23 m H2 gains); the integrator of Controller 2 removes most of it.
    let sc = DistanceScenario::walking_user_noisy_estimate(TS_S);
    let tail_mean = |tr: &Trace| mean_tail(&tr.t_s, &tr.d_m, 40.0, 60.0) - 1.5;
    let e1 = tail_mean(&run(&sc, ControllerKind::One));
    let e2 = tail_mean(&run(&sc, ControllerKind::Two));
    let mut quiet = sc.clone();
    quiet.speed_noise_sigma_mps = 0.0;
    let e1_quiet = tail_mean(&run(&quiet, ControllerKind::One));
    println!("(b) mean error last 20 s: C1 {e1:.4} m (noise-free {e1_quiet:.4}), C2 {e2:.4} m");
    assert!(e1_quiet.abs() < 0.02, "noise-free C1 {e1_quiet}");
    assert!(e2.abs() < e1.abs());
}

#[test]
fn report_helper_rows_agree_with_the_tests() {
    let rows =
        budde_core::control::closed_loop::controller_report(gains(), TS_S, V_MAX_MPS).unwrap();
    assert_eq!(rows.len(), 6);
    println!(
        "| scenario | controller | settling 2% (s) | overshoot (%) | RMS (m) | max |e| (m) | final e (m) |"
    );
    for r in &rows {
        println!(
            "| {} | {:?} | {} | {:.1} | {:.3} | {:.3} | {:.4} |",
            r.scenario,
            r.controller,
            r.metrics
                .settling_time_s
                .map_or("-".to_owned(), |s| format!("{s:.1}")),
            r.metrics.overshoot_pct,
            r.metrics.rms_error,
            r.max_abs_error_m,
            r.final_error_m
        );
        assert!(r.max_abs_error_m.is_finite());
    }
    // (a) mean error over the last 20 s within 2 cm (the 5 mm end-state check is test a).
    assert!(rows[0].final_error_m.abs() < 0.02 && rows[1].final_error_m.abs() < 0.02);
    // (c) Controller 2 beats Controller 1 on the steady error.
    assert!(rows[5].final_error_m.abs() < rows[4].final_error_m.abs());
}

/// The page of controller figures the README links to, as the loop measures
/// them: every figure is computed here, and the committed page must be this
/// text, so a quoted number cannot drift from the code (its tolerance is the
/// printed precision). `BUDDE_WRITE_DOCS=1` rewrites the page.
#[cfg(not(feature = "lmi"))]
fn controller_results_page() -> String {
    let mut out = String::from(
        "# Distance controller results\n\n\
         Written by `core/tests/control_closed_loop.rs` \
         (`BUDDE_WRITE_DOCS=1 cargo test -p budde-core --test control_closed_loop`); \
         the test fails when this page and the loop disagree. Do not edit by hand.\n\n\
         Closed loop of the distance controllers (docs/design.md §4.3) on the \
         switching longitudinal plant of §4.1, 10 Hz, with the gains of the \
         default build: the per-mode LQR gain that stabilizes both modes \
         (`control::fallback_gains`, Q = diag(1, 10, 1, 0.1), R = 1, k5 = −0.3). \
         The robust H2 gains (`--features lmi`, as `budde design` writes them into \
         a robot file) give other figures; this page is not of them.\n\n",
    );
    out.push_str("**(a) d0 steps 1.5 → 2.5 → 1.5 m, user standing**\n\n");
    out.push_str("| controller | step | 2 % settling | overshoot | error 20 s after the step |\n|---|---|---|---|---|\n");
    for kind in [ControllerKind::One, ControllerKind::Two] {
        let tr = run(&DistanceScenario::d0_steps_standing_user(TS_S), kind);
        for (t0, t1, from, to) in [(20.0, 40.0, 1.5, 2.5), (40.0, 80.0, 2.5, 1.5)] {
            let m = step_metrics(&tr.t_s, &tr.d_m, from, to, t0, t1);
            let i = tr.t_s.iter().position(|t| *t >= t0 + 19.9).unwrap();
            out.push_str(&format!(
                "| {kind:?} | {from} → {to} m | {} | {:.0} % | {:.3} m |\n",
                m.settling_time_s
                    .map_or("not within the segment".to_owned(), |s| format!("{s:.1} s")),
                m.overshoot_pct,
                tr.d_m[i] - to
            ));
        }
    }
    out.push_str("\n**(b) user walking 0.5 → 1.0 m/s, speed estimate with σ 0.05 m/s noise**\n\n");
    out.push_str("| controller | max \\|d − d0\\| | RMS of d − d0 |\n|---|---|---|\n");
    for kind in [ControllerKind::One, ControllerKind::Two] {
        let tr = run(&DistanceScenario::walking_user_noisy_estimate(TS_S), kind);
        let max_abs = tr
            .d_m
            .iter()
            .zip(&tr.d0_m)
            .fold(0.0_f64, |m, (d, d0)| m.max((d - d0).abs()));
        let m = step_metrics(&tr.t_s, &tr.d_m, 1.5, 1.5, 0.0, 60.0);
        out.push_str(&format!(
            "| {kind:?} | {max_abs:.2} m | {:.3} m |\n",
            m.rms_error
        ));
    }
    out.push_str("\n**(c) user speed estimate biased by +0.1 m/s: steady-state error** (mean over 100–120 s; the closed form is test (c)'s)\n\n");
    out.push_str("| controller | measured | closed form |\n|---|---|---|\n");
    let (e1, e1_ref, e2, e2_ref) = biased_errors();
    out.push_str(&format!(
        "| One | {e1:.3} m | {e1_ref:.3} m |\n| Two | {e2:.3} m | {e2_ref:.3} m |\n"
    ));
    out
}

/// The page is of the default build's gains: with `--features lmi` the
/// test designs H2 gains, whose figures are not the page's.
#[cfg(not(feature = "lmi"))]
#[test]
fn the_controller_results_page_is_what_the_loop_measures() {
    let page = controller_results_page();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/controller-results.md");
    if std::env::var_os("BUDDE_WRITE_DOCS").is_some() {
        std::fs::write(&path, &page).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        committed, page,
        "docs/controller-results.md differs from what the loop measures: \
         rerun with BUDDE_WRITE_DOCS=1 and review the change"
    );
}
