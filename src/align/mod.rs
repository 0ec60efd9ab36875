//! A recording and its transcript → where every phone and word was spoken, found with our own
//! speech: the transcript goes through the front end (phones, durations, accents, breaks), our
//! voice speaks it, and the recording is aligned to that synthetic speech by dynamic time
//! warping over speaker-tolerant spectral features; the warping path carries every phone
//! boundary of the synthetic speech onto the recording.
//!
//! The stages, each its own function:
//!
//! 1. [`Aligner::align`] reads the transcript with the front end (neutral emotion) and
//!    synthesizes it sentence by sentence, as `say` would.
//! 2. [`features`]: mel cepstra with deltas, normalised per utterance, every 5 ms, on both
//!    signals at 16 kHz; the recording's mel filters are scaled by the vocal-tract warp that
//!    aligns it most cheaply (a woman's or a child's voice against our man's).
//! 3. Silence and noise: the recording's noise is measured (the mean spectrum of its quietest
//!    frames) and a frame is silent where it is quiet or barely above that noise. Our voice is
//!    heard with the same noise added, at the recording's ratio of speech to noise, so that a
//!    weak sound the noise hides in the recording is hidden in our speech too. The recording's
//!    leading and trailing silence is cut off (both signals keep a short margin of it), and the
//!    pauses the speaker made inside are found: a silence of 150 ms or more anywhere, a
//!    shorter one (80 ms or more beyond the silence our voice makes there: the closures of
//!    stops) only at a word boundary; inside a word it is a stop's closure.
//! 4. [`dtw`]: a first, slope-constrained warping; then the pause pass: each pause of the
//!    recording is put at the word boundary the first path maps it to (a predicted pause takes
//!    its length, a missing one is inserted), predicted pauses the speaker did not make are
//!    dropped, the speech is synthesized again and warped again. A pause the speaker makes
//!    thus becomes a pause, not a stretched phone.
//! 5. [`segment`]: phone models made from the recording's own frames where the path put each
//!    phone, and a forced alignment with them near the path's boundaries; each boundary goes
//!    half way to where it puts it.
//! 6. [`refine`]: boundaries between phones of different classes move to the nearest
//!    spectral change or voicing change of the recording within a few frames.
//! 7. The result: [`Alignment`], phones and words with start and end times on the recording,
//!    and the documents retimed to the recording, which animate the face in sync with it;
//!    [`prosody`] puts the speaker's own accents and phrase-final rises into them; [`export`]
//!    writes JSON and Praat TextGrids.
//!
//! ```no_run
//! use talking_head::align::Aligner;
//! use talking_head::audio::decode::read_audio;
//! let recording = read_audio(std::path::Path::new("hello.wav")).unwrap().mono();
//! let aligner = Aligner::open("kal").unwrap();
//! let alignment = aligner.align(&recording, "Hello there.").unwrap();
//! for w in &alignment.words {
//!     println!("{} {:.3}-{:.3}", w.text, w.start_s, w.end_s);
//! }
//! ```

pub mod dtw;
pub mod export;
pub mod features;
pub mod layout;
pub mod prosody;
pub mod refine;
pub mod segment;

use crate::audio::resample::resample;
use crate::emotion::EmotionPoint;
use crate::speech::document::Document;
use crate::speech::frontend::sentence_documents;
use crate::speech::input::InputFormat;
use crate::speech::synth::open::open_voice;
use crate::speech::synth::{Pcm, Synthesizer};
use crate::speech::voice::VoiceProsody;
use crate::speech::Phone;
use features::{Features, Noise, RATE};
use layout::Layout;

