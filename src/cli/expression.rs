//! `talking-head expression EMOTION`: the muscle contractions of any emotion.

use talking_head::emotion::{BlendMethod, BlendRule, Metric};

/// Arguments of `talking-head expression`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A word (`upset`, `sorry for`), coordinates (`a=25,e=-50[,p=10]`) or the disc's polar form
    /// (`r=55.9,w=296.6`).
    #[arg(allow_hyphen_values = true)]
    emotion: String,
    /// Blending rule: `continuous` (default), `paper` (equation 14 as printed, the paper's six
    /// basics) or `sphere` (interpolation on the activation-evaluation-power sphere).
    #[arg(long, default_value = "continuous")]
    rule: BlendRule,
    /// Scaling tolerance in degrees: points this close in angle to a basic are that basic scaled.
    #[arg(long, allow_hyphen_values = true, default_value_t = talking_head::emotion::DEFAULT_TOLERANCE_DEG)]
    tolerance: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// The tolerance is an angle: a finite number of degrees from 0 to 180 (a zone never reaches
/// further than a quarter of the gap to the next basic anyway).
fn check_tolerance(t: f64) -> anyhow::Result<()> {
    let why = if t.is_nan() {
        "not a number"
    } else if t.is_infinite() {
        "an infinite angle blends nothing"
    } else if t < 0.0 {
        "a zone cannot be narrower than nothing"
    } else if t > 180.0 {
        "no angle is wider than 180 degrees"
    } else {
        return Ok(());
    };
    anyhow::bail!(
        "--tolerance must be a finite number of degrees from 0 to 180; got {} ({why})",
        talking_head::limits::compact(t)
    )
}

pub fn run(args: Args) -> anyhow::Result<()> {
    check_tolerance(args.tolerance)?;
    let model = super::emotion_model()?.with_tolerance(args.tolerance);
    let point = model.parse_point(&args.emotion)?;
    let blend = model.blend(&point, args.rule);
    let nearest = model.lexicon.nearest(&blend.point, 3, Metric::Space);
    if args.json {
        let muscles: serde_json::Map<String, serde_json::Value> = blend
            .controls
            .iter()
            .filter(|(c, _)| c.is_muscle())
            .map(|(c, v)| (c.name().to_string(), serde_json::json!(v)))
            .collect();
        let others: serde_json::Map<String, serde_json::Value> = blend
            .controls
            .iter()
            .filter(|(c, _)| !c.is_muscle())
            .map(|(c, v)| (c.name().to_string(), serde_json::json!(v)))
            .collect();
        let out = serde_json::json!({
            "input": args.emotion,
            "activation": blend.point.activation,
            "evaluation": blend.point.evaluation,
            "power": blend.point.power,
            "r": blend.polar.r,
            "omega_deg": blend.polar.omega_deg,
            "rule": blend.rule,
            "method": blend.method,
            "basics": blend.basics,
            "muscles": muscles,
            "controls": others,
            "nearest": nearest.iter().map(|(w, d)| serde_json::json!({"word": w.name, "distance": d})).collect::<Vec<_>>(),
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let p = blend.point;
    outln!(
        "point     a={:.1}  e={:.1}  p={:.1}",
        p.activation,
        p.evaluation,
        p.power
    );
    outln!(
        "polar     r={:.1}  ω={:.1}°",
        blend.polar.r,
        blend.polar.omega_deg
    );
    let method = match blend.method {
        BlendMethod::Neutral => "neutral (centre of the disc)",
        BlendMethod::Scaled => "scaled basic (equations 10-11)",
        BlendMethod::Interpolated => "two basics interpolated (equations 12-14)",
        BlendMethod::Spherical => "basics interpolated on the activation-evaluation-power sphere",
    };
    outln!("rule      {}, {method}", blend.rule.name());
    let basics: Vec<String> = blend
        .basics
        .iter()
        .map(|b| format!("{} weight {:.3} (scaled ×{:.3})", b.name, b.weight, b.scale))
        .collect();
    outln!(
        "basics    {}",
        if basics.is_empty() {
            "none".to_string()
        } else {
            basics.join(", ")
        }
    );
    let near: Vec<String> = nearest
        .iter()
        .map(|(w, d)| format!("{} ({d:.1})", w.name))
        .collect();
    outln!("nearest   {}", near.join(", "));
    outln!("muscles");
    for (c, v) in blend.controls.iter().filter(|(c, _)| c.is_muscle()) {
        outln!("  {:<32} {v:.3}", c.name());
    }
    outln!("other controls");
    for (c, v) in blend.controls.iter().filter(|(c, _)| !c.is_muscle()) {
        outln!("  {:<32} {v:+.3}", c.name());
    }
    Ok(())
}
