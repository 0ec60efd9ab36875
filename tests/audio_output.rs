//! Audio output: the mock device plays exactly what was queued, at real-time pace, and its
//! clock follows; WAV files at 16, 22.05 and 48 kHz keep length and pitch; the default device
//! either opens or reports that there is none (this machine has no sound card).

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use talking_head::audio::wav::{read_wav, write_wav};
use talking_head::audio::{AudioError, Output, Pace};
use talking_head::speech::analysis::{percentile, track_pitch, PitchConfig};
use talking_head::speech::synth::Pcm;

fn tone(hz: f32, rate: u32, seconds: f32) -> Pcm {
    let n = (seconds * rate as f32) as usize;
    let samples = (0..n)
        .map(|i| {
            let ph = 2.0 * std::f32::consts::PI * hz * i as f32 / rate as f32;
            0.3 * ph.sin() + 0.2 * (2.0 * ph).sin() + 0.1 * (3.0 * ph).sin()
        })
        .collect();
    Pcm {
        sample_rate: rate,
        samples,
    }
}

#[test]
fn the_mock_device_plays_everything_in_order_at_real_time_pace() {
    let pcm = tone(200.0, 16_000, 0.5);
    let (output, mut writer) = Output::mock(16_000, Pace::RealTime, 2048).expect("mock");
    let clock = output.clock();
    let data = pcm.samples.clone();
    let start = Instant::now();
    let producer = std::thread::spawn(move || {
        let cancel = AtomicBool::new(false);
        for chunk in data.chunks(1000) {
            assert!(writer.push_all(chunk, &cancel));
        }
    });
    // Half-way through, the clock is playing and not ahead of real time.
    std::thread::sleep(Duration::from_millis(250));
    let mid = clock.seconds();
    assert!(mid > 0.0 && mid < 0.35, "clock at {mid} s after 250 ms");
    producer.join().expect("producer");
    let played = output.wait().expect("played");
    let took = start.elapsed();
    assert_eq!(played, pcm.samples);
    assert_eq!(clock.samples_played(), 8000);
    assert!(
        took >= Duration::from_millis(450),
        "0.5 s played in {took:?}"
    );
}

#[test]
fn a_queued_sample_plays_while_the_stream_is_still_open() {
    let (output, mut writer) = Output::mock(16_000, Pace::RealTime, 4096).expect("mock");
    let cancel = AtomicBool::new(false);
    assert!(writer.push_all(&[0.25; 160], &cancel));
    // The writer is still open (more could come), yet what was queued plays.
    let clock = output.clock();
    while clock.samples_played() < 160 || output.first_sample_after().is_none() {
        std::thread::sleep(Duration::from_millis(1));
    }
    assert!(output.first_sample_after().is_some());
    assert!(!output.is_done());
    drop(writer);
    assert_eq!(output.wait().expect("played"), vec![0.25; 160]);
}

#[test]
fn wav_files_keep_length_and_pitch_at_every_rate() {
    let pcm = tone(150.0, 16_000, 0.6);
    let dir = std::env::temp_dir().join(format!("th-wav-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for rate in [16_000u32, 22_050, 48_000] {
        let path = dir.join(format!("tone-{rate}.wav"));
        write_wav(&path, &pcm, Some(rate)).expect("write");
        let back = read_wav(&path).expect("read");
        assert_eq!(back.sample_rate, rate);
        let expected = (9600.0 * f64::from(rate) / 16_000.0).round() as usize;
        assert_eq!(back.samples.len(), expected, "{rate} Hz");
        let f0: Vec<f32> = track_pitch(&back.samples, rate, &PitchConfig::default())
            .iter()
            .filter(|f| f.voiced)
            .map(|f| f.f0_hz)
            .collect();
        let median = percentile(&f0, 50.0).expect("voiced frames");
        assert!((median - 150.0).abs() < 0.5, "{rate} Hz: pitch {median}");
    }
    let bad = write_wav(&dir.join("x.wav"), &pcm, Some(0)).expect_err("rate 0");
    assert!(matches!(bad, AudioError::BadRate(0)));
    let missing = read_wav(&dir.join("none.wav")).expect_err("no file");
    assert!(missing.to_string().contains("none.wav"), "{missing}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn the_default_device_opens_or_says_there_is_none() {
    match Output::open_default(16_000, 4096) {
        Ok((output, writer)) => {
            drop(writer);
            output.wait().expect("an empty stream ends");
        }
        Err(e) => {
            assert!(matches!(e, AudioError::NoDevice(_)), "{e}");
            assert!(e.to_string().starts_with("no audio output device"), "{e}");
        }
    }
}

#[test]
fn a_device_that_goes_away_mid_stream_is_replaced_by_the_wall_clock() {
    // The device plays 0.2 s, then stops calling (as one that was unplugged), with 0.8 s
    // still to come.
    let rate = 16_000;
    let (output, mut writer) =
        Output::mock(rate, Pace::RealTimeThenStall(3_200), 4_000).expect("mock");
    let clock = output.clock();
    let start = Instant::now();
    let producer = std::thread::spawn(move || {
        let cancel = AtomicBool::new(false);
        assert!(writer.push_all(&vec![0.1f32; 16_000], &cancel));
    });
    // While the device is stalled the clock stands still, then goes on at real-time pace.
    std::thread::sleep(Duration::from_millis(400));
    assert!(!output.device_lost(), "not yet: the stall is still short");
    let stalled_at = clock.samples_played();
    assert!((3_000..=3_200).contains(&stalled_at), "{stalled_at}");
    let until = Instant::now() + Duration::from_secs(10);
    while !output.is_done() && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    producer.join().expect("producer");
    assert!(output.device_lost(), "the output says the device went away");
    assert!(output.is_done(), "the stream played to its end");
    // Every sample counted once; the rest took real time (0.8 s after a 0.5 s stall).
    assert_eq!(clock.samples_played(), 16_000);
    let took = start.elapsed().as_secs_f64();
    assert!((1.4..3.0).contains(&took), "{took} s");
    output.wait().expect("wait");
}