/// What can go wrong aligning a recording.
#[derive(Debug, thiserror::Error)]
pub enum AlignError {
    /// The recording has nothing in it.
    #[error("the recording is empty")]
    EmptyRecording,
    /// The recording holds only silence.
    #[error("the recording holds no speech (it is silent throughout)")]
    Silent,
    /// A sample rate that cannot be used.
    #[error("the recording's sample rate {0} Hz cannot be used")]
    BadRate(u32),
    /// The recording holds samples that are not finite numbers.
    #[error("the recording holds samples that are not finite numbers")]
    NotFinite,
    /// The transcript has nothing to say.
    #[error("the transcript has no words that can be spoken")]
    NothingToSay,
    /// The recording cannot be the transcript spoken: far too long or too short.
    #[error(
        "the recording's speech lasts {recording_s:.1} s, but its transcript takes about {expected_s:.1} s to say; \
         a recording of it should last between {min_s:.1} and {max_s:.1} s: is it the right recording for this text?"
    )]
    Duration {
        /// The speech in the recording, seconds (silence at either end left out).
        recording_s: f64,
        /// The transcript spoken by our voice, seconds.
        expected_s: f64,
        /// The shortest speech accepted.
        min_s: f64,
        /// The longest speech accepted.
        max_s: f64,
    },
    /// The front end failed.
    #[error(transparent)]
    Speech(#[from] crate::speech::SpeechError),
    /// The voice failed.
    #[error(transparent)]
    Synth(#[from] crate::speech::synth::SynthError),
    /// The recording could not be brought to the analysis rate.
    #[error(transparent)]
    Audio(#[from] crate::audio::AudioError),
    /// No warping path fits (should not happen after the duration check).
    #[error("the recording could not be aligned with its transcript")]
    NoPath,
}

/// Settings of the aligner.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignConfig {
    /// Frame hop of the features, ms.
    pub hop_ms: f64,
    /// Frames more than this many dB below the recording's loudest frame are silence.
    pub silence_db: f32,
    /// So are frames less than this far (dB) above the recording's noise, in the speech band
    /// (100-4000 Hz; the noise is the mean spectrum of the recording's quietest twentieth of
    /// frames). Our voice, with that noise added, is judged by the same rule.
    pub floor_margin_db: f32,
    /// Our voice is heard with the recording's noise added (see [`AlignConfig::floor_margin_db`])
    /// where the recording has at least this much silence (ms) before and after its speech
    /// together; with less, its quietest frames are speech, not noise.
    pub min_noise_ms: f64,
    /// Nor is noise more than this far (dB) under the speech added: it hides nothing of our
    /// voice, and against the silence of a clean recording our voice's own (digital) silence
    /// fits as well.
    pub max_noise_db: f64,
    /// The shortest silence inside the speech that counts as a pause, ms.
    pub min_pause_ms: f64,
    /// A shorter silence counts as a pause where it lies at a word boundary (within
    /// [`AlignConfig::short_pause_reach_ms`] of where the first warping puts the gap between
    /// two words) and lasts at least this much (ms) longer than the silence our voice makes in
    /// the phones either side of that gap (the closures of stops). Inside a word a silence this
    /// short is a stop's closure.
    pub min_short_pause_ms: f64,
    /// How far (ms) a short pause may lie from the word boundary it is put at.
    pub short_pause_reach_ms: f64,
    /// Silence kept on both signals either side of the speech, ms.
    pub margin_ms: f64,
    /// The recording's speech may last between 1/`max_ratio` and `max_ratio` times our voice's.
    pub max_ratio: f64,
    /// Vocal-tract warps tried on the recording's mel filters.
    pub warps: Vec<f64>,
    /// Whether boundaries are refined on spectral and voicing changes.
    pub refine: bool,
    /// Where the refinement moves a boundary to a voicing onset, it goes this much further (ms;
    /// negative: earlier). Our tracker calls a frame voiced once half its window is periodic,
    /// and a voice's first cycles after a stop or a pause are weak and rough: against the
    /// references of four voices (Festival's slt, ked and kal, espeak-ng) the onsets it finds
    /// come 3-14 ms after theirs, never before.
    pub onset_shift_ms: f64,
    /// The shortest phone, ms.
    pub min_phone_ms: f64,
    /// Weight of the voicing mismatch in the warping's frame distance (phone-class-aware
    /// cost: a vowel of our speech against an unvoiced frame of the recording costs more);
    /// 0 turns it off.
    pub voicing_weight: f32,
    /// Boundaries found again with phone models made from the recording itself.
    pub reestimation: segment::Reestimation,
}

impl Default for AlignConfig {
    fn default() -> Self {
        Self {
            hop_ms: 5.0,
            silence_db: 40.0,
            floor_margin_db: 3.0,
            min_noise_ms: 100.0,
            max_noise_db: 45.0,
            min_pause_ms: 150.0,
            min_short_pause_ms: 80.0,
            short_pause_reach_ms: 70.0,
            margin_ms: 40.0,
            max_ratio: 2.5,
            warps: vec![0.9, 1.0, 1.1, 1.2, 1.3],
            refine: true,
            onset_shift_ms: -8.0,
            min_phone_ms: 10.0,
            voicing_weight: 3.0,
            reestimation: segment::Reestimation::default(),
        }
    }
}

/// A phone (or pause) of the recording.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AlignedPhone {
    /// The phone (`pau` for silence).
    pub phone: Phone,
    /// Start, seconds from the recording's first sample.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
    /// The word it belongs to (index into [`Alignment::words`]); none for pauses.
    pub word: Option<usize>,
}

