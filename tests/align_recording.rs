//! The face speaking a recorded voice: recordings of other speakers (Festival's HTS voice slt,
//! a woman; Festival's ked diphone voice; espeak-ng) whose phone boundaries are known are
//! aligned with their transcripts, and the boundaries must land where the speaker put them;
//! the `align`, `animate --audio` and `record --audio` commands as a user runs them; and clear
//! errors, with nothing written, for recordings and transcripts that cannot be used.
//!
//! The clips and their reference boundaries are in `tests/data/align` (made by
//! `tools/make_align_clips.py --test-clips`; see the README there). They are sentences of
//! Harvard list 2, which the aligner was not tuned on.

mod common;

use common::noise::{add_noise, noise, speech_of, NoiseKind};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::Command;
use talking_head::align::{AlignError, Aligner, Alignment};
use talking_head::audio::decode::read_audio;
use talking_head::speech::synth::Pcm;
use talking_head::speech::Phone;

#[derive(Deserialize)]
struct Reference {
    text: String,
    phones: Vec<(String, f64, f64)>,
    words: Vec<(String, f64, f64)>,
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/align")
        .join(name)
}

fn reference(clip: &str) -> Reference {
    let path = data(clip).with_extension("json");
    let text = std::fs::read_to_string(&path).expect("reference");
    serde_json::from_str(&text).expect("reference JSON")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("th-align-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn talking_head(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_talking-head"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The boundaries between reference phones whose neighbours we found in the same order:
/// (our time, the reference's time), seconds. The two phone sequences are matched by their
/// longest common subsequence (two vowels count as the same phone: the speakers' vowels
/// differ more than their consonants); a boundary counts where two matched pairs are neighbours in
/// both.
fn matched_boundaries(ours: &[(String, f64)], reference: &Reference) -> Vec<(f64, f64)> {
    matched_boundaries_at(ours, reference)
        .into_iter()
        .map(|(o, r, _)| (o, r))
        .collect()
}

/// [`matched_boundaries`] with each boundary's place: the index of the reference phone it
/// starts.
fn matched_boundaries_at(ours: &[(String, f64)], reference: &Reference) -> Vec<(f64, f64, usize)> {
    let (n, m) = (ours.len(), reference.phones.len());
    let same = |a: &str, b: &str| {
        let vowel = |p: &str| p.parse::<Phone>().is_ok_and(|p| p.is_vowel());
        a == b || (vowel(a) && vowel(b))
    };
    let mut lcs = vec![vec![0usize; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i][j] = if same(&ours[i].0, &reference.phones[j].0) {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let mut pairs = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < n && j < m {
        if same(&ours[i].0, &reference.phones[j].0) {
            pairs.push((i, j));
            i += 1;
            j += 1;
        } else if lcs[i + 1][j] >= lcs[i][j + 1] {
            i += 1;
        } else {
            j += 1;
        }
    }
    pairs
        .windows(2)
        .filter(|w| w[1].0 == w[0].0 + 1 && w[1].1 == w[0].1 + 1)
        .map(|w| (ours[w[1].0].1, reference.phones[w[1].1].1, w[1].1))
        .collect()
}

/// Marks the boundaries into voiceless stops as unknown (the phone renamed so it matches
/// nothing).
fn late_stop_events(r: &mut Reference) {
    for p in &mut r.phones {
        if matches!(p.0.as_str(), "p" | "t" | "k") {
            p.0 = format!("{}?", p.0);
        }
    }
}

fn within(errors: &[(f64, f64)], ms: f64) -> f64 {
    errors
        .iter()
        .filter(|(a, b)| (a - b).abs() * 1000.0 <= ms)
        .count() as f64
        / errors.len().max(1) as f64
}

fn aligned(clip: &str) -> (Vec<(String, f64)>, Reference, f64) {
    let r = reference(clip);
    let rec = read_audio(&data(clip)).expect("decode").mono();
    let aligner = Aligner::open("kal").expect("voice");
    let a = aligner.align(&rec, &r.text).expect("align");
    let ours = a
        .phones
        .iter()
        .map(|p| (p.phone.name().to_string(), p.start_s))
        .collect();
    (ours, r, a.duration_s)
}

#[test]
fn foreign_voices_are_aligned_within_20_ms_at_most_boundaries() {
    let mut all = Vec::new();
    for clip in ["slt-12.flac", "ked-14.wav", "espeak-16.ogg"] {
        let (ours, mut r, _) = aligned(clip);
        if clip.starts_with("espeak") {
            // espeak-ng reports a voiceless stop's phoneme event 27-42 ms after its closure
            // has begun (measured on every vowel-to-/p t k/ boundary of the Harvard lists,
            // BENCHMARKS.md), so those references are not where the sound changes.
            late_stop_events(&mut r);
        }
        let b = matched_boundaries(&ours, &r);
        let known = r
            .phones
            .windows(2)
            .filter(|w| !w[0].0.ends_with('?') && !w[1].0.ends_with('?'))
            .count();
        assert!(
            b.len() * 10 >= known * 7,
            "{clip}: only {} of {} boundaries matched",
            b.len(),
            known
        );
        let (p20, p50) = (within(&b, 20.0), within(&b, 50.0));
        eprintln!(
            "{clip}: {:.0} % within 20 ms, {:.0} % within 50 ms",
            100.0 * p20,
            100.0 * p50
        );
        // No sentence is lost: most of its boundaries are found.
        assert!(
            p20 >= 0.55 && p50 >= 0.8,
            "{clip}: {:.0} % / {:.0} %",
            100.0 * p20,
            100.0 * p50
        );
        all.extend(b);
    }
    // Three held-out sentences together; the figures over 20 sentences per voice are in
    // BENCHMARKS.md (this guards against regressions, on too few boundaries to show them).
    let (p20, p50) = (within(&all, 20.0), within(&all, 50.0));
    assert!(p20 >= 0.65, "{:.0} % within 20 ms", 100.0 * p20);
    assert!(p50 >= 0.9, "{:.0} % within 50 ms", 100.0 * p50);
}

/// The recording with noise added, its speech (the reference's phones) `snr_db` above it.
fn noisy(clip: &str, kind: NoiseKind, snr_db: f64) -> Pcm {
    let r = reference(clip);
    let mut rec = read_audio(&data(clip)).expect("decode").mono();
    let speech = speech_of(&r.phones, rec.sample_rate);
    add_noise(&mut rec.samples, &speech, kind, snr_db, 3);
    rec
}

/// Recorded with a laptop's microphone, a voice carries hiss or a fan's rumble. At 20 dB
/// under the speech (white, then pink) the boundaries are found about as well as in the clean
/// recording, and no pause is found where the speaker made none: before the aligner measured
/// the noise, a weak sound in it was silence, and the gaps it left became pauses (at white
/// 20 dB, 63-78 spurious pauses over 20 sentences of each voice).
#[test]
fn a_recording_in_noise_aligns_about_as_well_as_a_clean_one() {
    let aligner = Aligner::open("kal").expect("voice");
    let mut failures = Vec::new();
    for clip in ["slt-12.flac", "ked-14.wav"] {
        let r = reference(clip);
        let clean = within(&matched_boundaries(&aligned(clip).0, &r), 20.0);
        for (kind, snr) in [(NoiseKind::White, 20.0), (NoiseKind::Pink, 20.0)] {
            let a = aligner
                .align(&noisy(clip, kind, snr), &r.text)
                .unwrap_or_else(|e| panic!("{clip} in {kind:?} noise: {e}"));
            let ours: Vec<(String, f64)> = a
                .phones
                .iter()
                .map(|p| (p.phone.name().to_string(), p.start_s))
                .collect();
            let p20 = within(&matched_boundaries(&ours, &r), 20.0);
            let speakers = inner_pauses(r.phones.iter().map(|p| (p.0 == "pau", p.1, p.2))).len();
            let spurious = our_inner_pauses(&a).len().saturating_sub(speakers);
            eprintln!(
                "{clip} in {kind:?} noise {snr} dB under the speech: {:.0} % within 20 ms \
                 (clean {:.0} %), {spurious} pauses where the speaker made none",
                100.0 * p20,
                100.0 * clean
            );
            if p20 < clean - 0.1 || spurious > 0 {
                failures.push(format!(
                    "{clip}, {kind:?} {snr} dB: {:.0} % within 20 ms (clean {:.0} %), \
                     {spurious} pauses where the speaker made none",
                    100.0 * p20,
                    100.0 * clean
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The noise the test above adds: white is flat, pink falls 3 dB an octave, and the speech
/// ends up at the ratio asked for.
#[test]
fn the_test_noise_has_its_colour_and_its_level() {
    // Power per Hz in 1-2 kHz against 2-4 kHz (at 16 kHz), by a direct DFT over 4096 samples.
    let octave_db = |x: &[f64]| {
        let n = 4096;
        let band = |lo: f64, hi: f64| {
            let (a, b) = (
                (lo / 16_000.0 * n as f64) as usize,
                (hi / 16_000.0 * n as f64) as usize,
            );
            let p: f64 = (a..b)
                .map(|k| {
                    let w = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    let (re, im) =
                        x[..n]
                            .iter()
                            .enumerate()
                            .fold((0.0, 0.0), |(re, im), (i, v)| {
                                (re + v * (w * i as f64).cos(), im - v * (w * i as f64).sin())
                            });
                    re * re + im * im
                })
                .sum();
            p / (hi - lo)
        };
        10.0 * (band(1000.0, 2000.0) / band(2000.0, 4000.0)).log10()
    };
    let white = octave_db(&noise(NoiseKind::White, 4096, 1));
    let pink = octave_db(&noise(NoiseKind::Pink, 4096, 1));
    assert!(white.abs() < 1.5, "white: {white:.1} dB an octave");
    assert!((pink - 3.0).abs() < 1.5, "pink: {pink:.1} dB an octave");
    let clean: Vec<f32> = (0..8000).map(|i| 0.1 * (i as f32 * 0.05).sin()).collect();
    let mut noisy = clean.clone();
    let all = std::iter::once(0..clean.len()).collect::<Vec<_>>();
    add_noise(&mut noisy, &all, NoiseKind::White, 20.0, 7);
    let speech: f64 = clean.iter().map(|&x| f64::from(x).powi(2)).sum();
    let added: f64 = noisy
        .iter()
        .zip(&clean)
        .map(|(&a, &b)| f64::from(a - b).powi(2))
        .sum();
    let snr = 10.0 * (speech / added).log10();
    assert!((snr - 20.0).abs() < 0.2, "{snr:.2} dB");
}

/// Where voicing starts after a voiceless sound or a pause (/s/ or /p/ or silence into a vowel,
/// a nasal, a liquid), the speaker's phone starts where the aligner says, not later: our pitch
/// tracker finds a voice's weak first cycles late, and the refinement places these boundaries
/// earlier by `AlignConfig::onset_shift_ms` to make up for it. Over the six committed clips the
/// mean signed error of these boundaries is within 4 ms (+0.0 ms; +7.8 ms with the shift set
/// to 0).
#[test]
fn voicing_onsets_are_found_where_the_speaker_starts_voicing_not_later() {
    use talking_head::align::refine::{cue, Cue};
    let clips = [
        "slt-12.flac",
        "ked-14.wav",
        "espeak-16.ogg",
        "slt-lipsync.flac",
        "ked-lipsync.flac",
        "espeak-lipsync.flac",
    ];
    let mut errors = Vec::new();
    for clip in clips {
        let (ours, r, _) = aligned(clip);
        for (o, t, j) in matched_boundaries_at(&ours, &r) {
            let phone = |k: usize| r.phones[k].0.parse::<Phone>().ok();
            let (Some(a), Some(b)) = (phone(j - 1), phone(j)) else {
                continue;
            };
            if cue(a, b) == Cue::Onset && (o - t).abs() < 0.05 {
                errors.push((o - t) * 1000.0);
            }
        }
    }
    assert!(errors.len() >= 30, "only {} onsets", errors.len());
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    eprintln!("{} onsets, mean signed error {mean:+.1} ms", errors.len());
    assert!(
        mean.abs() <= 4.0,
        "voicing onsets are {mean:+.1} ms off the speakers' on average"
    );
}

/// The lag (samples) at which `b` best matches `a`, within ±`reach`.
fn best_lag(a: &[f32], b: &[f32], reach: i64) -> i64 {
    let n = a.len().min(b.len()) as i64;
    (-reach..=reach)
        .max_by(|&x, &y| {
            let score = |k: i64| -> f64 {
                (reach..n - reach)
                    .map(|i| f64::from(a[i as usize]) * f64::from(b[(i + k) as usize]))
                    .sum()
            };
            score(x).total_cmp(&score(y))
        })
        .unwrap_or(0)
}

#[test]
fn an_mp3_of_the_same_speech_aligns_like_the_wav() {
    let wav_pcm = read_audio(&data("ked-14.wav")).expect("wav").mono();
    let mp3_pcm = read_audio(&data("ked-14.mp3")).expect("mp3").mono();
    assert_eq!(mp3_pcm.sample_rate, 16_000);
    // The encoder's delay and padding are removed (gapless decoding): no lag.
    let lag = best_lag(&wav_pcm.samples, &mp3_pcm.samples, 1200);
    assert!(lag.abs() <= 2, "the MP3 is {lag} samples late");
    let (wav, _, wav_s) = aligned("ked-14.wav");
    let (mp3, _, mp3_s) = aligned("ked-14.mp3");
    // The encoder's delay and padding are removed (gapless decoding).
    assert!((wav_s - mp3_s).abs() < 0.03, "{wav_s} vs {mp3_s}");
    assert_eq!(wav.len(), mp3.len());
    let shifts: Vec<f64> = wav
        .iter()
        .zip(&mp3)
        .map(|(a, b)| {
            assert_eq!(a.0, b.0);
            (b.1 - a.1) * 1000.0
        })
        .collect();
    // No offset from the encoder's delay; the coding noise moves a few boundaries a little.
    let mean = shifts.iter().sum::<f64>() / shifts.len() as f64;
    assert!(mean.abs() < 5.0, "mean shift {mean:.1} ms");
    let close = shifts.iter().filter(|s| s.abs() <= 10.0).count();
    assert!(close * 10 >= shifts.len() * 8, "{shifts:?}");
}

/// `rec` with `seconds` of silence put in at `at_s`.
fn with_silence(rec: &Pcm, at_s: f64, seconds: f64) -> Pcm {
    let rate = f64::from(rec.sample_rate);
    let cut = (at_s * rate) as usize;
    let mut samples = rec.samples[..cut].to_vec();
    samples.extend(std::iter::repeat_n(0.0, (seconds * rate).round() as usize));
    samples.extend_from_slice(&rec.samples[cut..]);
    Pcm {
        sample_rate: rec.sample_rate,
        samples,
    }
}

/// The pauses inside the speech (not the silence before or after it) of a phone list.
fn inner_pauses(phones: impl Iterator<Item = (bool, f64, f64)>) -> Vec<(f64, f64)> {
    let all: Vec<(bool, f64, f64)> = phones.collect();
    let n = all.len();
    all.into_iter()
        .enumerate()
        .filter(|&(k, (pause, _, _))| pause && k > 0 && k + 1 < n)
        .map(|(_, (_, a, b))| (a, b))
        .collect()
}

/// The pauses inside the speech of an alignment.
fn our_inner_pauses(a: &Alignment) -> Vec<(f64, f64)> {
    inner_pauses(
        a.phones
            .iter()
            .map(|p| (p.phone == Phone::Pau, p.start_s, p.end_s)),
    )
}

#[test]
fn a_pause_the_speaker_makes_becomes_a_pause() {
    // The same clip with half a second of silence put into the gap before "straight" (the
    // reference says where it is), where our front end predicts no pause.
    let r = reference("ked-14.wav");
    let rec = read_audio(&data("ked-14.wav")).expect("decode").mono();
    let and = r.phones.iter().position(|p| p.0 == "s").expect("straight");
    let cut_s = r.phones[and].1;
    let paused = with_silence(&rec, cut_s, 0.5);
    let a = Aligner::open("kal")
        .expect("voice")
        .align(&paused, &r.text)
        .expect("align");
    let pause = *our_inner_pauses(&a).first().expect("an inner pause");
    assert!(
        (pause.0 - cut_s).abs() < 0.06 && (pause.1 - (cut_s + 0.5)).abs() < 0.06,
        "pause {:.3}-{:.3}, inserted {cut_s:.3}-{:.3}",
        pause.0,
        pause.1,
        cut_s + 0.5
    );
    // The phone after it starts where the speech resumes, not stretched over the silence.
    let next = a
        .phones
        .iter()
        .find(|p| p.start_s >= pause.1 - 1e-9)
        .expect("next");
    assert_eq!(next.phone.name(), "s");
    assert!(next.end_s - next.start_s < 0.3);
}

#[test]
fn a_pause_goes_to_the_word_boundary_where_the_speaker_made_it() {
    // Silence put in before "helps" and before "to" ("A pot of tea | helps | to pass ..."):
    // the first warping absorbs a pause by stretching the words next to it over the silence,
    // so two or three word boundaries map almost equally near it. The pause must go where it
    // was made, and the word after it must start where the speech resumes, with its own length.
    let r = reference("espeak-16.ogg");
    let rec = read_audio(&data("espeak-16.ogg")).expect("decode").mono();
    let aligner = Aligner::open("kal").expect("voice");
    for word in ["helps", "to"] {
        let k = r.words.iter().position(|w| w.0 == word).expect("the word");
        let (cut_s, length_s) = (r.words[k].1, r.words[k].2 - r.words[k].1);
        let paused = with_silence(&rec, cut_s, 0.4);
        let a = aligner.align(&paused, &r.text).expect("align");
        let resumed_s = cut_s + 0.4;
        let pause = *our_inner_pauses(&a).first().expect("an inner pause");
        assert!(
            (pause.0 - cut_s).abs() < 0.06 && (pause.1 - resumed_s).abs() < 0.06,
            "before {word}: pause {:.3}-{:.3}, inserted {cut_s:.3}-{resumed_s:.3}",
            pause.0,
            pause.1,
        );
        let w = &a.words[k];
        assert_eq!(w.text, word);
        assert!(
            (w.start_s - resumed_s).abs() < 0.04 && w.end_s - w.start_s > 0.6 * length_s,
            "\"{word}\" at {:.3}-{:.3}; spoken at {resumed_s:.3}-{:.3}",
            w.start_s,
            w.end_s,
            resumed_s + length_s
        );
    }
}

#[test]
fn a_short_pause_between_words_is_a_pause_and_a_stop_closure_is_not() {
    let aligner = Aligner::open("kal").expect("voice");
    // As recorded: the pauses the speaker made (ked's 220 ms after "ball"), and none where the
    // speaker was silent only for a stop's closure ("Kick", "pot", "catch", "pink").
    for clip in ["slt-12.flac", "ked-14.wav", "espeak-16.ogg"] {
        let r = reference(clip);
        let rec = read_audio(&data(clip)).expect("decode").mono();
        let a = aligner.align(&rec, &r.text).expect("align");
        let ours = our_inner_pauses(&a);
        let theirs = inner_pauses(r.phones.iter().map(|p| (p.0 == "pau", p.1, p.2)));
        assert_eq!(
            ours.len(),
            theirs.len(),
            "{clip}: {ours:?} against {theirs:?}"
        );
        for (o, t) in ours.iter().zip(&theirs) {
            assert!(
                o.0 < t.1 && t.0 < o.1,
                "{clip}: {ours:?} against {theirs:?}"
            );
        }
    }
    // A pause of 110 ms, shorter than a stop's closure can be in slow speech, where the words
    // meet at vowels ("tea | helps", "the | evening"): a pause, with the next word starting
    // where the speech resumes, not a vowel stretched over the silence. (The pause may begin a
    // little early: the weak end of "the" is as quiet as silence.)
    let r = reference("espeak-16.ogg");
    let rec = read_audio(&data("espeak-16.ogg")).expect("decode").mono();
    for word in ["helps", "evening"] {
        let k = r.words.iter().position(|w| w.0 == word).expect("the word");
        let cut_s = r.words[k].1;
        let resumed_s = cut_s + 0.11;
        let a = aligner
            .align(&with_silence(&rec, cut_s, 0.11), &r.text)
            .expect("align");
        let pauses = our_inner_pauses(&a);
        assert!(
            pauses.len() == 1
                && (pauses[0].0 - cut_s).abs() < 0.06
                && (pauses[0].1 - resumed_s).abs() < 0.03,
            "before {word}: pauses {pauses:?}, silence put in at {cut_s:.3}-{resumed_s:.3}"
        );
        let w = &a.words[k];
        assert!(
            (w.start_s - resumed_s).abs() < 0.03,
            "\"{word}\" starts at {:.3}; the speech resumes at {resumed_s:.3}",
            w.start_s
        );
    }
}

#[test]
fn recordings_that_cannot_be_the_transcript_are_refused_with_both_durations() {
    let rec = read_audio(&data("ked-14.wav")).expect("decode").mono();
    let aligner = Aligner::open("kal").expect("voice");
    let long_text = "Kick the ball straight and follow through. ".repeat(6);
    match aligner.align(&rec, &long_text) {
        Err(e @ AlignError::Duration { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("lasts 2.") && msg.contains("takes about"),
                "{msg}"
            );
        }
        other => panic!("expected a duration error, got {other:?}"),
    }
    assert!(matches!(
        aligner.align(&rec, "  ... ?! "),
        Err(AlignError::NothingToSay)
    ));
    let silence = Pcm {
        sample_rate: 16_000,
        samples: vec![0.0; 32_000],
    };
    assert!(matches!(
        aligner.align(&silence, "Hello."),
        Err(AlignError::Silent)
    ));
}

#[test]
fn align_prints_json_and_writes_a_textgrid_that_tiles_the_recording() {
    let grid = temp("ked.TextGrid");
    let out = talking_head(&[
        "align",
        "--audio",
        data("ked-14.wav").to_str().expect("path"),
        "--text",
        "Kick the ball straight and follow through.",
        "--json",
        "--textgrid",
        grid.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let words: Vec<&str> = v["words"]
        .as_array()
        .expect("words")
        .iter()
        .map(|w| w["text"].as_str().expect("text"))
        .collect();
    assert_eq!(
        words,
        ["Kick", "the", "ball", "straight", "and", "follow", "through"]
    );
    let phones = v["phones"].as_array().expect("phones");
    let duration = v["duration_s"].as_f64().expect("duration");
    assert_eq!(phones[0]["start_s"], 0.0);
    for w in phones.windows(2) {
        assert_eq!(w[0]["end_s"], w[1]["start_s"]);
    }
    assert!((phones.last().expect("last")["end_s"].as_f64().expect("end") - duration).abs() < 1e-9);
    let text = std::fs::read_to_string(&grid).expect("textgrid");
    assert!(text.starts_with("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n"));
    assert!(text.contains("name = \"words\"") && text.contains("name = \"phones\""));
    assert!(text.contains("text = \"straight\""));
    assert!(text.contains("text = \"\""), "silence is an empty interval");
    std::fs::remove_file(&grid).ok();
}

#[test]
fn align_errors_are_one_clear_line_and_write_nothing() {
    let grid = temp("never.TextGrid");
    let empty = temp("empty.wav");
    hound::WavWriter::create(
        &empty,
        hound::WavSpec {
            channels: 1,
            sample_rate: 16_000,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        },
    )
    .expect("create")
    .finalize()
    .expect("finalize");
    let wav = data("ked-14.wav");
    let cases: [(&[&str], &str); 4] = [
        (
            &["--audio", empty.to_str().expect("p"), "--text", "Hello."],
            "no audio samples",
        ),
        (
            &["--audio", "no-such.wav", "--text", "Hello."],
            "cannot open",
        ),
        (
            &["--audio", wav.to_str().expect("p"), "--text", "?!"],
            "no words",
        ),
        (
            &["--audio", wav.to_str().expect("p"), "--text", "Hi."],
            "takes about",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["align"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--textgrid", grid.to_str().expect("p")]);
        let out = talking_head(&all);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!grid.exists(), "{args:?} left a TextGrid");
    }
    std::fs::remove_file(&empty).ok();
}

#[test]
fn animate_with_a_recording_closes_the_lips_on_the_speakers_bilabials() {
    // slt (a woman) says "A rod is used to catch pink salmon": /p/ of "pink", /m/ of "salmon".
    let r = reference("slt-12.flac");
    let out = talking_head(&[
        "animate",
        "--audio",
        data("slt-12.flac").to_str().expect("path"),
        "--text",
        &r.text,
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["sample_rate"], 32_000);
    let audio_ms = v["audio_ms"].as_f64().expect("audio_ms");
    let rec = read_audio(&data("slt-12.flac")).expect("decode");
    assert!((audio_ms - rec.duration_s() * 1000.0).abs() < 1.0);
    let frames = v["frames"].as_array().expect("frames");
    let gap_at = |t_s: f64| {
        frames
            .iter()
            .min_by(|a, b| {
                let d = |f: &serde_json::Value| {
                    (f["t_ms"].as_f64().unwrap_or(0.0) - t_s * 1000.0).abs()
                };
                d(a).total_cmp(&d(b))
            })
            .and_then(|f| f["lip_gap_mm"].as_f64())
            .expect("frame")
    };
    let open = r
        .phones
        .iter()
        .filter(|p| p.0 == "aa" || p.0 == "ae")
        .map(|p| gap_at(0.5 * (p.1 + p.2)))
        .fold(0.0f64, f64::max);
    for p in r.phones.iter().filter(|p| p.0 == "p" || p.0 == "m") {
        // The reference's own times: the lips close during the speaker's bilabial.
        let closed = [0.25, 0.5, 0.75]
            .iter()
            .map(|f| gap_at(p.1 + f * (p.2 - p.1)))
            .fold(f64::INFINITY, f64::min);
        assert!(
            closed < 0.35 * open,
            "/{}/ at {:.3}-{:.3} s: lip gap {closed:.1} mm, open vowels {open:.1} mm",
            p.0,
            p.1,
            p.2
        );
    }
}

#[test]
fn record_with_a_recording_keeps_the_recording_as_the_sound() {
    let out_dir = temp("slt-frames");
    let clip = data("espeak-16.ogg");
    let out = talking_head(&[
        "record",
        "--audio",
        clip.to_str().expect("path"),
        "--text",
        "A pot of tea helps to pass the evening.",
        "--out",
        out_dir.to_str().expect("path"),
        "--size",
        "64x48",
        "--fps",
        "10",
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let copied = std::fs::read(out_dir.join("audio.ogg")).expect("sound");
    assert_eq!(
        copied,
        std::fs::read(&clip).expect("clip"),
        "the sound is untouched"
    );
    let frames = std::fs::read_dir(&out_dir)
        .expect("folder")
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().starts_with("frame_"))
        })
        .count();
    let seconds = read_audio(&clip).expect("decode").duration_s();
    assert_eq!(frames as u64, (seconds * 10.0).ceil() as u64);
    std::fs::remove_dir_all(&out_dir).ok();
}
