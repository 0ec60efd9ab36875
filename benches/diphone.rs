//! Criterion benchmarks of the diphone voice: 10 s of speech synthesized (goal: under 20 ms
//! on one core), the first sentence alone, loading the voice, `say`'s path from cold data to
//! the first sample played (goal: under 100 ms), and resampling 10 s to 48 kHz.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use talking_head::audio::resample::resample;
use talking_head::audio::{Output, Pace};
use talking_head::emotion::EmotionPoint;
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::synth::diphone::DiphoneVoice;
use talking_head::speech::synth::Synthesizer;
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::{total_ms, F0Target, Phone, Segment};

/// Harvard sentences 1-3 of list 1 in ARPAbet, with plain durations (ms), repeated until the
/// run lasts 10 s; a pitch target falls in the middle of every vowel along a declining line.
fn ten_seconds() -> Vec<Segment> {
    let sentences = [
        "dh ah b er ch k ah n uw s l ih d aa n dh ah s m uw dh p l ae ng k s",
        "g l uw dh ah sh iy t t uw dh ah d aa r k b l uw b ae k g r aw n d",
        "ih t s iy z iy t uw t eh l dh ah d ey ow f ah b aw l",
    ];
    let mut segments = Vec::new();
    let mut t = 0.0;
    'outer: loop {
        for s in sentences {
            segments.push(Segment::new(Phone::Pau, t, 250.0));
            t += 250.0;
            let phones: Vec<Phone> = s.split(' ').map(|p| p.parse().expect("phone")).collect();
            let n = phones.len() as f64;
            for (i, p) in phones.into_iter().enumerate() {
                let d = if p.is_vowel() { 110.0 } else { 70.0 };
                let mut seg = Segment::new(p, t, d);
                if p.is_vowel() {
                    let hz = 130.0 - 40.0 * (i as f64 / n) as f32;
                    seg = seg.with_f0(vec![F0Target { percent: 50.0, hz }]);
                }
                t += d;
                segments.push(seg);
            }
            if t >= 10_000.0 {
                break 'outer;
            }
        }
    }
    // Trim to exactly 10 s with a final pause.
    segments.push(Segment::new(Phone::Pau, t, (10_250.0 - t).max(250.0)));
    segments
}

fn diphone(c: &mut Criterion) {
    let voice =
        DiphoneVoice::load("kal").expect("the kal voice (festvox-kallpc16k) must be installed");
    let segments = ten_seconds();
    assert!(total_ms(&segments) >= 10_000.0);
    let mut group = c.benchmark_group("diphone");
    group.sample_size(30);
    group.bench_function("synthesize_10s_kal", |b| {
        b.iter(|| voice.synthesize(black_box(&segments)).expect("synthesis"))
    });
    // The first sentence alone: what `say` synthesizes before its first sample can play.
    let first: Vec<Segment> = {
        let second_pause = segments
            .iter()
            .skip(1)
            .position(|s| s.phone == Phone::Pau)
            .map_or(segments.len(), |i| i + 2);
        segments[..second_pause].to_vec()
    };
    group.bench_function("synthesize_first_sentence_kal", |b| {
        b.iter(|| voice.synthesize(black_box(&first)).expect("synthesis"))
    });
    let pcm = voice.synthesize(&segments).expect("synthesis");
    group.bench_function("resample_10s_16k_to_48k", |b| {
        b.iter(|| resample(black_box(&pcm.samples), 16_000, 48_000).expect("resamples"))
    });
    group.sample_size(10);
    group.bench_function("load_kal", |b| {
        b.iter(|| DiphoneVoice::load("kal").expect("voice"))
    });
    // What `say` does before its first sample plays, from cold data: the front end's and the
    // voice's data loaded (on two threads, as `say` does), the first sentence realised and
    // synthesized, its samples queued, and the mock device's first pull.
    let text =
        "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background. \
                It's easy to tell the depth of a well.";
    group.bench_function("say_to_first_sample_kal", |b| {
        b.iter(|| {
            let loader = std::thread::spawn(|| DiphoneVoice::load("kal").expect("voice"));
            let frontend = Frontend::builtin().expect("front end");
            let prosody = VoiceProsody::builtin("kal").expect("prosody");
            let mut stream = frontend
                .stream(
                    black_box(text),
                    InputFormat::Text,
                    &EmotionPoint::NEUTRAL,
                    &prosody,
                )
                .expect("stream");
            let first = stream.next().expect("a sentence").segments();
            let voice = loader.join().expect("loader");
            let (output, mut writer) =
                Output::mock(16_000, Pace::AsFastAsPossible, 64_000).expect("mock output");
            let pcm = voice.synthesize(&first).expect("synthesis");
            let cancel = AtomicBool::new(false);
            writer.push_all(&pcm.samples, &cancel);
            let clock = output.clock();
            while clock.samples_played() == 0 {
                std::thread::yield_now();
            }
            (output, writer)
        })
    });
    group.finish();
}

criterion_group!(benches, diphone);
criterion_main!(benches);