/// A word of the recording.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AlignedWord {
    /// The word as the front end speaks it.
    pub text: String,
    /// Start, seconds.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
}

/// A recording aligned with its transcript.
#[derive(Debug, Clone)]
pub struct Alignment {
    /// Phones and pauses tiling the recording from 0 to its end.
    pub phones: Vec<AlignedPhone>,
    /// The words, in order.
    pub words: Vec<AlignedWord>,
    /// The recording's length, seconds.
    pub duration_s: f64,
    /// The front end's documents (one per sentence), retimed so that their segments fall
    /// where the recording speaks them; the first starts with the leading silence and the
    /// last ends with the trailing silence, so they last as long as the recording.
    pub documents: Vec<Document>,
    /// The recording's sample rate (the documents' time-line is on its sample grid).
    pub sample_rate: u32,
    /// The vocal-tract warp chosen for the recording.
    pub warp: f64,
    /// How long our voice took for the phones (pauses left out), ms: the neutral tempo the
    /// speaker's is compared with.
    pub neutral_speech_ms: f64,
    /// Notes for the user (front-end warnings, pauses found).
    pub notes: Vec<String>,
}

/// Our voice, ready to align recordings.
pub struct Aligner {
    voice: Box<dyn Synthesizer>,
    prosody: VoiceProsody,
    /// Settings.
    pub config: AlignConfig,
    /// Notes about the voice (a fallback used).
    pub notes: Vec<String>,
}

impl std::fmt::Debug for Aligner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Aligner")
            .field("voice", &self.voice.name())
            .field("config", &self.config)
            .finish()
    }
}

/// Synthetic speech of a run of documents, at the analysis rate, with its layout.
struct Synthetic {
    docs: Vec<Document>,
    layout: Layout,
    features: Features,
    /// Which of its frames are silent, by the recording's rule.
    silence: SilenceMap,
}

/// One signal's frames and the stretch of them that is aligned.
struct Region {
    start: usize,
    end: usize,
}

impl Alignment {
    /// Makes the face show `emotion` while the recording speaks: every word read with the
    /// neutral emotion (all, unless the transcript's markup named emotions) carries it.
    pub fn show_emotion(&mut self, emotion: EmotionPoint) {
        use crate::speech::settings::{ProsodyAttrs, Settings};
        let chain = std::sync::Arc::new(vec![ProsodyAttrs {
            emotion: Some(emotion),
            ..ProsodyAttrs::default()
        }]);
        for doc in &mut self.documents {
            for sentence in doc
                .paragraphs
                .iter_mut()
                .flat_map(|p| p.sentences.iter_mut())
            {
                for phrase in &mut sentence.phrases {
                    for w in phrase.words_mut() {
                        if Settings::of(&w.prosody).emotion == EmotionPoint::NEUTRAL {
                            w.prosody = chain.clone();
                        }
                    }
                }
            }
        }
    }

    /// How long the speaker took for the phones (pauses left out), ms.
    pub fn spoken_ms(&self) -> f64 {
        self.phones
            .iter()
            .filter(|p| p.phone != Phone::Pau)
            .map(|p| (p.end_s - p.start_s) * 1000.0)
            .sum()
    }
}

impl Aligner {
    /// Our voice `name` (as `say --voice` takes it) with the default settings.
    pub fn open(name: &str) -> Result<Aligner, AlignError> {
        let opened = open_voice(name)?;
        let prosody = VoiceProsody::builtin(opened.name())?;
        Ok(Aligner {
            notes: opened.note.iter().cloned().collect(),
            voice: opened.voice,
            prosody,
            config: AlignConfig::default(),
        })
    }

    /// The voice that speaks the transcript.
    pub fn voice_name(&self) -> &str {
        self.voice.name()
    }

    /// Aligns a mono recording with its plain-text transcript.
    pub fn align(&self, recording: &Pcm, transcript: &str) -> Result<Alignment, AlignError> {
        self.align_input(recording, transcript, InputFormat::Text)
    }

