//! Criterion benchmark of the aligner: a minute of speech by other speakers (the test clips of
//! `tests/data/align`, Festival's slt and ked and espeak-ng, one after another with 300 ms of
//! silence between them, repeated until the recording lasts 60 s) aligned with its transcript
//! on the calling thread: front end, our voice speaking it twice (before and after the pause
//! pass), features, warp choice, both warpings and refinement. Goal: under 2 s on one core.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use talking_head::align::Aligner;
use talking_head::audio::decode::read_audio;
use talking_head::audio::resample::resample;
use talking_head::speech::synth::Pcm;

const CLIPS: [(&str, &str); 3] = [
    ("slt-12.flac", "A rod is used to catch pink salmon."),
    ("ked-14.wav", "Kick the ball straight and follow through."),
    ("espeak-16.ogg", "A pot of tea helps to pass the evening."),
];

/// Sixty seconds of the clips at 16 kHz, and their transcript.
fn a_minute() -> (Pcm, String) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/align");
    let clips: Vec<Vec<f32>> = CLIPS
        .iter()
        .map(|(file, _)| {
            let pcm = read_audio(&dir.join(file)).expect("clip").mono();
            resample(&pcm.samples, pcm.sample_rate, 16_000).expect("resamples")
        })
        .collect();
    let mut samples = Vec::new();
    let mut text = String::new();
    'fill: loop {
        for (clip, (_, words)) in clips.iter().zip(CLIPS) {
            if samples.len() + clip.len() > 60 * 16_000 {
                break 'fill;
            }
            samples.extend_from_slice(clip);
            samples.extend(std::iter::repeat_n(0.0, 4_800));
            text.push_str(words);
            text.push(' ');
        }
    }
    samples.resize(60 * 16_000, 0.0);
    (
        Pcm {
            sample_rate: 16_000,
            samples,
        },
        text,
    )
}

fn align_a_minute(c: &mut Criterion) {
    let (recording, text) = a_minute();
    let aligner = Aligner::open("kal").expect("voice");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("one-thread pool");
    let mut group = c.benchmark_group("align");
    group.sample_size(10);
    group.bench_function("60 s of speech, one core", |b| {
        b.iter(|| {
            pool.install(|| {
                black_box(
                    aligner
                        .align(black_box(&recording), &text)
                        .expect("aligned"),
                )
            })
        })
    });
    group.finish();
}

criterion_group!(benches, align_a_minute);
criterion_main!(benches);
