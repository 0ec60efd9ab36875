//! How far the six basic expressions move the face: each basic at full intensity (the word's
//! own point, as `talking-head simulate --emotion E` poses it: the continuous rule, 2 s from
//! rest), measured on the simulated landmarks in the head frame, in millimetres, against the
//! least motion that makes the expression read at a glance (FACS prototypes, REFERENCE §3).
//!
//! Positive "up" is +Y, "out" (of the mouth corners) is away from the midline, "together" is
//! how much closer the two inner brows come.

use glam::Vec3;
use std::sync::{Arc, OnceLock};
use talking_head::emotion::{BlendRule, EmotionModel};
use talking_head::face::{FaceState, HeadModel, Simulator};

fn head() -> Arc<HeadModel> {
    static HEAD: OnceLock<Arc<HeadModel>> = OnceLock::new();
    HEAD.get_or_init(|| Arc::new(HeadModel::builtin().expect("built-in head")))
        .clone()
}

/// A basic expression posed as `simulate --emotion WORD` poses it.
struct Posed {
    rest: FaceState,
    face: FaceState,
}

fn pose(word: &str) -> Posed {
    let model = EmotionModel::builtin().expect("emotions");
    let point = model.parse_point(word).expect(word);
    let controls = model.blend(&point, BlendRule::Continuous).controls;
    let mut sim = Simulator::new(head()).expect("simulator");
    let rest = sim.rest_state();
    let mut face = sim.rest_state();
    // `simulate`'s default: 2 s, 80 steps of 25 ms.
    let steps = (2.0 / sim.dt()).round() as usize;
    for _ in 0..steps {
        let report = sim.step(&mut face, &controls);
        assert!(!report.rolled_back, "{word}: a step was rolled back");
    }
    Posed { rest, face }
}

impl Posed {
    fn at(s: &FaceState, name: &str) -> Vec3 {
        s.landmark(&head(), name).expect(name) * 1000.0
    }

    /// A landmark's displacement from rest, mm.
    fn d(&self, name: &str) -> Vec3 {
        Self::at(&self.face, name) - Self::at(&self.rest, name)
    }

    /// The mean displacement of a left/right pair, mirrored so that +x is outward.
    fn pair(&self, stem: &str) -> Vec3 {
        let (l, r) = (self.d(&format!("{stem}_l")), self.d(&format!("{stem}_r")));
        Vec3::new(0.5 * (l.x - r.x), 0.5 * (l.y + r.y), 0.5 * (l.z + r.z))
    }

    /// How much closer two landmarks came, mm.
    fn closer(&self, a: &str, b: &str) -> f32 {
        (Self::at(&self.rest, a) - Self::at(&self.rest, b)).length()
            - (Self::at(&self.face, a) - Self::at(&self.face, b)).length()
    }

    /// The red lips' height: from the upper lip's vermilion border to the lower one's, mm.
    fn red_lips(s: &FaceState) -> f32 {
        Self::at(s, "upper_lip_margin").y - Self::at(s, "lower_lip_margin").y
    }

    /// The skin on the side of the nose below its root, on both sides: the skin node nearest
    /// the point 10 mm to the side of the line from the nasion to the end of the nasal bones,
    /// 40 % of the way down. Its mean upward motion, mm.
    fn nose_side_up(&self) -> f32 {
        let h = head();
        let root = h.landmark("nasion").expect("nasion");
        let end = h.landmark("end_of_nasals").expect("end_of_nasals");
        let p = root.lerp(end, 0.4);
        let mut up = 0.0;
        for side in [1.0f32, -1.0] {
            let node = h.skin.nearest_node(p + Vec3::X * (side * 0.010)) as usize;
            up += 0.5 * (self.face.skin[node].y - self.rest.skin[node].y) * 1000.0;
        }
        up
    }
}

/// Collects every shortfall so that one run names all of them.
fn check(word: &str, figures: &[(&str, f32, f32)]) {
    let table: Vec<String> = figures
        .iter()
        .map(|(what, got, least)| format!("{what} {got:.2} mm (at least {least})"))
        .collect();
    let short: Vec<&String> = figures
        .iter()
        .zip(&table)
        .filter(|((_, got, least), _)| got < least)
        .map(|(_, line)| line)
        .collect();
    eprintln!("{word}: {}", table.join(", "));
    assert!(
        short.is_empty(),
        "{word}: {} short of the mark; all: {}",
        short
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        table.join(", ")
    );
}