    /// Aligns a mono recording with its transcript given as text, SSML or EmotionML.
    pub fn align_input(
        &self,
        recording: &Pcm,
        transcript: &str,
        format: InputFormat,
    ) -> Result<Alignment, AlignError> {
        check_recording(recording)?;
        let mut notes = Vec::new();
        let docs: Vec<Document> =
            sentence_documents(transcript, format, &EmotionPoint::NEUTRAL, &self.prosody)?
                .collect();
        for d in &docs {
            notes.extend(d.warnings.iter().cloned());
        }
        let rec16 = to_analysis_rate(recording)?;
        let c = &self.config;
        let spectra = features::spectra(&rec16, c.hop_ms);
        let noise = Noise::estimate(&spectra);
        let plain = features::from_spectra(&spectra, c.hop_ms, 1.0, c.silence_db);
        let silence = SilenceMap::new(&plain, &spectra.above_noise_db(&noise), c);
        let speech = silence.speech_region().ok_or(AlignError::Silent)?;
        // The noise is heard where the speaker is silent; a recording cut so close around its
        // speech that little silence is left has its quietest sounds taken for noise, and our
        // voice is left clean. So it is where the noise is too quiet to hide anything.
        let around_ms = (speech.start + plain.len() - speech.end) as f64 * c.hop_ms;
        let noise = if around_ms >= c.min_noise_ms && noise.below_speech_db() <= c.max_noise_db {
            noise
        } else {
            Noise::none()
        };
        let first = self.synthesize(docs, &noise)?;
        let (synth_start, synth_end) = first
            .layout
            .speech_span_ms()
            .ok_or(AlignError::NothingToSay)?;
        self.check_duration(&plain, &speech, synth_end - synth_start)?;
        let rec_region = widen(&speech, margin_frames(c), plain.len());
        let warp = self.choose_warp(&spectra, &first, &rec_region);
        let mut rec = features::from_spectra(&spectra, c.hop_ms, warp, c.silence_db);
        let voicing = refine::Voicing::new(&rec16);
        rec.set_voicing(&voicing.periodicity(rec.len(), c.hop_ms), c.voicing_weight);
        let path = self.warp_regions(&rec, &rec_region, &first)?;
        let pauses = silence.pauses(&speech, c);
        let (docs, inserted) = self.pause_pass(first, &path, &rec, &pauses);
        if inserted > 0 {
            notes.push(format!(
                "{inserted} pause(s) the speaker made were placed between words"
            ));
        }
        let second = self.synthesize(docs, &noise)?;
        let path = self.warp_regions(&rec, &rec_region, &second)?;
        let mut bounds = path.boundaries_ms(&second.layout);
        segment::reestimate(&mut bounds, &second.layout, &rec, &c.reestimation);
        if c.refine {
            refine::refine(
                &mut bounds,
                &second.layout,
                &rec,
                &voicing,
                c.onset_shift_ms,
            );
        }
        enforce_min_durations(&mut bounds, c.min_phone_ms);
        Ok(self.finish(recording, second, bounds, warp, notes))
    }

    fn check_duration(
        &self,
        rec: &Features,
        speech: &Region,
        synth_ms: f64,
    ) -> Result<(), AlignError> {
        let rec_s = (speech.end - speech.start) as f64 * rec.hop_ms / 1000.0;
        let expected_s = synth_ms / 1000.0;
        let r = self.config.max_ratio;
        if rec_s > expected_s * r || rec_s < expected_s / r {
            return Err(AlignError::Duration {
                recording_s: rec_s,
                expected_s,
                min_s: expected_s / r,
                max_s: expected_s * r,
            });
        }
        Ok(())
    }

    /// Our voice speaks `docs`; its features are computed with a silent pad either side, and
    /// with the recording's `noise` added at the recording's ratio of speech to noise: our
    /// voice heard in the speaker's room, so that what is too quiet to tell from the noise
    /// there (a weak fricative, the tail of a vowel) is so in both signals.
    fn synthesize(&self, docs: Vec<Document>, noise: &Noise) -> Result<Synthetic, AlignError> {
        let rate = self.voice.sample_rate();
        let pad = (PAD_MS / 1000.0 * f64::from(rate)).round() as usize;
        let mut samples = vec![0.0f32; pad];
        let mut offsets = Vec::with_capacity(docs.len());
        for d in &docs {
            offsets.push((samples.len() - pad) as f64 * 1000.0 / f64::from(rate));
            let pcm = self.voice.synthesize(&d.segments())?;
            samples.extend_from_slice(&pcm.samples);
        }
        samples.extend(std::iter::repeat_n(0.0, pad));
        let layout = Layout::new(&docs, &offsets);
        if layout.speech_span_ms().is_none() {
            return Err(AlignError::NothingToSay);
        }
        let at_rate = resample(&samples, rate, RATE)?;
        let c = &self.config;
        let mut spectra = features::spectra(&at_rate, c.hop_ms);
        let noise = noise.scaled_to(&spectra);
        spectra.add_noise(&noise);
        let mut features = features::from_spectra(&spectra, c.hop_ms, 1.0, c.silence_db);
        let expected = expected_voicing(&layout, features.len(), c.hop_ms);
        features.set_voicing(&expected, c.voicing_weight);
        let silence = SilenceMap::new(&features, &spectra.above_noise_db(&noise), c);
        Ok(Synthetic {
            docs,
            layout,
            features,
            silence,
        })
    }

