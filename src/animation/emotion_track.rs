//! The emotion track: the emotion spans of an utterance (several emotions in one utterance
//! are allowed) as a smooth trajectory of expression controls, with the idle emotion before
//! and after speech.
//!
//! Every change of emotion is a raised-cosine transition of `transition_ms`: centred on the
//! boundary between two spans inside the utterance, starting with the speech when the first
//! span differs from the idle emotion (the face was idle until the audio started), and starting
//! at the end of the audio on the way back to idle. Both the expression (each span's blend) and
//! the emotion point (which modulates behaviour) follow the same transitions, so the face
//! never jumps.
//!
//! ```
//! use talking_head::animation::emotion_track::EmotionTrack;
//! use talking_head::emotion::{BlendRule, EmotionModel, EmotionPoint};
//! use talking_head::speech::document::EmotionSpan;
//! let model = EmotionModel::builtin().unwrap();
//! let joy = model.parse_point("joy").unwrap();
//! let spans = [EmotionSpan { start_ms: 0.0, end_ms: 1000.0, emotion: joy }];
//! let track = EmotionTrack::new(&spans, EmotionPoint::NEUTRAL, 1000.0, 300.0, &model, BlendRule::Continuous);
//! assert_eq!(track.point_at(0.0), EmotionPoint::NEUTRAL);
//! assert_eq!(track.point_at(500.0), joy);
//! assert_eq!(track.point_at(1400.0), EmotionPoint::NEUTRAL);
//! ```

use crate::controls::{FaceControls, CONTROL_COUNT};
use crate::curves::raised_cosine;
use crate::emotion::{BlendRule, EmotionModel, EmotionPoint};
use crate::speech::document::EmotionSpan;

#[derive(Debug, Clone)]
struct Step {
    start_ms: f64,
    length_ms: f64,
    delta_controls: [f32; CONTROL_COUNT],
    delta_point: [f64; 3],
    to: (EmotionPoint, FaceControls),
}

/// A smooth trajectory of expressions and emotion points over an utterance.
#[derive(Debug, Clone)]
pub struct EmotionTrack {
    idle_controls: FaceControls,
    idle: EmotionPoint,
    steps: Vec<Step>,
}

impl EmotionTrack {
    /// The track of spans over an utterance lasting `duration_ms`, idle before and after.
    pub fn new(
        spans: &[EmotionSpan],
        idle: EmotionPoint,
        duration_ms: f64,
        transition_ms: f64,
        model: &EmotionModel,
        rule: BlendRule,
    ) -> EmotionTrack {
        let blend = |p: &EmotionPoint| model.blend(p, rule).controls;
        let idle_controls = blend(&idle);
        let mut steps = Vec::new();
        let mut current = (idle, idle_controls);
        let mut push = |start_ms: f64,
                        to: (EmotionPoint, FaceControls),
                        from: (EmotionPoint, FaceControls)| {
            let mut delta_controls = [0.0f32; CONTROL_COUNT];
            for (i, d) in delta_controls.iter_mut().enumerate() {
                *d = to.1.as_slice()[i] - from.1.as_slice()[i];
            }
            steps.push(Step {
                start_ms,
                length_ms: transition_ms.max(1.0),
                delta_controls,
                delta_point: [
                    to.0.activation - from.0.activation,
                    to.0.evaluation - from.0.evaluation,
                    to.0.power - from.0.power,
                ],
                to,
            });
        };
        for (i, span) in spans.iter().enumerate() {
            if span.emotion == current.0 {
                continue;
            }
            let next = (span.emotion, blend(&span.emotion));
            let start = if i == 0 {
                span.start_ms
            } else {
                span.start_ms - transition_ms / 2.0
            };
            push(start, next, current);
            current = next;
        }
        if current.0 != idle {
            push(duration_ms, (idle, idle_controls), current);
        }
        EmotionTrack {
            idle_controls,
            idle,
            steps,
        }
    }

    fn weights(&self, t: f64) -> impl Iterator<Item = (f64, &Step)> + '_ {
        self.steps
            .iter()
            .map(move |s| (1.0 - raised_cosine(t - s.start_ms, s.length_ms), s))
            .filter(|(w, _)| *w > 0.0)
    }

    /// When every transition that has started is complete, the emotion reached (exactly).
    fn settled(&self, t: f64) -> Option<(EmotionPoint, FaceControls)> {
        let mut last = (self.idle, self.idle_controls);
        for s in &self.steps {
            if t < s.start_ms {
                break;
            }
            if t < s.start_ms + s.length_ms {
                return None;
            }
            last = s.to;
        }
        Some(last)
    }

    /// The expression controls at t.
    pub fn controls_at(&self, t: f64) -> FaceControls {
        if let Some((_, c)) = self.settled(t) {
            return c;
        }
        let mut v = *self.idle_controls.as_slice();
        for (w, s) in self.weights(t) {
            for (x, d) in v.iter_mut().zip(s.delta_controls.iter()) {
                *x += w as f32 * d;
            }
        }
        FaceControls::from_values(v)
    }

    /// The emotion point at t.
    pub fn point_at(&self, t: f64) -> EmotionPoint {
        if let Some((p, _)) = self.settled(t) {
            return p;
        }
        let mut p = [self.idle.activation, self.idle.evaluation, self.idle.power];
        let mut any = false;
        for (w, s) in self.weights(t) {
            any = true;
            for (x, d) in p.iter_mut().zip(s.delta_point.iter()) {
                *x += w * d;
            }
        }
        if any {
            EmotionPoint::new(p[0], p[1], p[2])
        } else {
            self.idle
        }
    }
}
