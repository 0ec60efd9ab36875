//! `talking-head simulate [--emotion E] [--seconds S] [--json]`: applies an emotion's
//! expression as controls, simulates from rest and prints every landmark's rest and final
//! position, the largest skin displacement and the median wall time of one step.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;
use talking_head::controls::FaceControls;
use talking_head::emotion::BlendRule;
use talking_head::face::{HeadModel, Simulator};

/// Arguments of `talking-head simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The emotion whose expression drives the face: a word (`joy`, `sorry for`), coordinates
    /// (`a=25,e=-50[,p=10]`) or the disc's polar form (`r=55.9,w=296.6`). Default: neutral.
    #[arg(long, allow_hyphen_values = true)]
    emotion: Option<String>,
    /// Simulated seconds from rest.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    seconds: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

fn mm(v: glam::Vec3) -> [f64; 3] {
    let r = |x: f32| (x as f64 * 10000.0).round() / 10.0;
    [r(v.x), r(v.y), r(v.z)]
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.seconds.is_finite() && args.seconds >= 0.0 && args.seconds <= 3600.0) {
        anyhow::bail!("--seconds must be a number of seconds between 0 and 3600");
    }
    let controls = match &args.emotion {
        Some(text) => {
            let model = super::emotion_model()?;
            let point = model.parse_point(text)?;
            model.blend(&point, BlendRule::Continuous).controls
        }
        None => FaceControls::neutral(),
    };
    let head = Arc::new(HeadModel::builtin()?);
    let mut sim = Simulator::new(head.clone())?;
    let mut state = sim.rest_state();
    let steps = (args.seconds / sim.dt()).round() as usize;
    let mut times = Vec::with_capacity(steps);
    let mut rollbacks = 0usize;
    for _ in 0..steps {
        let t = Instant::now();
        let report = sim.step(&mut state, &controls);
        times.push(t.elapsed().as_secs_f64() * 1000.0);
        if report.rolled_back {
            rollbacks += 1;
        }
    }
    times.sort_by(f64::total_cmp);
    let step_ms = times.get(times.len() / 2).copied().unwrap_or(0.0);
    let rest = sim.rest_state();
    let rest_mm: BTreeMap<&str, [f64; 3]> = head
        .landmarks
        .keys()
        .filter_map(|n| rest.landmark(&head, n).map(|p| (n.as_str(), mm(p))))
        .collect();
    let final_mm: BTreeMap<&str, [f64; 3]> = head
        .landmarks
        .keys()
        .filter_map(|n| state.landmark(&head, n).map(|p| (n.as_str(), mm(p))))
        .collect();
    let max_mm = (state.max_displacement(&head) as f64 * 1e4).round() / 10.0;
    if args.json {
        let out = serde_json::json!({
            "emotion": args.emotion,
            "seconds": steps as f64 * sim.dt(),
            "steps": steps,
            "substeps": sim.substeps(),
            "rollbacks": rollbacks,
            "rest_mm": rest_mm,
            "final_mm": final_mm,
            "max_displacement_mm": max_mm,
            "step_ms": (step_ms * 1000.0).round() / 1000.0,
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    outln!(
        "simulated {:.3} s ({} steps of {} ms, {} substeps each, {} active nodes of {}){}",
        steps as f64 * sim.dt(),
        steps,
        sim.physics().solver.step_ms,
        sim.substeps(),
        sim.active_nodes(),
        head.skin.node_count(),
        match &args.emotion {
            Some(e) => format!(", emotion {e}"),
            None => String::new(),
        }
    );
    if rollbacks > 0 {
        outln!("{rollbacks} steps were rolled back and relaxed");
    }
    outln!(
        "{:<26} {:>22} {:>22} {:>8}",
        "landmark",
        "rest (mm)",
        "final (mm)",
        "moved"
    );
    for (name, r) in &rest_mm {
        let f = final_mm.get(name).copied().unwrap_or(*r);
        let d = ((f[0] - r[0]).powi(2) + (f[1] - r[1]).powi(2) + (f[2] - r[2]).powi(2)).sqrt();
        outln!(
            "{:<26} {:>6.1} {:>6.1} {:>6.1}   {:>6.1} {:>6.1} {:>6.1} {:>8.1}",
            name,
            r[0],
            r[1],
            r[2],
            f[0],
            f[1],
            f[2],
            d
        );
    }
    outln!("largest skin displacement: {max_mm:.1} mm");
    outln!("median step: {step_ms:.3} ms");
    Ok(())
}
