//! `talking-head emotions`: the known emotion words.

/// Arguments of `talking-head emotions`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let model = super::emotion_model()?;
    let lex = &model.lexicon;
    if args.json {
        let words: Vec<_> = lex
            .words()
            .iter()
            .map(|w| {
                let polar = w.point.polar();
                serde_json::json!({
                    "word": w.name,
                    "activation": w.point.activation,
                    "evaluation": w.point.evaluation,
                    "power": w.point.power,
                    "r": polar.r,
                    "omega_deg": polar.omega_deg,
                    "source": w.source,
                })
            })
            .collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "words": words,
                "sources": lex.sources(),
                "basics": model.blender.basics().iter().map(|b| serde_json::json!({
                    "name": b.name, "word": b.word, "omega_deg": b.polar.omega_deg, "r": b.polar.r,
                })).collect::<Vec<_>>(),
            }))?
        );
        return Ok(());
    }
    outln!(
        "{:<22} {:>7} {:>7} {:>7} {:>6} {:>6}  source",
        "word",
        "a",
        "e",
        "p",
        "r",
        "ω°"
    );
    for w in lex.words() {
        let polar = w.point.polar();
        outln!(
            "{:<22} {:>7.1} {:>7.1} {:>7.1} {:>6.1} {:>6.1}  {}",
            w.name,
            w.point.activation,
            w.point.evaluation,
            w.point.power,
            polar.r,
            polar.omega_deg,
            w.source
        );
    }
    outln!();
    outln!("basic expressions (by angle on the disc):");
    for b in model.blender.basics() {
        outln!(
            "  {:<10} placed by `{}` at ω={:.1}°, r={:.1}",
            b.name,
            b.word,
            b.polar.omega_deg,
            b.polar.r
        );
    }
    outln!();
    for s in lex.sources() {
        outln!("[{}] {}", s.id, s.citation);
    }
    Ok(())
}