    /// The synthetic speech's frames that are aligned: its speech with the margin.
    fn synth_region(&self, s: &Synthetic) -> Region {
        let hop = self.config.hop_ms;
        let (a, b) = s.layout.speech_span_ms().unwrap_or((0.0, 0.0));
        let m = margin_frames(&self.config);
        let start = (((a + PAD_MS) / hop).round() as usize).saturating_sub(m);
        let end = ((((b + PAD_MS) / hop).round() as usize) + m).min(s.features.len());
        Region { start, end }
    }

    /// The vocal-tract warp whose coarse alignment costs least.
    fn choose_warp(&self, spectra: &features::Spectra, s: &Synthetic, rec: &Region) -> f64 {
        let c = &self.config;
        let syn = self.synth_region(s);
        let b = s.features.slice(syn.start..syn.end).downsample(4);
        let mut best = (f64::INFINITY, 1.0);
        for &w in &c.warps {
            let f = features::from_spectra(spectra, c.hop_ms, w, c.silence_db);
            let a = f.slice(rec.start..rec.end).downsample(4);
            if let Some(p) = dtw::warp(&a, &b) {
                if p.cost < best.0 {
                    best = (p.cost, w);
                }
            }
        }
        best.1
    }

    fn warp_regions(
        &self,
        rec: &Features,
        rec_region: &Region,
        s: &Synthetic,
    ) -> Result<RegionPath, AlignError> {
        let syn = self.synth_region(s);
        let a = rec.slice(rec_region.start..rec_region.end);
        let b = s.features.slice(syn.start..syn.end);
        let path = dtw::warp(&a, &b).ok_or(AlignError::NoPath)?;
        Ok(RegionPath {
            rows: path.map_rows(a.len()),
            columns: path.map_columns(b.len()),
            rec_start: rec_region.start,
            syn_start: syn.start,
            hop_ms: self.config.hop_ms,
        })
    }

    /// Puts the speaker's pauses at word boundaries and drops predicted pauses the speaker did
    /// not make. Returns the edited documents and how many pauses were inserted.
    ///
    /// A pause goes to the word boundary the first path maps nearest to it. Where the path
    /// absorbed the pause by stretching a short word into it, the boundaries either side of that
    /// word map almost equally near; then each of them is tried: the synthetic speech around it,
    /// with as much silence put in there, is warped against the recording around the pause, and
    /// the cheapest fit wins.
    fn pause_pass(
        &self,
        s: Synthetic,
        path: &RegionPath,
        rec: &Features,
        pauses: &[(f64, f64)],
    ) -> (Vec<Document>, usize) {
        let layout = &s.layout;
        let words = layout.words.len();
        // Each gap after a word (but the last) on the recording's time-line.
        let gaps: Vec<(f64, f64)> = (0..words.saturating_sub(1))
            .map(|w| {
                let end = layout.slots[layout.words[w].last].end_ms;
                let next = layout.slots[layout.words[w + 1].first].start_ms;
                (path.to_recording_ms(end), path.to_recording_ms(next))
            })
            .collect();
        let mut wanted: Vec<Option<f64>> = vec![None; gaps.len()];
        let c = &self.config;
        let synthetic_silence = &s.silence;
        for &(ps, pe) in pauses {
            let short = pe - ps < c.min_pause_ms;
            let reach = if short {
                c.short_pause_reach_ms
            } else {
                MAX_PAUSE_SHIFT_MS
            };
            let mut near: Vec<(usize, f64)> = gaps
                .iter()
                .enumerate()
                .map(|(w, &(gs, ge))| (w, interval_distance(ps, pe, gs, ge)))
                .filter(|&(_, d)| d <= reach)
                .collect();
            near.sort_by(|a, b| a.1.total_cmp(&b.1));
            let Some(&(nearest, d)) = near.first() else {
                continue;
            };
            if short {
                // The silence our voice makes there itself (the closures of stops either side
                // of the boundary) does not make a pause; what the speaker adds to it may.
                let explained = [layout.words[nearest].last, layout.words[nearest + 1].first]
                    .iter()
                    .map(|&k| {
                        let slot = &layout.slots[k];
                        synthetic_silence.silent_ms(slot.start_ms + PAD_MS, slot.end_ms + PAD_MS)
                    })
                    .sum::<f64>();
                if pe - ps - explained < c.min_short_pause_ms {
                    continue;
                }
            }
            let rivals: Vec<usize> = near
                .iter()
                .filter(|r| r.1 <= d + RIVAL_GAP_MS)
                .map(|r| r.0)
                .collect();
            let w = if rivals.len() > 1 {
                self.likeliest_gap(&s, path, rec, (ps, pe), &rivals)
                    .unwrap_or(nearest)
            } else {
                nearest
            };
            *wanted[w].get_or_insert(0.0) += pe - ps;
        }
        let mut docs = s.docs;
        let mut inserted = 0;
        for (w, want) in wanted.iter().enumerate() {
            let had = layout.pause_after(w).is_some();
            match (had, want) {
                (_, Some(d)) => {
                    if !had {
                        inserted += 1;
                    }
                    layout::set_pause_after(&mut docs, w, Some(*d));
                }
                (true, None) => layout::set_pause_after(&mut docs, w, None),
                (false, None) => {}
            }
        }
        (docs, inserted)
    }

