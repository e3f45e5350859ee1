//! `budde design --robot FILE [--q a,b,c,d] [--r r] [--json] [--write]`:
//! the robust H2 design of docs/design.md §4.2 for the robot's model.

use budde_core::config::{Robot, Source};
use budde_core::control::{DesignError, Weights, design, model_sha256, write_gains};
use budde_core::model::DiscreteModels;
use std::path::Path;
use std::process::ExitCode;

pub fn run(robot: &Path, q: Option<Vec<f64>>, r: Option<f64>, json: bool, write: bool) -> ExitCode {
    let src = match Source::read(robot) {
        Ok(s) => s,
        Err(d) => {
            eprintln!("{}", crate::render::render(&d));
            return ExitCode::FAILURE;
        }
    };
    let parsed: Robot = match src.parse() {
        Ok(r) => r,
        Err(d) => {
            eprintln!("{}", crate::render::render(&d));
            return ExitCode::from(1);
        }
    };
    let mut weights = parsed.weights();
    if let Some(q) = q {
        let Ok(q) = <[f64; 4]>::try_from(q.as_slice()) else {
            eprintln!("error: --q takes four numbers, e.g. --q 1,10,1,0.1");
            return ExitCode::FAILURE;
        };
        weights.q_diag = q;
    }
    if let Some(r) = r {
        weights.r = r;
    }
    let model = parsed.longitudinal_model();
    let models = match DiscreteModels::from_model(&model, parsed.model.ts_s) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: the robot's model is invalid: {e}");
            return ExitCode::from(1);
        }
    };
    let d = match design(&models, &weights) {
        Ok(d) => d,
        Err(e @ DesignError::FeatureDisabled) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
        Err(e) => {
            eprintln!("error: the design failed: {e}");
            return ExitCode::from(1);
        }
    };
    if json {
        println!("{}", serde_json::to_string(&d).unwrap_or_default());
    } else {
        println!(
            "robust H2 design for robot `{}` (one P for both modes)",
            parsed.name
        );
        println!("  Q = diag{:?}, R = {}", weights.q_diag, weights.r);
        println!(
            "  K = [{:.6}, {:.6}, {:.6}, {:.6}]",
            d.k[0], d.k[1], d.k[2], d.k[3]
        );
        println!("  trace(S) = {:.4}", d.trace);
        println!(
            "  spectral radius: acc {:.5}, dec {:.5}; certified under arbitrary switching: {}",
            d.spectral_radius_acc, d.spectral_radius_dec, d.certified
        );
    }
    if write {
        let sha = model_sha256(&model, &Weights { ..weights }, parsed.model.ts_s);
        let text = match write_gains(&src.text, &d, &sha) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("error: cannot update {}: {e}", robot.display());
                return ExitCode::from(1);
            }
        };
        if let Err(e) = budde_core::atomic_write::write_atomic(robot, text.as_bytes()) {
            eprintln!("error: cannot write {}: {e}", robot.display());
            return ExitCode::FAILURE;
        }
        if !json {
            println!(
                "  wrote the gains, weights and model hash into {}",
                robot.display()
            );
        }
    }
    ExitCode::SUCCESS
}
