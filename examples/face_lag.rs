//! Derives the lip-sync leads of `assets/visemes.toml` from the face simulation: for every
//! response channel (jaw, lips, corners) each of its controls is stepped from the neutral face to
//! its typical viseme target and back (`face::response`), and the channel's leads are its
//! controls' mean delays, away from rest (`rise_lead_ms`) and back (`fall_lead_ms`), less
//! `face::response::LEAD_CORRECTION_MS`. Prints what it measured; with `--write` it rewrites
//! the channels' leads in `assets/visemes.toml` (comments and layout kept). Run it after
//! retuning the physics (`assets/head/physics.toml`); `tests/animation_lead.rs` fails until you
//! do.
//!
//! ```text
//! cargo run --release --example face_lag [-- --write]
//! ```

use std::sync::Arc;
use talking_head::animation::visemes::{VisemeTable, BUILTIN_VISEMES};
use talking_head::controls::FaceControls;
use talking_head::face::{response, HeadModel, Simulator};

/// The viseme file this example derives leads for.
const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/visemes.toml");

/// `text` with the `key` (a lead) of `[channels.NAME]` replaced.
fn with_lead(text: &str, name: &str, key: &str, lead_ms: f64) -> Result<String, String> {
    let header = format!("[channels.{name}]");
    let mut out = Vec::new();
    let (mut inside, mut done) = (false, false);
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t == header;
        }
        let is_key = t
            .strip_prefix(key)
            .is_some_and(|rest| rest.trim_start().starts_with('='));
        if inside && !done && is_key {
            out.push(format!("{key} = {lead_ms:.1}"));
            done = true;
        } else {
            out.push(line.to_string());
        }
    }
    if !done {
        return Err(format!("{FILE} has no `{key}` under {header}"));
    }
    let mut s = out.join("\n");
    if text.ends_with('\n') {
        s.push('\n');
    }
    Ok(s)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let write = std::env::args().skip(1).any(|a| a == "--write");
    let table = VisemeTable::builtin()?;
    let head = Arc::new(HeadModel::builtin()?);
    let mut sim = Simulator::new(head)?;
    let base = FaceControls::neutral();
    let mut text = std::fs::read_to_string(FILE)?;
    if text != BUILTIN_VISEMES {
        eprintln!(
            "note: {FILE} changed since this example was built; measuring the built-in table"
        );
    }
    println!(
        "{:<10} {:<40} {:>6} {:>8} {:>8} {:>8} {:>8}",
        "channel", "controls", "amount", "on ms", "off ms", "travel", "delay"
    );
    for channel in &table.channels {
        let r = response::channel_response(&mut sim, &base, &channel.controls, &|c| {
            table.typical_target(c)
        })?;
        for c in &r.controls {
            let names: Vec<&str> = c.controls.iter().map(|c| c.name()).collect();
            println!(
                "{:<10} {:<40} {:>6.2} {:>8.1} {:>8.1} {:>6.2}mm {:>8.1}",
                channel.name,
                names.join(" "),
                c.amount,
                c.on.delay_ms(),
                c.off.delay_ms(),
                c.travel_mm(),
                c.delay_ms()
            );
        }
        let (rise, fall) = (r.rise_lead_ms().round(), r.fall_lead_ms().round());
        println!(
            "{:<10} rise lead {rise:.0} ms (stored {:.1}), fall lead {fall:.0} ms (stored {:.1})",
            channel.name, channel.rise_lead_ms, channel.fall_lead_ms
        );
        text = with_lead(&text, &channel.name, "rise_lead_ms", rise)?;
        text = with_lead(&text, &channel.name, "fall_lead_ms", fall)?;
    }
    if write {
        std::fs::write(FILE, &text)?;
        println!("wrote the leads into {FILE}");
    }
    Ok(())
}
