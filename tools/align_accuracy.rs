//! How well the aligner finds phone boundaries in speech whose boundaries are known: clips made
//! by `tools/make_align_clips.py` (VOICE/NN.wav with VOICE/NN.json beside it).
//!
//! For each clip the recording is aligned with its text; our phone sequence and the reference
//! one are matched by edit distance (equal phones cost nothing, phones of the same broad class
//! half, others one; pauses match only pauses), and every boundary whose phones on both sides
//! are matched on both sides is scored: the distance between our time and the reference's.
//!
//!     cargo run --release --example align_accuracy -- DIR [--voices slt,ked] [--sentences 11-20]
//!         [--voice kal] [--no-refine] [--detail] [--warps 0.9,1.0,1.1] [--hop 5]
//!         [--voicing-weight 2] [--exclude-into p,t,k] [--reest-iterations 2]
//!         [--by-class] [--reest-reach 60] [--reest-states 3] [--reest-blend 0.5]
//!         [--reest-energy 1] [--short-pause 80] [--short-pause-reach 70]
//!         [--onset-shift -8] [--noise white:20] [--floor-margin 3]
//!         [--max-noise-db 45]
//!
//! `--noise KIND:SNR` adds noise (`white` or `pink`) to every clip first, its power SNR dB under
//! the mean power of the reference's phones (pauses left out); the same noise for a clip on every
//! run.
//! `--max-noise-db -1000` keeps our voice clean whatever the recording's noise.
//! `--detail` prints each clip's share within 20 ms and, under it, every boundary farther off.
//! `--exclude-into p,t,k` leaves out the boundaries into those reference phones (espeak-ng
//! reports voiceless stops' phoneme events after their closure has begun).
//!
//! Prints one Markdown table row per voice: boundaries scored (of the reference's), the share
//! within 20 ms and within 50 ms, mean and median absolute error; and on stderr how many of the
//! references' pauses inside the speech the aligner found, and how many it found where the
//! reference has none (a boundary next to a missed or a spurious pause is not scored, so the
//! shares alone do not show them).

#[path = "../tests/common/noise.rs"]
mod noise;

use serde::Deserialize;
use std::path::{Path, PathBuf};
use talking_head::align::{AlignedPhone, Aligner};
use talking_head::audio::decode::read_audio;
use talking_head::speech::Phone;

#[derive(Deserialize)]
struct Reference {
    text: String,
    phones: Vec<(String, f64, f64)>,
}

struct Options {
    dir: PathBuf,
    voices: Vec<String>,
    sentences: (usize, usize),
    voice: String,
    refine: bool,
    detail: bool,
    warps: Option<Vec<f64>>,
    hop_ms: Option<f64>,
    voicing_weight: Option<f32>,
    exclude_into: Vec<String>,
    reestimation: Vec<(String, f64)>,
    by_class: bool,
    short_pause_ms: Option<f64>,
    short_pause_reach_ms: Option<f64>,
    onset_shift_ms: Option<f64>,
    noise: Option<(noise::NoiseKind, f64)>,
    floor_margin_db: Option<f32>,
    max_noise_db: Option<f64>,
}

/// The number that follows the option `name`.
fn number<T: std::str::FromStr>(
    args: &mut impl Iterator<Item = String>,
    name: &str,
) -> Result<T, String> {
    let v = args.next().ok_or(format!("{name} needs a number"))?;
    v.parse().map_err(|_| format!("bad {name} {v:?}"))
}