    /// Of the word boundaries `rivals`, the one where the pause `ps..pe` (ms on the recording)
    /// fits the recording best; `None` when none can be tried.
    fn likeliest_gap(
        &self,
        s: &Synthetic,
        path: &RegionPath,
        rec: &Features,
        (ps, pe): (f64, f64),
        rivals: &[usize],
    ) -> Option<usize> {
        let hop = self.config.hop_ms;
        let frame = |ms: f64| (ms / hop).round().max(0.0) as usize;
        let region_end = path.rec_start + path.rows.len();
        let ra = frame(ps - RIVAL_CONTEXT_MS).clamp(path.rec_start, region_end);
        let rb = frame(pe + RIVAL_CONTEXT_MS).min(region_end);
        // The synthetic frames the path matches with those: the same words.
        let sa = frame(path.to_synthetic_ms(ra as f64 * hop) + PAD_MS);
        let sb = frame(path.to_synthetic_ms(rb as f64 * hop) + PAD_MS).min(s.features.len());
        if rb < ra + 4 || sb < sa + 4 {
            return None;
        }
        let recording = rec.slice(ra..rb);
        // A frame of the silent pad before the synthetic speech.
        let silence = frame(PAD_MS / 2.0);
        let count = frame(pe - ps);
        rivals
            .iter()
            .filter_map(|&w| {
                let end = s.layout.slots[s.layout.words[w].last].end_ms;
                let at = frame(end + PAD_MS);
                if at <= sa || at >= sb {
                    return None;
                }
                let synthetic = s.features.with_silence(sa..sb, at, silence, count);
                dtw::warp(&recording, &synthetic).map(|p| (w, p.cost))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(w, _)| w)
    }

    fn finish(
        &self,
        recording: &Pcm,
        s: Synthetic,
        bounds: Vec<f64>,
        warp: f64,
        notes: Vec<String>,
    ) -> Alignment {
        let duration_ms = recording.duration_ms();
        let layout = &s.layout;
        let mut phones = Vec::with_capacity(layout.slots.len() + 2);
        let lead = bounds
            .first()
            .copied()
            .unwrap_or(0.0)
            .clamp(0.0, duration_ms);
        let tail_start = bounds
            .last()
            .copied()
            .unwrap_or(0.0)
            .clamp(lead, duration_ms);
        push_phone(&mut phones, Phone::Pau, 0.0, lead, None);
        for (k, slot) in layout.slots.iter().enumerate() {
            let (a, b) = (bounds[k], bounds[k + 1]);
            push_phone(&mut phones, slot.phone, a, b, slot.word);
        }
        push_phone(&mut phones, Phone::Pau, tail_start, duration_ms, None);
        let words = layout
            .words
            .iter()
            .map(|w| AlignedWord {
                text: w.text.clone(),
                start_s: bounds[w.first] / 1000.0,
                end_s: bounds[w.last + 1] / 1000.0,
            })
            .collect();
        let durations: Vec<f64> = bounds.windows(2).map(|w| w[1] - w[0]).collect();
        let neutral_speech_ms = layout
            .slots
            .iter()
            .filter(|s| s.phone != Phone::Pau)
            .map(|s| s.end_ms - s.start_ms)
            .sum();
        let mut documents = s.docs;
        layout::retime(&mut documents, &durations);
        layout::frame_with_silence(&mut documents, lead, duration_ms - tail_start);
        Alignment {
            phones,
            words,
            duration_s: duration_ms / 1000.0,
            documents,
            sample_rate: recording.sample_rate,
            warp,
            neutral_speech_ms,
            notes,
        }
    }
}

/// Silence added before and after the synthetic speech, ms.
const PAD_MS: f64 = 100.0;
/// How far (ms) a pause of the recording may lie from the word boundary it is put at.
const MAX_PAUSE_SHIFT_MS: f64 = 250.0;
/// Word boundaries this much farther (ms) from a pause than the nearest are tried too.
const RIVAL_GAP_MS: f64 = 100.0;
/// The recording either side of a pause that its candidate places are tried on, ms.
const RIVAL_CONTEXT_MS: f64 = 400.0;

/// How voiced each frame of the synthetic speech (padded) is expected to be, from the class
/// of the phone under way.
fn expected_voicing(layout: &Layout, n: usize, hop_ms: f64) -> Vec<f32> {
    let mut out = vec![0.0f32; n];
    for s in &layout.slots {
        let a = ((s.start_ms + PAD_MS) / hop_ms).round().max(0.0) as usize;
        let b = (((s.end_ms + PAD_MS) / hop_ms).round() as usize).min(n);
        let v = refine::expected_voicing(s.phone);
        for x in out.iter_mut().take(b).skip(a) {
            *x = v;
        }
    }
    out
}

fn margin_frames(c: &AlignConfig) -> usize {
    (c.margin_ms / c.hop_ms).round() as usize
}

fn widen(r: &Region, by: usize, len: usize) -> Region {
    Region {
        start: r.start.saturating_sub(by),
        end: (r.end + by).min(len),
    }
}

fn interval_distance(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    if a1 < b0 {
        b0 - a1
    } else if b1 < a0 {
        a0 - b1
    } else {
        0.0
    }
}

fn push_phone(
    out: &mut Vec<AlignedPhone>,
    phone: Phone,
    a_ms: f64,
    b_ms: f64,
    word: Option<usize>,
) {
    if b_ms <= a_ms {
        return;
    }
    if phone == Phone::Pau {
        if let Some(last) = out.last_mut().filter(|p| p.phone == Phone::Pau) {
            last.end_s = b_ms / 1000.0;
            return;
        }
    }
    out.push(AlignedPhone {
        phone,
        start_s: a_ms / 1000.0,
        end_s: b_ms / 1000.0,
        word,
    });
}

fn check_recording(recording: &Pcm) -> Result<(), AlignError> {
    if recording.sample_rate < 4_000 || recording.sample_rate > 1_000_000 {
        return Err(AlignError::BadRate(recording.sample_rate));
    }
    if recording.samples.is_empty() {
        return Err(AlignError::EmptyRecording);
    }
    if recording.samples.iter().any(|s| !s.is_finite()) {
        return Err(AlignError::NotFinite);
    }
    Ok(())
}

fn to_analysis_rate(recording: &Pcm) -> Result<Vec<f32>, AlignError> {
    Ok(resample(&recording.samples, recording.sample_rate, RATE)?)
}

/// Which frames of the recording are silent.
struct SilenceMap {
    silent: Vec<bool>,
    hop_ms: f64,
}

impl SilenceMap {
    /// A frame is silent where it lies more than `silence_db` under the loudest, or less than
    /// `floor_margin_db` above the noise in the speech band (`above_noise_db`, per frame).
    fn new(f: &Features, above_noise_db: &[f32], c: &AlignConfig) -> SilenceMap {
        SilenceMap {
            silent: f
                .energy_db
                .iter()
                .zip(above_noise_db)
                .map(|(&e, &n)| e < -c.silence_db || n < c.floor_margin_db)
                .collect(),
            hop_ms: f.hop_ms,
        }
    }

