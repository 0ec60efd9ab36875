//! Audio plumbing: the sample queue between the synthesis thread and the device callback, and
//! sample-rate conversion for WAV files and recordings at other rates.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use talking_head::audio::resample::resample;
use talking_head::audio::ring::stream;

/// Ten seconds of a two-tone test signal at `rate`.
fn ten_seconds(rate: u32) -> Vec<f32> {
    let fs = f64::from(rate);
    (0..rate as usize * 10)
        .map(|n| {
            let t = n as f64 / fs;
            (0.3 * (2.0 * std::f64::consts::PI * 220.0 * t).sin()
                + 0.1 * (2.0 * std::f64::consts::PI * 3100.0 * t).sin()) as f32
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("audio");
    let samples = ten_seconds(16_000);
    // What `say` and the app do: the synthesis side queues in chunks of 512 samples, the
    // device's callback takes 10 ms (160 samples) at a time, through a 4 s queue.
    group.bench_function("ring_10s_16k_push_pull", |b| {
        b.iter(|| {
            let (mut tx, mut rx) = stream(64_000, 16_000);
            let mut out = [0.0f32; 160];
            let mut taken = 0usize;
            for chunk in samples.chunks(512) {
                let mut rest = chunk;
                while !rest.is_empty() {
                    let n = tx.push(rest);
                    rest = &rest[n..];
                    taken += rx.pull(&mut out);
                }
            }
            drop(tx);
            while !rx.is_done() {
                taken += rx.pull(&mut out);
            }
            black_box(taken)
        })
    });
    group.bench_function("resample_10s_16k_to_48k", |b| {
        b.iter(|| resample(black_box(&samples), 16_000, 48_000).expect("resamples"))
    });
    group.bench_function("resample_10s_16k_to_22050", |b| {
        b.iter(|| resample(black_box(&samples), 16_000, 22_050).expect("resamples"))
    });
    let cd = ten_seconds(44_100);
    group.bench_function("resample_10s_44100_to_16k", |b| {
        b.iter(|| resample(black_box(&cd), 44_100, 16_000).expect("resamples"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