fn options() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let mut o = Options {
        dir: PathBuf::new(),
        voices: vec!["slt".into(), "ked".into(), "espeak".into(), "kal".into()],
        sentences: (1, 20),
        voice: "kal".into(),
        refine: true,
        detail: false,
        warps: None,
        hop_ms: None,
        voicing_weight: None,
        exclude_into: Vec::new(),
        reestimation: Vec::new(),
        by_class: false,
        short_pause_ms: None,
        short_pause_reach_ms: None,
        onset_shift_ms: None,
        noise: None,
        floor_margin_db: None,
        max_noise_db: None,
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--voices" => {
                o.voices = args
                    .next()
                    .ok_or("--voices needs a list")?
                    .split(',')
                    .map(String::from)
                    .collect()
            }
            "--sentences" => {
                let s = args.next().ok_or("--sentences needs A-B")?;
                let (a, b) = s.split_once('-').ok_or("--sentences needs A-B")?;
                o.sentences = (
                    a.parse().map_err(|_| "bad range")?,
                    b.parse().map_err(|_| "bad range")?,
                );
            }
            "--voice" => o.voice = args.next().ok_or("--voice needs a name")?,
            "--no-refine" => o.refine = false,
            "--warps" => {
                let list = args.next().ok_or("--warps needs a list")?;
                let w: Result<Vec<f64>, _> = list.split(',').map(str::parse).collect();
                o.warps = Some(w.map_err(|_| "bad --warps")?);
            }
            "--exclude-into" => {
                o.exclude_into = args
                    .next()
                    .ok_or("--exclude-into needs phones")?
                    .split(',')
                    .map(String::from)
                    .collect()
            }
            "--voicing-weight" => o.voicing_weight = Some(number(&mut args, &a)?),
            "--hop" => o.hop_ms = Some(number(&mut args, &a)?),
            "--onset-shift" => o.onset_shift_ms = Some(number(&mut args, &a)?),
            "--short-pause" => o.short_pause_ms = Some(number(&mut args, &a)?),
            "--short-pause-reach" => o.short_pause_reach_ms = Some(number(&mut args, &a)?),
            "--detail" => o.detail = true,
            "--floor-margin" => o.floor_margin_db = Some(number(&mut args, &a)?),
            "--max-noise-db" => o.max_noise_db = Some(number(&mut args, &a)?),
            "--noise" => {
                let v = args.next().ok_or("--noise needs KIND:SNR")?;
                let (kind, snr) = v.split_once(':').ok_or("--noise needs KIND:SNR")?;
                let snr: f64 = snr.parse().map_err(|_| format!("bad SNR {snr:?}"))?;
                o.noise = Some((kind.parse()?, snr));
            }
            "--by-class" => {
                o.detail = true;
                o.by_class = true
            }
            "--reest-iterations" | "--reest-reach" | "--reest-states" | "--reest-blend"
            | "--reest-energy" => {
                let v = number(&mut args, &a)?;
                o.reestimation.push((a.clone(), v));
            }
            _ => o.dir = PathBuf::from(a),
        }
    }
    if o.dir.as_os_str().is_empty() {
        return Err("usage: align_accuracy DIR [--voices a,b] [--sentences 1-20]".into());
    }
    Ok(o)
}

fn class(p: &str) -> Option<talking_head::speech::PhoneClass> {
    p.parse::<Phone>().ok().map(|p| p.class())
}