#[test]
fn joy_lifts_the_corners_and_cheeks_and_narrows_the_eyes_from_below() {
    let p = pose("joy");
    let corners = p.pair("mouth_corner");
    check(
        "joy",
        &[
            ("mouth corners up", corners.y, 4.0),
            ("mouth corners outward", corners.x, 3.0),
            ("cheeks up (suborbital)", p.pair("suborbital").y, 2.5),
            (
                "cheeks up (inferior malar)",
                p.pair("inferior_malar").y,
                2.5,
            ),
            ("lower lids up (AU6)", p.pair("lower_lid").y, 1.5),
            // The upper lip rises off the lower one, over the upper teeth.
            ("upper lip up", p.d("upper_lip_mid").y, 1.5),
            (
                "lips apart",
                Posed::at(&p.face, "upper_lip_mid").y - Posed::at(&p.face, "lower_lip_mid").y,
                2.0,
            ),
        ],
    );
}

#[test]
fn sadness_raises_the_inner_brows_lowers_the_corners_and_lifts_the_chin() {
    let p = pose("sadness");
    check(
        "sadness",
        &[
            ("inner brows up", p.pair("brow_inner").y, 3.0),
            (
                "inner brows together",
                p.closer("brow_inner_l", "brow_inner_r"),
                0.5,
            ),
            ("mouth corners down", -p.pair("mouth_corner").y, 2.0),
            ("chin boss up (AU17)", p.d("chin").y, 1.5),
            ("upper lids down", -p.pair("upper_lid").y, 1.0),
        ],
    );
}

#[test]
fn anger_lowers_and_knits_the_brows_tightens_the_lids_and_presses_the_lips() {
    let p = pose("anger");
    let lids = p.pair("upper_lid").y.max(p.pair("lower_lid").y);
    check(
        "anger",
        &[
            ("inner brows down", -p.pair("brow_inner").y, 3.0),
            (
                "inner brows together (AU4)",
                p.closer("brow_inner_l", "brow_inner_r"),
                3.0,
            ),
            ("upper lids raised or lower lids tightened", lids, 1.0),
            (
                "red lips thinner (AU23/24)",
                Posed::red_lips(&p.rest) - Posed::red_lips(&p.face),
                2.0,
            ),
        ],
    );
}

#[test]
fn fear_raises_and_draws_the_brows_widens_the_eyes_and_stretches_the_lips() {
    let p = pose("fear");
    let chin_down = -p.d("chin").y;
    check(
        "fear",
        &[
            ("inner brows up", p.pair("brow_inner").y, 4.0),
            ("outer brows up", p.pair("brow_outer").y, 4.0),
            (
                "inner brows together",
                p.closer("brow_inner_l", "brow_inner_r"),
                1.5,
            ),
            ("upper lids up (AU5)", p.pair("upper_lid").y, 2.0),
            (
                "mouth corners outward (AU20)",
                p.pair("mouth_corner").x,
                3.0,
            ),
            ("jaw open (chin down)", chin_down, 2.0),
        ],
    );
    // Slightly open: the mouth of fear is not the gape of surprise.
    let surprise = pose("surprise");
    assert!(
        chin_down < -surprise.d("chin").y,
        "fear's jaw ({chin_down:.1} mm) opens less than surprise's"
    );
}

#[test]
fn disgust_raises_the_upper_lip_wrinkles_the_nose_and_lowers_the_brows() {
    let p = pose("disgust");
    check(
        "disgust",
        &[
            ("upper lip up (AU10)", p.d("upper_lip_mid").y, 3.5),
            ("upper lip's border up", p.d("upper_lip_margin").y, 3.5),
            ("skin beside the nose root up (AU9)", p.nose_side_up(), 2.0),
            ("inner brows down", -p.pair("brow_inner").y, 1.5),
            ("lower lip down (AU16)", -p.d("lower_lip_mid").y, 1.0),
            ("lower lip out", p.d("lower_lip_mid").z, 0.0),
        ],
    );
}

#[test]
fn surprise_raises_the_brows_and_upper_lids_and_drops_the_jaw() {
    let p = pose("surprise");
    check(
        "surprise",
        &[
            ("inner brows up", p.pair("brow_inner").y, 6.0),
            ("outer brows up", p.pair("brow_outer").y, 6.0),
            ("upper lids up (AU5)", p.pair("upper_lid").y, 2.0),
            ("jaw dropped (chin down)", -p.d("chin").y, 10.0),
        ],
    );
}