    /// How much of `start_ms..end_ms` is silent, ms.
    fn silent_ms(&self, start_ms: f64, end_ms: f64) -> f64 {
        let frame = |ms: f64| ((ms / self.hop_ms).round().max(0.0) as usize).min(self.silent.len());
        let (a, b) = (frame(start_ms), frame(end_ms));
        self.silent[a..b.max(a)].iter().filter(|s| **s).count() as f64 * self.hop_ms
    }

    /// From the first to the last frame of sound.
    fn speech_region(&self) -> Option<Region> {
        let start = self.silent.iter().position(|s| !s)?;
        let end = self.silent.iter().rposition(|s| !s)? + 1;
        Some(Region { start, end })
    }

    /// Silent runs inside the speech that may be pauses (at least `min_pause_ms`, or
    /// `min_short_pause_ms` if that is shorter), as (start, end) ms.
    fn pauses(&self, speech: &Region, c: &AlignConfig) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut run: Option<usize> = None;
        for i in speech.start..speech.end {
            match (self.silent[i], run) {
                (true, None) => run = Some(i),
                (false, Some(s)) => {
                    let (a, b) = (s as f64 * self.hop_ms, i as f64 * self.hop_ms);
                    if b - a >= c.min_pause_ms.min(c.min_short_pause_ms) {
                        out.push((a, b));
                    }
                    run = None;
                }
                _ => {}
            }
        }
        out
    }
}