/// Edit-distance matching: pairs (ours, reference) of matched phones.
fn match_phones(ours: &[&str], reference: &[&str]) -> Vec<(usize, usize)> {
    let (n, m) = (ours.len(), reference.len());
    let sub = |a: &str, b: &str| -> f64 {
        if a == b {
            0.0
        } else if a == "pau" || b == "pau" {
            f64::INFINITY
        } else if class(a).is_some() && class(a) == class(b) {
            0.5
        } else {
            1.0
        }
    };
    let mut d = vec![vec![0.0f64; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i as f64;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j as f64;
    }
    for i in 1..=n {
        for j in 1..=m {
            d[i][j] = (d[i - 1][j - 1] + sub(ours[i - 1], reference[j - 1]))
                .min(d[i - 1][j] + 1.0)
                .min(d[i][j - 1] + 1.0);
        }
    }
    let mut pairs = Vec::new();
    let (mut i, mut j) = (n, m);
    while i > 0 && j > 0 {
        if d[i][j] == d[i - 1][j - 1] + sub(ours[i - 1], reference[j - 1]) {
            pairs.push((i - 1, j - 1));
            i -= 1;
            j -= 1;
        } else if d[i][j] == d[i - 1][j] + 1.0 {
            i -= 1;
        } else {
            j -= 1;
        }
    }
    pairs.reverse();
    pairs
}

/// Signed boundary errors (ms, ours minus the reference's) of one clip with the phones either
/// side, and the number of reference boundaries.
fn score(
    ours: &[AlignedPhone],
    reference: &Reference,
    exclude_into: &[String],
) -> (Vec<(f64, Phone, Phone)>, usize) {
    let our_names: Vec<&str> = ours.iter().map(|p| p.phone.name()).collect();
    let ref_names: Vec<&str> = reference.phones.iter().map(|p| p.0.as_str()).collect();
    let pairs = match_phones(&our_names, &ref_names);
    let mut errors = Vec::new();
    for w in pairs.windows(2) {
        let ((a, ra), (b, rb)) = (w[0], w[1]);
        if b == a + 1 && rb == ra + 1 && !exclude_into.contains(&reference.phones[rb].0) {
            let ours_ms = ours[b].start_s * 1000.0;
            let ref_ms = reference.phones[rb].1 * 1000.0;
            errors.push((ours_ms - ref_ms, ours[a].phone, ours[b].phone));
        }
    }
    (errors, reference.phones.len().saturating_sub(1))
}

/// Pauses inside the speech (not the silence before or after it): how many the reference has,
/// how many of those one of ours overlaps, and how many of ours overlap none of the reference's.
fn pause_counts(ours: &[AlignedPhone], reference: &Reference) -> (usize, usize, usize) {
    /// The pauses of a phone list, its first and last entry left out.
    fn inner(phones: impl ExactSizeIterator<Item = (bool, f64, f64)>) -> Vec<(f64, f64)> {
        let n = phones.len();
        phones
            .enumerate()
            .filter(|&(k, (pause, _, _))| pause && k > 0 && k + 1 < n)
            .map(|(_, (_, a, b))| (a, b))
            .collect()
    }
    let ours = inner(
        ours.iter()
            .map(|p| (p.phone == Phone::Pau, p.start_s, p.end_s)),
    );
    let refs = inner(reference.phones.iter().map(|p| (p.0 == "pau", p.1, p.2)));
    let overlaps = |a: &(f64, f64), b: &(f64, f64)| a.0 < b.1 && b.0 < a.1;
    let found = refs
        .iter()
        .filter(|r| ours.iter().any(|o| overlaps(o, r)))
        .count();
    let spurious = ours
        .iter()
        .filter(|o| !refs.iter().any(|r| overlaps(o, r)))
        .count();
    (refs.len(), found, spurious)
}

fn clips(dir: &Path, voice: &str, range: (usize, usize)) -> Vec<(PathBuf, Reference)> {
    (range.0..=range.1)
        .filter_map(|n| {
            let base = dir.join(voice).join(format!("{n:02}"));
            let json = std::fs::read_to_string(base.with_extension("json")).ok()?;
            let r: Reference = serde_json::from_str(&json).ok()?;
            Some((base.with_extension("wav"), r))
        })
        .collect()
}

fn main() -> Result<(), String> {
    let o = options()?;
    let mut aligner = Aligner::open(&o.voice).map_err(|e| e.to_string())?;
    aligner.config.refine = o.refine;
    if let Some(w) = &o.warps {
        aligner.config.warps = w.clone();
    }
    if let Some(m) = o.max_noise_db {
        aligner.config.max_noise_db = m;
    }
    if let Some(m) = o.floor_margin_db {
        aligner.config.floor_margin_db = m;
    }
    if let Some(w) = o.voicing_weight {
        aligner.config.voicing_weight = w;
    }
    for (name, v) in &o.reestimation {
        let r = &mut aligner.config.reestimation;
        match name.as_str() {
            "--reest-iterations" => r.iterations = *v as usize,
            "--reest-reach" => r.reach_ms = *v,
            "--reest-states" => r.states = *v as usize,
            "--reest-blend" => r.blend = *v,
            _ => r.energy_weight = *v as f32,
        }
    }
    if let Some(v) = o.short_pause_ms {
        aligner.config.min_short_pause_ms = v;
    }
    if let Some(v) = o.short_pause_reach_ms {
        aligner.config.short_pause_reach_ms = v;
    }
    if let Some(v) = o.onset_shift_ms {
        aligner.config.onset_shift_ms = v;
    }
    if let Some(h) = o.hop_ms {
        aligner.config.hop_ms = h;
    }
    println!(
        "| voice | sentences | boundaries scored | within 20 ms | within 50 ms | mean | median |"
    );
    println!("|---|---|---|---|---|---|---|");
    for voice in &o.voices {
        let mut all = Vec::new();
        let mut total = 0;
        let mut by_cue: std::collections::BTreeMap<String, (usize, usize, f64)> =
            Default::default();
        let list = clips(&o.dir, voice, o.sentences);
        let mut pauses = (0usize, 0usize, 0usize);
        for (wav, reference) in &list {
            let mut rec = read_audio(wav).map_err(|e| e.to_string())?.mono();
            if let Some((kind, snr)) = o.noise {
                let speech = noise::speech_of(&reference.phones, rec.sample_rate);
                // The same noise for a clip wherever the clips lie: seeded by VOICE/NN.
                let name = [wav.parent().and_then(|p| p.file_name()), wav.file_stem()]
                    .map(|c| {
                        c.map(|c| c.to_string_lossy().into_owned())
                            .unwrap_or_default()
                    })
                    .join("/");
                let seed = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                    (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
                });
                noise::add_noise(&mut rec.samples, &speech, kind, snr, seed);
            }
            let a = aligner
                .align(&rec, &reference.text)
                .map_err(|e| format!("{}: {e}", wav.display()))?;
            let (signed, n) = score(&a.phones, reference, &o.exclude_into);
            let (r, f, x) = pause_counts(&a.phones, reference);
            pauses.0 += r;
            pauses.1 += f;
            pauses.2 += x;
            for &(e, pa, pb) in &signed {
                let cue = talking_head::align::refine::cue(pa, pb);
                let key = if o.by_class {
                    format!("{cue:?} {:?}-{:?}", pa.class(), pb.class())
                } else {
                    format!("{cue:?}")
                };
                let entry = by_cue.entry(key).or_insert((0usize, 0usize, 0.0f64));
                entry.0 += 1;
                entry.1 += usize::from(e.abs() <= 20.0);
                entry.2 += e;
            }
            let errors: Vec<f64> = signed.iter().map(|e| e.0.abs()).collect();
            if o.detail {
                let within = errors.iter().filter(|e| **e <= 20.0).count();
                eprintln!(
                    "{} warp {:.2}: {}/{} scored, {:.0} % within 20 ms",
                    wav.display(),
                    a.warp,
                    errors.len(),
                    n,
                    100.0 * within as f64 / errors.len().max(1) as f64
                );
                for &(e, pa, pb) in signed.iter().filter(|e| e.0.abs() > 20.0) {
                    eprintln!("    {pa}-{pb}: {e:+.0} ms");
                }
            }
            total += n;
            all.extend(errors);
        }
        if all.is_empty() {
            continue;
        }
        all.sort_by(f64::total_cmp);
        let share =
            |ms: f64| 100.0 * all.iter().filter(|e| **e <= ms).count() as f64 / all.len() as f64;
        println!(
            "| {voice} | {}-{} ({}) | {} of {} | {:.1} % | {:.1} % | {:.1} ms | {:.1} ms |",
            o.sentences.0,
            o.sentences.1,
            list.len(),
            all.len(),
            total,
            share(20.0),
            share(50.0),
            all.iter().sum::<f64>() / all.len() as f64,
            all[all.len() / 2]
        );
        eprintln!(
            "{voice}: pauses inside the speech: {} in the references, {} of them found, {} found where there is none",
            pauses.0, pauses.1, pauses.2
        );
        if o.detail {
            for (cue, (n, within, sum)) in &by_cue {
                eprintln!(
                    "  {voice} {cue}: {n} boundaries, {:.0} % within 20 ms, mean signed error {:+.1} ms",
                    100.0 * *within as f64 / *n as f64,
                    sum / *n as f64
                );
            }
        }
    }
    Ok(())
}
