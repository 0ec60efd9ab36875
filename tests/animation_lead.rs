//! The lip-sync leads of `assets/visemes.toml` (`[channels]`: how much earlier lip sync plans
//! the jaw, the lips and the corners, moving away from rest and back) are what the face
//! simulation's step responses say they should be. This test fails when the physics
//! (`assets/head/physics.toml`), the muscles or the head change the skin's response time: then
//! rerun
//!
//! ```text
//! cargo run --release --example face_lag -- --write
//! ```
//!
//! which measures the responses again and writes the new leads into `assets/visemes.toml`.

use std::sync::Arc;
use talking_head::animation::visemes::VisemeTable;
use talking_head::controls::{Control, FaceControls};
use talking_head::face::{response, HeadModel, Simulator};

/// How far a stored lead may be from the measured one, ms: a quarter of the ±20 ms the
/// mouth may be off the sound.
const TOLERANCE_MS: f64 = 5.0;

#[test]
fn the_stored_leads_are_the_face_simulations_response_times() {
    let table = VisemeTable::builtin().expect("visemes");
    let head = Arc::new(HeadModel::builtin().expect("head"));
    let mut sim = Simulator::new(head).expect("simulator");
    let names: Vec<&str> = table.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["corners", "jaw", "lips"], "the channels");
    // The jaw is its own channel; nothing the skin carries is left without a lead.
    let jaw = table.channel_of(Control::JawOpen).expect("jaw channel");
    assert_eq!(jaw.controls, [Control::JawOpen]);
    for &c in &table.controls {
        let rigid = matches!(
            c,
            Control::TongueTip | Control::TongueBody | Control::TongueProtrude
        );
        assert_eq!(
            table.channel_of(c).is_none(),
            rigid,
            "{}: only the tongue, drawn rigidly, has no channel",
            c.name()
        );
    }
    let mut stale = Vec::new();
    for channel in &table.channels {
        let r = response::channel_response(
            &mut sim,
            &FaceControls::neutral(),
            &channel.controls,
            &|c| table.typical_target(c),
        )
        .expect("step responses");
        let travel: f32 = r.controls.iter().map(|c| c.travel_mm()).sum();
        let delay = r.delay_ms();
        eprintln!(
            "{}: delay {delay:.1} ms (rising {:.1}, falling {:.1}); leads {:.1} and {:.1} ms, stored {:.1} and {:.1} ms ({travel:.1} mm of travel)",
            channel.name,
            r.rise_delay_ms(),
            r.fall_delay_ms(),
            r.rise_lead_ms(),
            r.fall_lead_ms(),
            channel.rise_lead_ms,
            channel.fall_lead_ms
        );
        // The channel moves the mouth visibly, so the delay is a measurement, not noise.
        assert!(travel > 1.0, "{}: the mouth hardly moves", channel.name);
        // The skin follows late, but not absurdly.
        assert!(
            (10.0..200.0).contains(&delay),
            "{}: {delay:.1} ms",
            channel.name
        );
        for (key, stored, measured) in [
            ("rise_lead_ms", channel.rise_lead_ms, r.rise_lead_ms()),
            ("fall_lead_ms", channel.fall_lead_ms, r.fall_lead_ms()),
        ] {
            if (measured - stored).abs() > TOLERANCE_MS {
                stale.push(format!(
                    "[channels.{}] {key} = {stored:.1}, but the face now asks for {measured:.1} ms",
                    channel.name
                ));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "the leads in assets/visemes.toml are stale; run \
         `cargo run --release --example face_lag -- --write`:\n{}",
        stale.join("\n")
    );
}