/// A warping path between a region of the recording and one of the synthetic speech.
struct RegionPath {
    /// For each recording frame of the region, the mean synthetic frame (region-relative).
    rows: Vec<f64>,
    /// For each synthetic frame of the region, the mean recording frame (region-relative).
    columns: Vec<f64>,
    rec_start: usize,
    syn_start: usize,
    hop_ms: f64,
}

fn interpolate(map: &[f64], x: f64) -> f64 {
    if map.is_empty() {
        return 0.0;
    }
    let x = x.clamp(0.0, (map.len() - 1) as f64);
    let k = x.floor() as usize;
    let frac = x - k as f64;
    match map.get(k + 1) {
        Some(next) => map[k] * (1.0 - frac) + next * frac,
        None => map[k],
    }
}

impl RegionPath {
    /// A time of the synthetic speech (ms, unpadded) on the recording (ms).
    fn to_recording_ms(&self, t_ms: f64) -> f64 {
        let x = (t_ms + PAD_MS) / self.hop_ms - self.syn_start as f64;
        (interpolate(&self.columns, x) + self.rec_start as f64) * self.hop_ms
    }

    /// A time of the recording (ms) on the synthetic speech (ms, unpadded).
    fn to_synthetic_ms(&self, t_ms: f64) -> f64 {
        let x = t_ms / self.hop_ms - self.rec_start as f64;
        (interpolate(&self.rows, x) + self.syn_start as f64) * self.hop_ms - PAD_MS
    }

    /// Every slot boundary (each slot's start, then the last one's end) on the recording.
    fn boundaries_ms(&self, layout: &Layout) -> Vec<f64> {
        let mut out: Vec<f64> = layout
            .slots
            .iter()
            .map(|s| self.to_recording_ms(s.start_ms))
            .collect();
        if let Some(last) = layout.slots.last() {
            out.push(self.to_recording_ms(last.end_ms));
        }
        out
    }
}

/// Makes boundaries non-decreasing with every phone at least `min_ms` long where there is
/// room, moving as little as possible.
fn enforce_min_durations(bounds: &mut [f64], min_ms: f64) {
    for k in 1..bounds.len() {
        if bounds[k] < bounds[k - 1] + min_ms {
            bounds[k] = bounds[k - 1] + min_ms;
        }
    }
    // Pushed past the end: pull back from the right, keeping the last boundary.
    let n = bounds.len();
    if n < 2 {
        return;
    }
    for k in (1..n - 1).rev() {
        if bounds[k] > bounds[k + 1] - min_ms {
            bounds[k] = (bounds[k + 1] - min_ms).max(bounds[k - 1]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundaries_keep_their_order_and_a_minimum_length() {
        let mut b = vec![0.0, 5.0, 4.0, 30.0, 31.0, 100.0];
        enforce_min_durations(&mut b, 10.0);
        for w in b.windows(2) {
            assert!(w[1] - w[0] >= 10.0 - 1e-9, "{b:?}");
        }
        assert_eq!(b[0], 0.0);
        assert_eq!(b[5], 100.0);
    }

    #[test]
    fn bad_recordings_are_refused_before_any_work() {
        let empty = Pcm {
            sample_rate: 16_000,
            samples: Vec::new(),
        };
        assert!(matches!(
            check_recording(&empty),
            Err(AlignError::EmptyRecording)
        ));
        let nan = Pcm {
            sample_rate: 16_000,
            samples: vec![f32::NAN; 10],
        };
        assert!(matches!(check_recording(&nan), Err(AlignError::NotFinite)));
        let slow = Pcm {
            sample_rate: 0,
            samples: vec![0.0; 10],
        };
        assert!(matches!(
            check_recording(&slow),
            Err(AlignError::BadRate(0))
        ));
    }
}
