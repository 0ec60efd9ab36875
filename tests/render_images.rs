//! Rendered pixels, on whatever adapter wgpu finds (Mesa's lavapipe on CI): golden images of the
//! simulated neutral face and the six basic expressions (front and three-quarter), and pictures that must differ where they should
//! (expressions, cameras, debug views, gaze, lids, tints, teeth, the inside of the mouth).
//!
//! Regenerate the golden images (after a deliberate change of the look) with
//! `TALKING_HEAD_BLESS=1 cargo test --release --test render_images`, then look at them.

use glam::Vec3;
use image::RgbaImage;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};
use talking_head::controls::{Control, FaceControls};
use talking_head::emotion::{BlendRule, EmotionModel};
use talking_head::face::{HeadModel, Simulator};
use talking_head::render::*;

/// Golden images may differ by this much (software renderers vary a little across versions):
/// mean absolute difference in 8-bit steps, and the fraction of pixels off by more than
/// `GOLDEN_PIXEL_THRESHOLD` in some channel.
const GOLDEN_MEAN_ABS: f64 = 1.5;
const GOLDEN_DIFFERING_FRACTION: f64 = 0.01;
const GOLDEN_PIXEL_THRESHOLD: u8 = 24;

struct Fixture {
    gpu: Gpu,
    renderer: Renderer,
    target: OffscreenTarget,
    head: HeadMesh,
    look: Look,
}

/// The graphics device, shared by every test.
fn gpu() -> Gpu {
    static G: OnceLock<Gpu> = OnceLock::new();
    G.get_or_init(|| {
        Gpu::new(&GpuOptions::from_env()).unwrap_or_else(|e| {
            panic!("these tests need a graphics adapter (a software one will do): {e}")
        })
    })
    .clone()
}

/// The built-in head model (MakeHuman's hm08 as the face module builds it).
fn model() -> &'static Arc<HeadModel> {
    static M: OnceLock<Arc<HeadModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(HeadModel::builtin().expect("built-in head")))
}

/// The face simulated from rest under `controls` until it has settled, as `render --emotion`
/// draws it.
fn settled_controls(controls: &FaceControls) -> FrameState {
    static SIM: OnceLock<Mutex<Simulator>> = OnceLock::new();
    let mut sim = SIM
        .get_or_init(|| Mutex::new(Simulator::new(model().clone()).expect("simulator")))
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    let state = face_adapter::settle(&mut sim, controls, face_adapter::SETTLE_S);
    face_adapter::simulated_frame(&sim, &state).expect("frame")
}

/// The settled face of an emotion word (its blended expression), computed once per word.
fn settled(emotion: &str) -> FrameState {
    static CACHE: OnceLock<Mutex<HashMap<String, FrameState>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(f) = cache.lock().unwrap_or_else(|p| p.into_inner()).get(emotion) {
        return f.clone();
    }
    let emotions = EmotionModel::builtin().expect("emotions");
    let point = emotions.parse_point(emotion).expect("emotion word");
    let controls = emotions.blend(&point, BlendRule::default()).controls;
    let frame = settled_controls(&controls);
    cache
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .insert(emotion.to_string(), frame.clone());
    frame
}

fn make_fixture(head: HeadMesh) -> Mutex<Fixture> {
    let gpu = gpu();
    let look = Look::builtin().expect("built-in look");
    let (renderer, _) = Renderer::offscreen(&gpu, look.clone(), &head).expect("renderer");
    let target = OffscreenTarget::new(&gpu.device, 512, 512).expect("target");
    Mutex::new(Fixture {
        gpu,
        renderer,
        target,
        head,
        look,
    })
}

/// One renderer for the real head, for the whole test binary (building pipelines and painting
/// the skin takes a second or two on a software renderer); tests take turns.
fn fixture() -> MutexGuard<'static, Fixture> {
    static F: OnceLock<Mutex<Fixture>> = OnceLock::new();
    F.get_or_init(|| make_fixture(face_adapter::head_mesh(model())))
        .lock()
        .unwrap_or_else(|p| p.into_inner())
}

/// The shared device, look and real head, for a test that builds renderers of its own (the
/// shared renderer is let go at once, so other tests are not held up).
fn real_head_parts() -> (Gpu, Look, HeadMesh) {
    let f = fixture();
    (f.gpu.clone(), f.look.clone(), f.head.clone())
}

/// The procedural stand-in head, which can be deformed without a simulation (lids, smile,
/// brows) and cut open.
fn stand_in() -> MutexGuard<'static, Fixture> {
    static F: OnceLock<Mutex<Fixture>> = OnceLock::new();
    F.get_or_init(|| make_fixture(procedural_head()))
        .lock()
        .unwrap_or_else(|p| p.into_inner())
}

impl Fixture {
    fn camera(&self, preset: CameraPreset) -> Camera {
        Camera::framing(&self.head, preset, &self.look.cameras)
    }

    fn render(&mut self, frame: &FrameState, view: &View) -> RgbaImage {
        self.renderer
            .render_image(&self.gpu, &mut self.target, frame, view)
            .expect("render")
    }

    fn front(&mut self, frame: &FrameState) -> RgbaImage {
        let view = View::new(self.camera(CameraPreset::Front));
        self.render(frame, &view)
    }

    /// Where a head-frame point lands in a 512×512 front image.
    fn project(&self, p: Vec3) -> (f32, f32) {
        let cam = self.camera(CameraPreset::Front);
        let clip = cam.view_projection(1.0) * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        ((ndc.x * 0.5 + 0.5) * 512.0, (0.5 - ndc.y * 0.5) * 512.0)
    }
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

/// Compares with the stored golden image, or stores it when `TALKING_HEAD_BLESS` is set.
fn check_golden(name: &str, image: &RgbaImage) {
    let path = golden_path(name);
    if std::env::var_os("TALKING_HEAD_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().expect("folder")).expect("golden folder");
        image.save(&path).expect("write golden");
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "no golden image {} ({e}); create it with TALKING_HEAD_BLESS=1 cargo test --release --test render_images",
                path.display()
            )
        })
        .to_rgba8();
    let d = image_difference(image, &golden, GOLDEN_PIXEL_THRESHOLD).expect("same size");
    if !d.within(GOLDEN_MEAN_ABS, GOLDEN_DIFFERING_FRACTION) {
        let out = std::env::temp_dir().join(format!("talking-head-{name}-actual.png"));
        let _ = image.save(&out);
        panic!(
            "{name} differs from its golden image: mean {:.2} (limit {GOLDEN_MEAN_ABS}), {:.2}% of pixels (limit {:.2}%); this render is in {}",
            d.mean_abs,
            d.differing_fraction * 100.0,
            GOLDEN_DIFFERING_FRACTION * 100.0,
            out.display()
        );
    }
}

/// Mean colour (0-255) of the square of half-size `r` around (x, y).
fn mean_rgb(img: &RgbaImage, (x, y): (f32, f32), r: i32) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    let mut n = 0.0f64;
    for dy in -r..=r {
        for dx in -r..=r {
            let (px, py) = (x as i32 + dx, y as i32 + dy);
            if px >= 0 && py >= 0 && (px as u32) < img.width() && (py as u32) < img.height() {
                let p = img.get_pixel(px as u32, py as u32).0;
                for c in 0..3 {
                    sum[c] += p[c] as f64;
                }
                n += 1.0;
            }
        }
    }
    sum.map(|s| s / n.max(1.0))
}

/// Mean absolute difference of two images inside the square of half-size `r` around a point.
fn region_difference(a: &RgbaImage, b: &RgbaImage, (x, y): (f32, f32), r: i32) -> f64 {
    let mut sum = 0.0f64;
    let mut n = 0.0f64;
    for dy in -r..=r {
        for dx in -r..=r {
            let (px, py) = ((x as i32 + dx) as u32, (y as i32 + dy) as u32);
            if px < a.width() && py < a.height() {
                let (p, q) = (a.get_pixel(px, py).0, b.get_pixel(px, py).0);
                for c in 0..3 {
                    sum += (p[c] as f64 - q[c] as f64).abs();
                }
                n += 3.0;
            }
        }
    }
    sum / n.max(1.0)
}

/// The six basic expressions (and neutral), settled, front and three-quarter.
const GOLDEN_FACES: [&str; 7] = [
    "neutral", "joy", "sadness", "anger", "fear", "disgust", "surprise",
];

#[test]
fn the_settled_faces_match_their_golden_images() {
    // Regenerate with TALKING_HEAD_BLESS=1 (see the top of this file).
    for emotion in GOLDEN_FACES {
        let frame = settled(emotion);
        let mut f = fixture();
        for (preset, name) in [
            (CameraPreset::Front, "front"),
            (CameraPreset::ThreeQuarter, "three_quarter"),
        ] {
            let view = View::new(f.camera(preset));
            let img = f.render(&frame, &view);
            assert!(img.pixels().all(|p| p.0[3] == 255), "the image is opaque");
            check_golden(&format!("{emotion}_{name}_512"), &img);
        }
    }
}

#[test]
fn the_golden_tolerance_catches_a_real_change_of_expression() {
    // Neutral's golden image against joy's render: the tolerance that absorbs renderer noise
    // must not absorb a smile.
    let golden = image::open(golden_path("neutral_front_512"))
        .expect("neutral's golden image")
        .to_rgba8();
    let joy = fixture().front(&settled("joy"));
    let d = image_difference(&joy, &golden, GOLDEN_PIXEL_THRESHOLD).expect("same size");
    assert!(
        !d.within(GOLDEN_MEAN_ABS, GOLDEN_DIFFERING_FRACTION),
        "joy passes as neutral: mean {:.2}, {:.2}% of pixels differ",
        d.mean_abs,
        d.differing_fraction * 100.0
    );
}

#[test]
fn joy_moves_the_mouth_corners_and_surprise_the_brows_and_eyes() {
    let (neutral, joy, surprise) = (settled("neutral"), settled("joy"), settled("surprise"));
    let mut f = fixture();
    let lm = |n: &str| f.head.landmark(n).expect(n);
    let corners = [
        f.project(lm("mouth_corner_l")),
        f.project(lm("mouth_corner_r")),
    ];
    let brows = [
        f.project(lm("brow_inner_l").lerp(lm("brow_outer_l"), 0.5)),
        f.project(lm("brow_inner_r").lerp(lm("brow_outer_r"), 0.5)),
    ];
    let eyes = [
        f.project(lm("eye_center_l") + Vec3::Z * 0.012),
        f.project(lm("eye_center_r") + Vec3::Z * 0.012),
    ];
    let (n, j, s) = (f.front(&neutral), f.front(&joy), f.front(&surprise));
    let diff = |a: &RgbaImage, b: &RgbaImage, at: &[(f32, f32); 2]| {
        at.iter()
            .map(|&p| region_difference(a, b, p, 12))
            .fold(f64::INFINITY, f64::min)
    };
    let (joy_mouth, joy_brow) = (diff(&n, &j, &corners), diff(&n, &j, &brows));
    let (surprise_brow, surprise_eye) = (diff(&n, &s, &brows), diff(&n, &s, &eyes));
    eprintln!(
        "joy: mouth {joy_mouth:.2} brow {joy_brow:.2}; surprise: brow {surprise_brow:.2} eye {surprise_eye:.2}"
    );
    // Both sides change, and each expression changes most where it should. A felt smile also
    // raises the cheeks and narrows the eyes (AU6), which shows near the brows, so the mouth
    // needs only to change clearly more than they do.
    assert!(
        joy_mouth > 3.0 && joy_mouth > 1.5 * joy_brow,
        "joy: mouth corners {joy_mouth:.2}, brows {joy_brow:.2}"
    );
    assert!(
        surprise_brow > 3.0 && surprise_brow > 2.0 * joy_brow,
        "surprise: brows {surprise_brow:.2}, joy's brows {joy_brow:.2}"
    );
    assert!(surprise_eye > 2.0, "surprise: eyes {surprise_eye:.2}");
}

impl Fixture {
    /// Runs `f` with the renderer on the tier called `name`, then puts it back on `high` (the
    /// tests take turns on one renderer and expect the full look).
    fn with_tier<T>(&mut self, name: &str, f: impl FnOnce(&mut Fixture) -> T) -> T {
        let tier = self.look.quality.tier(name).expect(name).clone();
        let high = self.look.quality.tiers[0].clone();
        self.renderer
            .set_quality(&self.gpu.device, &tier)
            .expect("the tier's pipelines");
        let out = f(self);
        self.renderer
            .set_quality(&self.gpu.device, &high)
            .expect("high again");
        out
    }
}

/// The tiers other than `high`, from the look.
fn cheaper_tiers() -> Vec<String> {
    let look = Look::builtin().expect("look");
    look.quality.tiers[1..]
        .iter()
        .map(|t| t.name.clone())
        .collect()
}

#[test]
fn every_tier_matches_its_golden_image() {
    // `high` is checked by the_settled_faces_match_their_golden_images.
    let frame = settled("neutral");
    let mut f = fixture();
    for name in cheaper_tiers() {
        let img = f.with_tier(&name, |f| f.front(&frame));
        assert!(img.pixels().all(|p| p.0[3] == 255), "the image is opaque");
        check_golden(&format!("neutral_front_512_{name}"), &img);
    }
}

#[test]
fn every_tier_draws_the_same_frame_the_same_way() {
    // Recordings are deterministic for a given tier.
    let frame = settled("joy");
    let mut f = fixture();
    for name in cheaper_tiers() {
        let (a, b) = f.with_tier(&name, |f| (f.front(&frame), f.front(&frame)));
        let d = image_difference(&a, &b, 0).expect("same size");
        assert_eq!(d.max_abs, 0, "{name}: two renders of the same frame differ");
    }
}

#[test]
fn the_cheaper_tiers_keep_the_face_and_its_expressions_readable() {
    // A cheaper tier must still show what the face does: the same measures as for `high`
    // (joy at the mouth corners, surprise at the brows and eyes), and a picture close to
    // `high`'s, not another face.
    let (neutral, joy, surprise) = (settled("neutral"), settled("joy"), settled("surprise"));
    let mut f = fixture();
    let lm = |f: &Fixture, n: &str| f.head.landmark(n).expect(n);
    let corners = [
        f.project(lm(&f, "mouth_corner_l")),
        f.project(lm(&f, "mouth_corner_r")),
    ];
    let brows = [
        f.project(lm(&f, "brow_inner_l").lerp(lm(&f, "brow_outer_l"), 0.5)),
        f.project(lm(&f, "brow_inner_r").lerp(lm(&f, "brow_outer_r"), 0.5)),
    ];
    let eyes = [
        f.project(lm(&f, "eye_center_l") + Vec3::Z * 0.012),
        f.project(lm(&f, "eye_center_r") + Vec3::Z * 0.012),
    ];
    let high = f.front(&neutral);
    let diff = |a: &RgbaImage, b: &RgbaImage, at: &[(f32, f32); 2]| {
        at.iter()
            .map(|&p| region_difference(a, b, p, 12))
            .fold(f64::INFINITY, f64::min)
    };
    for name in cheaper_tiers() {
        let (n, j, s) = f.with_tier(&name, |f| {
            (f.front(&neutral), f.front(&joy), f.front(&surprise))
        });
        let (joy_mouth, joy_brow) = (diff(&n, &j, &corners), diff(&n, &j, &brows));
        let (surprise_brow, surprise_eye) = (diff(&n, &s, &brows), diff(&n, &s, &eyes));
        let to_high = image_difference(&n, &high, 24).expect("same size");
        eprintln!(
            "{name}: joy mouth {joy_mouth:.2} brow {joy_brow:.2}; surprise brow {surprise_brow:.2} eye {surprise_eye:.2}; from high: mean {:.2}, {:.1}% of pixels",
            to_high.mean_abs,
            to_high.differing_fraction * 100.0
        );
        assert!(
            joy_mouth > 3.0 && joy_mouth > 1.5 * joy_brow,
            "{name}: joy at the mouth corners {joy_mouth:.2}, brows {joy_brow:.2}"
        );
        assert!(
            surprise_brow > 3.0 && surprise_brow > 2.0 * joy_brow,
            "{name}: surprise at the brows {surprise_brow:.2}, joy's {joy_brow:.2}"
        );
        assert!(
            surprise_eye > 2.0,
            "{name}: surprise at the eyes {surprise_eye:.2}"
        );
        // The same face in a cheaper light: on average within a few 8-bit steps of high.
        assert!(
            to_high.mean_abs < 6.0,
            "{name} is far from high: mean {:.2}",
            to_high.mean_abs
        );
    }
}

/// One patch of a picture: mean linear colour and grain (how much its pixels stand out from
/// their eight neighbours, 8-bit steps).
struct Patch {
    linear: [f64; 3],
    grain: f64,
}

fn srgb_channel_to_linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The square of half-size `r` around (x, y).
fn patch(img: &RgbaImage, (x, y): (f32, f32), r: i32) -> Patch {
    let at = |px: i32, py: i32| {
        img.get_pixel(px.clamp(0, 511) as u32, py.clamp(0, 511) as u32)
            .0
    };
    let (cx, cy) = (x.round() as i32, y.round() as i32);
    let mut linear = [0.0f64; 3];
    let mut grain = 0.0f64;
    let mut n = 0.0f64;
    for py in cy - r..=cy + r {
        for px in cx - r..=cx + r {
            let p = at(px, py);
            for c in 0..3 {
                linear[c] += srgb_channel_to_linear(p[c]);
                let around: f64 = [
                    (-1, -1),
                    (0, -1),
                    (1, -1),
                    (-1, 0),
                    (1, 0),
                    (-1, 1),
                    (0, 1),
                    (1, 1),
                ]
                .iter()
                .map(|(dx, dy)| at(px + dx, py + dy)[c] as f64)
                .sum();
                grain += (p[c] as f64 - around / 8.0).abs();
            }
            n += 1.0;
        }
    }
    Patch {
        linear: linear.map(|v| v / n),
        grain: grain / (3.0 * n),
    }
}

/// Difference of the colours of two patches with their brightness divided out: the summed
/// difference of each channel's share of the linear light, in percent points.
fn chroma_difference(a: &Patch, b: &Patch) -> f64 {
    let sa: f64 = a.linear.iter().sum::<f64>().max(1e-9);
    let sb: f64 = b.linear.iter().sum::<f64>().max(1e-9);
    (0..3)
        .map(|c| (a.linear[c] / sa - b.linear[c] / sb).abs())
        .sum::<f64>()
        * 100.0
}

#[test]
fn the_skin_has_the_same_colour_and_grain_on_both_sides_of_the_face() {
    // The head is mirror-symmetric and so is its skin paint; the key light is not (it comes
    // from the camera's left, so the nose shades the face's own left cheek). Light from the
    // near-white lamps may change how bright mirrored patches are, not their colour or their
    // grain. The nose's shadow used to show as a speckled, orange, hard-edged patch beside the
    // nose running down to the mouth corner: a blotch on the skin.
    let neutral = settled("neutral");
    let mut f = fixture();
    let lm = |n: &str| f.head.landmark(n).expect(n);
    let nose = lm("nose_tip");
    let corner = lm("mouth_corner_l");
    let cheek = lm("cheek_l");
    let wing = Vec3::new(0.017, nose.y - 0.004, nose.z - 0.018);
    // Points on the face's own left (+X), each compared with its mirror image.
    let points = [
        (
            "beside the nose",
            Vec3::new(0.020, nose.y + 0.004, nose.z - 0.020),
        ),
        ("beside the nose's wing", wing + Vec3::new(0.006, 0.0, 0.0)),
        (
            "nasolabial fold",
            wing.lerp(corner, 0.5) + Vec3::new(0.004, 0.0, 0.0),
        ),
        (
            "above the mouth corner",
            wing.lerp(corner, 0.8) + Vec3::new(0.004, 0.0, 0.0),
        ),
        ("cheek", cheek),
        (
            "upper lip",
            corner.lerp(lm("upper_lip_mid"), 0.4) + Vec3::Y * 0.003,
        ),
        (
            "lower lip",
            corner.lerp(lm("lower_lip_mid"), 0.4) - Vec3::Y * 0.004,
        ),
        ("chin", lm("chin") + Vec3::new(0.012, 0.004, 0.0)),
    ];
    let img = f.front(&neutral);
    let mut worst_chroma = (0.0f64, "");
    let mut worst_grain = (0.0f64, "");
    for (name, p) in points {
        let mirror = Vec3::new(-p.x, p.y, p.z);
        let (a, b) = (
            patch(&img, f.project(p), 5),
            patch(&img, f.project(mirror), 5),
        );
        let chroma = chroma_difference(&a, &b);
        let grain = a.grain.max(b.grain) - a.grain.min(b.grain);
        let bright = a.linear.iter().sum::<f64>() / b.linear.iter().sum::<f64>().max(1e-9);
        eprintln!(
            "{name}: colour {chroma:.2}, grain {:.2} / {:.2}, brightness ratio {bright:.2}",
            a.grain, b.grain
        );
        if chroma > worst_chroma.0 {
            worst_chroma = (chroma, name);
        }
        if grain > worst_grain.0 {
            worst_grain = (grain, name);
        }
    }
    // Measured on the settled neutral face (largest over the points): the old shadow gave
    // 14.2 points of colour difference beside the nose's wing (8.3 to 8.8 at two more points)
    // and 2.3 steps more grain; the corrected shadow gives 6.1 points and 1.1 steps. The lips
    // (lit from one side, 5.2 points) and the cheek (1.6) show what the lighting alone does.
    assert!(
        worst_chroma.0 < 8.0,
        "the skin {} differs in colour from its mirror image by {:.2} points (limit 8)",
        worst_chroma.1,
        worst_chroma.0
    );
    assert!(
        worst_grain.0 < 1.6,
        "the skin {} is grainier than its mirror image by {:.2} steps (limit 1.6)",
        worst_grain.1,
        worst_grain.0
    );
}

#[test]
fn rendering_is_repeatable() {
    let mut f = fixture();
    let a = f.front(&FrameState::rest());
    let b = f.front(&FrameState::rest());
    let d = image_difference(&a, &b, 0).expect("same size");
    assert_eq!(d.max_abs, 0, "two renders of the same frame differ");
}

/// What the backdrop should be at pixel (x, y) of a 512×512 image: the look's gradient in
/// linear light, darkened by the vignette, encoded as sRGB.
fn backdrop_expected(look: &Look, x: f32, y: f32) -> [f64; 3] {
    let smooth = |a: f32, b: f32, t: f32| {
        let t = ((t - a) / (b - a)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    let (u, v) = ((x + 0.5) / 512.0, (y + 0.5) / 512.0);
    let top = srgb_to_linear(look.background.top_srgb);
    let bottom = srgb_to_linear(look.background.bottom_srgb);
    let c = top.lerp(bottom, smooth(0.0, 1.0, v));
    let d = glam::Vec2::new(u - 0.5, (v - 0.42) * 1.15).length();
    let c = c * (1.0 - look.background.vignette * smooth(0.25, 0.85, d));
    [c.x, c.y, c.z].map(|l| linear_channel_to_srgb(l) as f64 * 255.0)
}

#[test]
fn the_backdrop_is_the_looks_gradient_in_srgb() {
    let mut f = fixture();
    let img = f.front(&FrameState::rest());
    // Beside the head, at the top and the bottom.
    for (x, y) in [(30.0, 3.0), (30.0, 508.0), (480.0, 60.0)] {
        let got = mean_rgb(&img, (x, y), 2);
        let want = backdrop_expected(&f.look, x, y);
        for c in 0..3 {
            assert!(
                (got[c] - want[c]).abs() < 3.0,
                "at ({x}, {y}): {got:?}, want {want:?}"
            );
        }
    }
}

#[test]
fn edges_are_antialiased() {
    let mut f = fixture();
    let img = f.front(&FrameState::rest());
    // Along rows through the head, find where the backdrop gives way to the face; with MSAA the
    // pixels there are blends of both, neither the backdrop's colour nor the face's.
    let dist = |a: image::Rgba<u8>, b: image::Rgba<u8>| -> i32 {
        (0..3).map(|c| (a.0[c] as i32 - b.0[c] as i32).abs()).sum()
    };
    let mut blended = 0;
    let mut crossings = 0;
    for y in (150..360).step_by(10) {
        let Some(x) =
            (4..256).find(|&x| dist(*img.get_pixel(x + 1, y), *img.get_pixel(x - 1, y)) > 60)
        else {
            continue;
        };
        crossings += 1;
        let outside = *img.get_pixel(x - 3, y);
        let inside = *img.get_pixel(x + 3, y);
        if (x - 1..=x + 1).any(|k| {
            let p = *img.get_pixel(k, y);
            dist(p, outside) > 15 && dist(p, inside) > 15
        }) {
            blended += 1;
        }
    }
    assert!(crossings >= 15, "found the head's edge on {crossings} rows");
    assert!(
        blended * 2 >= crossings,
        "{blended} of {crossings} edge pixels are blends"
    );
}

#[test]
fn the_cameras_see_different_pictures() {
    let mut f = fixture();
    let front = f.front(&FrameState::rest());
    for preset in [CameraPreset::ThreeQuarter, CameraPreset::Profile] {
        let view = View::new(f.camera(preset));
        let img = f.render(&FrameState::rest(), &view);
        let d = image_difference(&front, &img, 24).expect("same size");
        assert!(
            d.differing_fraction > 0.2,
            "{preset:?}: only {:.1}% differs",
            d.differing_fraction * 100.0
        );
    }
    // Orbiting a little changes the picture a little.
    let mut cam = f.camera(CameraPreset::Front);
    cam.orbit(0.05, 0.0);
    let img = f.render(&FrameState::rest(), &View::new(cam));
    let d = image_difference(&front, &img, 24).expect("same size");
    assert!(
        d.differing_fraction > 0.005 && d.differing_fraction < 0.3,
        "{d:?}"
    );
}

#[test]
fn the_debug_views_differ_from_the_shaded_face() {
    let mut f = fixture();
    let m = model();
    let cam = f.camera(CameraPreset::Front);
    let relaxed_frame = face_adapter::frame(m, &FaceControls::neutral(), None).expect("frame");
    let shaded = f.render(&relaxed_frame, &View::new(cam));
    let wire = f.render(
        &relaxed_frame,
        &View::new(cam).with_mode(ViewMode::Wireframe),
    );
    let skull = f.render(&relaxed_frame, &View::new(cam).with_mode(ViewMode::Skull));
    let relaxed = f.render(&relaxed_frame, &View::new(cam).with_mode(ViewMode::Muscles));
    for (name, img) in [
        ("wireframe", &wire),
        ("skull", &skull),
        ("muscles", &relaxed),
    ] {
        let d = image_difference(&shaded, img, 24).expect("same size");
        assert!(
            d.differing_fraction > 0.1,
            "{name}: only {:.1}% differs",
            d.differing_fraction * 100.0
        );
    }
    // The skull view has no skin: the cheek is bone-coloured, not skin-coloured.
    let cheek = f.project(f.head.landmark("cheek_l").expect("cheek"));
    let bone = mean_rgb(&skull, cheek, 3);
    let skin = mean_rgb(&shaded, cheek, 3);
    let apart: f64 = (0..3).map(|c| (bone[c] - skin[c]).abs()).sum();
    assert!(apart > 30.0, "bone {bone:?} skin {skin:?}");
    // Muscles are coloured by contraction: the frontalis turns from blue to red.
    let controls = FaceControls::neutral()
        .with(Control::FrontalisMedialL, 1.0)
        .with(Control::FrontalisLateralL, 1.0);
    let contracted = f.render(
        &face_adapter::frame(m, &controls, None).expect("frame"),
        &View::new(cam).with_mode(ViewMode::Muscles),
    );
    let fibre = &m
        .muscle(Control::FrontalisMedialL)
        .expect("frontalis")
        .fibres[0]
        .points;
    let on_muscle = f.project(fibre[fibre.len() / 2]);
    let a = mean_rgb(&relaxed, on_muscle, 1);
    let b = mean_rgb(&contracted, on_muscle, 1);
    assert!(a[2] > a[0] + 40.0, "relaxed is blue: {a:?}");
    assert!(b[0] > b[2] + 40.0, "contracted is red: {b:?}");
}

#[test]
fn the_eyes_follow_the_gaze() {
    let mut f = stand_in();
    let eye = f.head.landmark("eye_center_l").expect("eye");
    let (cx, cy) = f.project(eye + Vec3::Z * 0.012);
    // Centroid of the darkest pixels (the pupil) around the eye.
    let pupil = |img: &RgbaImage| {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for y in (cy as i32 - 14)..(cy as i32 + 14) {
            for x in (cx as i32 - 20)..(cx as i32 + 20) {
                let p = img.get_pixel(x as u32, y as u32).0;
                if (p[0] as u32 + p[1] as u32 + p[2] as u32) < 60 {
                    sx += x as f64;
                    sy += y as f64;
                    n += 1.0;
                }
            }
        }
        assert!(n > 3.0, "no pupil found");
        (sx / n, sy / n)
    };
    let ahead = pupil(&f.front(&FrameState::rest()));
    // Toward the head's left is toward the viewer's right in a front view; up is up.
    let left = pupil(&f.front(&FrameState::rest().with_gaze(0.3, 0.0)));
    let up = pupil(&f.front(&FrameState::rest().with_gaze(0.0, 0.25)));
    assert!(left.0 > ahead.0 + 2.0, "ahead {ahead:?} left {left:?}");
    assert!(up.1 < ahead.1 - 1.5, "ahead {ahead:?} up {up:?}");
}

#[test]
fn closed_lids_cover_the_eyes() {
    let mut f = stand_in();
    let eye = f.head.landmark("eye_center_l").expect("eye");
    let at = f.project(eye + Vec3::Z * 0.012);
    let open = f.front(&ProceduralPose::default().frame());
    let closed = f.front(
        &ProceduralPose {
            lid_close: [1.0, 0.0],
            ..Default::default()
        }
        .frame(),
    );
    let dark = |img: &RgbaImage| {
        let mut n = 0;
        for y in (at.1 as i32 - 10)..(at.1 as i32 + 10) {
            for x in (at.0 as i32 - 14)..(at.0 as i32 + 14) {
                let p = img.get_pixel(x as u32, y as u32).0;
                if (p[0] as u32 + p[1] as u32 + p[2] as u32) < 90 {
                    n += 1;
                }
            }
        }
        n
    };
    assert!(dark(&open) > 10, "the open eye shows its pupil");
    assert_eq!(dark(&closed), 0, "the closed lid hides the pupil");
    // The right eye stayed open.
    let right = f.project(f.head.landmark("eye_center_r").expect("eye") + Vec3::Z * 0.012);
    assert!(region_difference(&open, &closed, right, 10) < 2.0);
}

#[test]
fn a_smile_changes_the_mouth_corners_and_raised_brows_the_brows() {
    let mut f = stand_in();
    let lm = |n: &str| f.head.landmark(n).expect(n);
    let corner = f.project(lm("mouth_corner_l"));
    let brow = f.project(lm("brow_inner_l").lerp(lm("brow_outer_l"), 0.5));
    let rest = f.front(&ProceduralPose::default().frame());
    let smile = f.front(
        &ProceduralPose {
            smile: 1.0,
            ..Default::default()
        }
        .frame(),
    );
    let raised = f.front(
        &ProceduralPose {
            brow_raise: 1.0,
            ..Default::default()
        }
        .frame(),
    );
    let smile_mouth = region_difference(&rest, &smile, corner, 12);
    let smile_brow = region_difference(&rest, &smile, brow, 12);
    let raise_mouth = region_difference(&rest, &raised, corner, 12);
    let raise_brow = region_difference(&rest, &raised, brow, 12);
    assert!(
        smile_mouth > 2.0 && smile_mouth > 4.0 * smile_brow,
        "smile: mouth {smile_mouth:.2}, brow {smile_brow:.2}"
    );
    assert!(
        raise_brow > 2.0 && raise_brow > 4.0 * raise_mouth,
        "brows: brow {raise_brow:.2}, mouth {raise_mouth:.2}"
    );
}

#[test]
fn a_frame_between_two_steps_draws_between_them() {
    // The app draws between 40 Hz simulation steps: half-way from rest to a smile, the mouth
    // corner is part of the way in both directions.
    let mut f = stand_in();
    let corner = f.project(f.head.landmark("mouth_corner_l").expect("corner"));
    let rest = ProceduralPose::default().frame();
    let smile = ProceduralPose {
        smile: 1.0,
        ..Default::default()
    }
    .frame();
    let mid = FrameState::interpolate(&rest, &smile, 0.5);
    let (a, m, b) = (f.front(&rest), f.front(&mid), f.front(&smile));
    let whole = region_difference(&a, &b, corner, 12);
    let first = region_difference(&a, &m, corner, 12);
    let second = region_difference(&m, &b, corner, 12);
    assert!(whole > 2.0, "the smile shows: {whole:.2}");
    assert!(
        first > 0.2 * whole && second > 0.2 * whole && first < whole && second < whole,
        "rest→mid {first:.2}, mid→smile {second:.2}, rest→smile {whole:.2}"
    );
}

#[test]
fn a_cheek_tint_blushes_the_cheeks_only() {
    let mut f = stand_in();
    let lm = |n: &str| f.head.landmark(n).expect(n);
    let cheek = f.project(lm("cheek_l"));
    let brow = f.project(lm("brow_inner_l") + Vec3::Y * 0.02);
    let rest = f.front(&FrameState::rest());
    let mut blush = FrameState::rest();
    blush.tint[SkinRegion::Cheeks.index()] = RegionTint {
        color: Vec3::new(0.8, 0.12, 0.1),
        strength: 0.6,
    };
    let red = f.front(&blush);
    let a = mean_rgb(&rest, cheek, 4);
    let b = mean_rgb(&red, cheek, 4);
    assert!(b[0] / b[1] > a[0] / a[1] * 1.15, "cheek {a:?} → {b:?}");
    assert!(region_difference(&rest, &red, brow, 6) < 1.0);
}

#[test]
fn region_tints_on_the_real_head_colour_their_region_only() {
    // The per-frame tint input (for blushing): a red cheek tint reddens the cheeks and leaves
    // the forehead; a forehead tint does the opposite.
    let mut f = fixture();
    let lm = |n: &str| f.head.landmark(n).expect(n);
    let cheek = f.project(lm("cheek_l"));
    let brow_mid = lm("brow_inner_l").lerp(lm("brow_inner_r"), 0.5);
    let forehead = f.project(brow_mid + Vec3::new(0.0, 0.03, 0.0));
    let rest = f.front(&FrameState::rest());
    let tinted = |region: SkinRegion| {
        let mut frame = FrameState::rest();
        frame.tint[region.index()] = RegionTint {
            color: Vec3::new(0.8, 0.1, 0.08),
            strength: 0.6,
        };
        frame
    };
    let redness = |img: &RgbaImage, at| {
        let c = mean_rgb(img, at, 4);
        c[0] / c[1].max(1.0)
    };
    let cheeks = f.front(&tinted(SkinRegion::Cheeks));
    let brow = f.front(&tinted(SkinRegion::Forehead));
    assert!(
        redness(&cheeks, cheek) > redness(&rest, cheek) * 1.1,
        "cheek tint on the cheek: {:.3} → {:.3}",
        redness(&rest, cheek),
        redness(&cheeks, cheek)
    );
    assert!(region_difference(&rest, &cheeks, forehead, 6) < 1.5);
    assert!(
        redness(&brow, forehead) > redness(&rest, forehead) * 1.1,
        "forehead tint on the forehead: {:.3} → {:.3}",
        redness(&rest, forehead),
        redness(&brow, forehead)
    );
    assert!(region_difference(&rest, &brow, cheek, 6) < 1.5);
    // Half the strength is a paler blush.
    let mut half = tinted(SkinRegion::Cheeks);
    half.tint[0].strength = 0.3;
    let half = f.front(&half);
    let (r0, r1, r2) = (
        redness(&rest, cheek),
        redness(&half, cheek),
        redness(&cheeks, cheek),
    );
    assert!(r0 < r1 && r1 < r2, "{r0:.3} < {r1:.3} < {r2:.3}");
}

/// The procedural head with the lips cut away, as in a wide open mouth, and a camera looking
/// into the mouth from the front and above.
fn opened_mouth(keep_teeth: bool, look: &Look) -> (HeadMesh, Camera) {
    let mut head = procedural_head();
    if !keep_teeth {
        head.parts.retain(|p| p.material != Material::Teeth);
    }
    let m = head.landmark("upper_lip_mid").expect("lips");
    let skin = &mut head.parts[0];
    let keep: Vec<u32> = skin
        .indices
        .chunks_exact(3)
        .filter(|t| {
            let c = t.iter().map(|&i| skin.positions[i as usize]).sum::<Vec3>() / 3.0;
            !((c.x - m.x).abs() < 0.03 && c.y > m.y - 0.012 && c.y < m.y + 0.04 && c.z > 0.0)
        })
        .flatten()
        .copied()
        .collect();
    skin.indices = keep;
    let mut cam = Camera::framing(&head, CameraPreset::Front, &look.cameras);
    cam.target = m - Vec3::new(0.0, 0.005, 0.025);
    cam.zoom(0.4);
    cam.orbit(0.0, 0.75);
    (head, cam)
}

#[test]
fn an_open_mouth_shows_teeth_and_tongue_in_their_own_materials() {
    // The real head, simulated with the jaw open, seen close up from the front. Each
    // material's pixels are found by what changes when only its colour in the look changes:
    // the teeth are pale enamel, the tongue is red, and the opening between the lips is dark.
    let open = settled_controls(&FaceControls::neutral().with(Control::JawOpen, 1.0));
    let (gpu, look, head) = real_head_parts();
    let m = head.landmark("upper_lip_mid").expect("lip");
    let mut cam = Camera::framing(&head, CameraPreset::Front, &look.cameras);
    cam.target = m - Vec3::new(0.0, 0.008, 0.0);
    cam.zoom(0.3);
    let render = |look: Look| {
        let (mut r, _) = Renderer::offscreen(&gpu, look, &head).expect("renderer");
        let mut t = OffscreenTarget::new(&gpu.device, 256, 256).expect("target");
        r.render_image(&gpu, &mut t, &open, &View::new(cam))
            .expect("render")
    };
    let normal = render(look.clone());
    let mut green_teeth = look.clone();
    green_teeth.teeth.color_srgb = [0.1, 0.9, 0.1];
    let mut green_tongue = look.clone();
    green_tongue.tongue.color_srgb = [0.1, 0.9, 0.1];
    let (a, b) = (render(green_teeth), render(green_tongue));
    let changed = |other: &RgbaImage| -> Vec<[f64; 3]> {
        normal
            .pixels()
            .zip(other.pixels())
            .filter(|(p, q)| q.0[1] as i32 > p.0[1] as i32 + 12)
            .map(|(p, _)| [p.0[0] as f64, p.0[1] as f64, p.0[2] as f64])
            .collect()
    };
    let mean = |px: &[[f64; 3]]| {
        let n = px.len().max(1) as f64;
        [0, 1, 2].map(|c| px.iter().map(|p| p[c]).sum::<f64>() / n)
    };
    let (teeth, tongue) = (changed(&a), changed(&b));
    let (t, g) = (mean(&teeth), mean(&tongue));
    let skin = mean_rgb(&normal, (128.0, 30.0), 6);
    eprintln!(
        "{} teeth pixels {t:?}, {} tongue pixels {g:?}, skin {skin:?}",
        teeth.len(),
        tongue.len()
    );
    assert!(teeth.len() > 100, "{} teeth pixels", teeth.len());
    assert!(tongue.len() > 30, "{} tongue pixels", tongue.len());
    // Enamel is lighter and less red than the tongue; the tongue is red.
    assert!(t[1] > g[1], "teeth {t:?} are lighter than the tongue {g:?}");
    assert!(
        t[0] / t[1] < g[0] / g[1],
        "teeth {t:?} are less red than the tongue {g:?}"
    );
    assert!(g[0] > 1.3 * g[1], "tongue {g:?} is red");
    // Inside the mouth is darker than the skin of the face above it.
    let inside: f64 = g.iter().sum();
    assert!(
        inside < 0.8 * skin.iter().sum::<f64>(),
        "tongue {g:?}, skin {skin:?}"
    );
}

#[test]
fn the_open_and_smiling_basics_show_their_upper_teeth_lit() {
    // The settled basics as a user sees them (512×512, front): where the mouth opens (surprise,
    // fear) or the upper lip rises (joy, disgust) the upper teeth show, lit like the face and
    // not lost in the dark of the mouth; the closed neutral mouth shows none. The teeth's
    // pixels are those that change when only their colour in the look changes.
    let (gpu, look, head) = real_head_parts();
    let cam = Camera::framing(&head, CameraPreset::Front, &look.cameras);
    let mut green = look.clone();
    green.teeth.color_srgb = [0.1, 0.9, 0.1];
    let (mut plain, _) = Renderer::offscreen(&gpu, look, &head).expect("renderer");
    let (mut marked, _) = Renderer::offscreen(&gpu, green, &head).expect("renderer");
    let mut target = OffscreenTarget::new(&gpu.device, 512, 512).expect("target");
    let luma = |p: &image::Rgba<u8>| {
        0.2126 * p.0[0] as f64 + 0.7152 * p.0[1] as f64 + 0.0722 * p.0[2] as f64
    };
    for (emotion, least) in [
        ("neutral", 0),
        ("surprise", 120),
        ("fear", 80),
        ("joy", 120),
        ("disgust", 80),
    ] {
        let frame = settled(emotion);
        let view = View::new(cam);
        let a = plain
            .render_image(&gpu, &mut target, &frame, &view)
            .expect("render");
        let b = marked
            .render_image(&gpu, &mut target, &frame, &view)
            .expect("render");
        let teeth: Vec<f64> = a
            .pixels()
            .zip(b.pixels())
            .filter(|(p, q)| q.0[1] as i32 > p.0[1] as i32 + 12)
            .map(|(p, _)| luma(p))
            .collect();
        let lit = teeth.iter().filter(|&&l| l > 120.0).count();
        let mean = teeth.iter().sum::<f64>() / teeth.len().max(1) as f64;
        eprintln!(
            "{emotion}: {} teeth pixels, {lit} of them lit (luma > 120), mean luma {mean:.0}",
            teeth.len()
        );
        if least == 0 {
            assert!(teeth.len() < 10, "{emotion}: {} teeth pixels", teeth.len());
        } else {
            assert!(
                lit >= least,
                "{emotion}: {lit} lit teeth pixels of {}, want {least}",
                teeth.len()
            );
        }
    }
}

#[test]
fn the_inside_of_the_mouth_darkens_with_depth() {
    // Cut the lips and teeth away so the tongue is in view, as in a wide open mouth, and look
    // in from above: the tongue is darker than it would be outside, and darker still when it
    // lies deeper in the mouth; the skin outside keeps its light.
    let f = stand_in();
    let gpu = f.gpu.clone();
    let look = f.look.clone();
    drop(f);
    let (head, cam) = opened_mouth(false, &look);
    let render = |look: Look, frame: &FrameState| {
        let (mut r, _) = Renderer::offscreen(&gpu, look, &head).expect("renderer");
        let mut t = OffscreenTarget::new(&gpu.device, 256, 256).expect("target");
        r.render_image(&gpu, &mut t, frame, &View::new(cam))
            .expect("render")
    };
    let mut flat = look.clone();
    flat.mouth.darkest = 1.0;
    flat.mouth.falloff_mm = 1e6;
    let shallow = FrameState::rest();
    let mut deep = FrameState::rest();
    deep.head_from_tongue = glam::Mat4::from_translation(Vec3::new(0.0, 0.0, -0.015));
    // Light left on the tongue (its red pixels) and on the skin around the opening, with the
    // darkening against without it.
    let left = |frame: &FrameState| {
        let (dark, lit) = (render(look.clone(), frame), render(flat.clone(), frame));
        let (mut tongue, mut skin) = ((0.0, 0.0), (0.0, 0.0));
        for (d, l) in dark.pixels().zip(lit.pixels()) {
            let (ld, ll) = (
                d.0[..3].iter().map(|&c| c as f64).sum::<f64>(),
                l.0[..3].iter().map(|&c| c as f64).sum::<f64>(),
            );
            let red = l.0[0] as f64 > 1.6 * l.0[1] as f64 && l.0[0] > 60;
            let skin_like = !red && l.0[0] > 150 && l.0[1] > 100;
            if red {
                tongue = (tongue.0 + ld, tongue.1 + ll);
            } else if skin_like {
                skin = (skin.0 + ld, skin.1 + ll);
            }
        }
        (tongue.0 / tongue.1.max(1.0), skin.0 / skin.1.max(1.0))
    };
    let (tongue_shallow, skin_around) = left(&shallow);
    let (tongue_deep, _) = left(&deep);
    assert!(
        skin_around > 0.97,
        "the outer skin keeps its light: {skin_around:.2}"
    );
    assert!(
        tongue_shallow < 0.95,
        "the tongue inside the mouth is darkened: {tongue_shallow:.2}"
    );
    assert!(
        tongue_deep < tongue_shallow * 0.75,
        "deeper is darker: {tongue_shallow:.2} at rest, {tongue_deep:.2} 15 mm further in"
    );
}

/// What the app does each frame: `prepare` into egui's encoder, `paint` into a pass of
/// `format` (256×256) that someone else owns and cleared to red. Returns whether the face was
/// drawn anew and the pass's pixels.
fn paint_into(
    r: &mut Renderer,
    gpu: &Gpu,
    format: TargetFormat,
    frame: &FrameState,
    view: &View,
) -> (bool, RgbaImage) {
    let size = wgpu::Extent3d {
        width: 256,
        height: 256,
        depth_or_array_layers: 1,
    };
    let tex = |format, usage| {
        gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let color = tex(
        format.color,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth_view = format
        .depth
        .map(|f| tex(f, wgpu::TextureUsages::RENDER_ATTACHMENT).create_view(&Default::default()));
    let color_view = color.create_view(&Default::default());
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    let drawn = r
        .prepare(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            frame,
            view,
            [256, 256],
        )
        .expect("prepare");
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: None,
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::RED),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: depth_view.as_ref().map(|view| {
                wgpu::RenderPassDepthStencilAttachment {
                    view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        r.paint(&mut pass);
    }
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 256 * 256 * 4,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: &color,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(256 * 4),
                rows_per_image: Some(256),
            },
        },
        size,
    );
    gpu.queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let pixels = buffer
        .slice(..)
        .get_mapped_range()
        .expect("mapped")
        .to_vec();
    (drawn, RgbaImage::from_raw(256, 256, pixels).expect("image"))
}

/// A pass like the app's window: not sRGB, one sample, no depth.
fn foreign_format() -> TargetFormat {
    TargetFormat {
        color: wgpu::TextureFormat::Rgba8Unorm,
        depth: None,
        samples: 1,
    }
}

#[test]
fn a_foreign_non_srgb_pass_gets_the_same_picture() {
    // The app paints into the window's pass: another format (not sRGB), no depth. The renderer
    // draws into its own attachments and copies the face into the pass it does not own,
    // reading the face image's encoded bytes as they are (a second, non-sRGB view of it).
    let (gpu, look, head) = real_head_parts();
    let mut r =
        Renderer::new(&gpu.device, &gpu.queue, foreign_format(), look.clone()).expect("renderer");
    r.set_head(&gpu.device, &gpu.queue, &head).expect("head");
    let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
    let (_, foreign) = paint_into(&mut r, &gpu, foreign_format(), &FrameState::rest(), &view);

    let (mut own, _) = Renderer::offscreen(&gpu, look, &head).expect("renderer");
    let mut target = OffscreenTarget::new(&gpu.device, 256, 256).expect("target");
    let ours = own
        .render_image(&gpu, &mut target, &FrameState::rest(), &view)
        .expect("render");
    let d = image_difference(&foreign, &ours, 24).expect("same size");
    // The same antialiased picture, up to rounding.
    assert!(d.mean_abs < 1.0 && d.differing_fraction < 0.005, "{d:?}");
}

#[test]
fn a_repaint_for_the_panels_shows_the_face_without_drawing_it_again() {
    // The app paints its window again when only a panel changed: the face is not drawn
    // again, but shown as it was; a new frame, view or tier draws it anew.
    let (gpu, look, head) = real_head_parts();
    let mut r =
        Renderer::new(&gpu.device, &gpu.queue, foreign_format(), look.clone()).expect("renderer");
    r.set_head(&gpu.device, &gpu.queue, &head).expect("head");
    let fast = look.quality.tier("fast").expect("fast").clone();
    r.set_quality(&gpu.device, &fast).expect("fast");
    let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
    let rest = FrameState::rest();
    let (drawn, first) = paint_into(&mut r, &gpu, foreign_format(), &rest, &view);
    assert!(drawn, "the first frame draws the face");
    let (drawn, again) = paint_into(&mut r, &gpu, foreign_format(), &rest, &view);
    assert!(!drawn, "the same frame is not drawn again");
    let d = image_difference(&first, &again, 0).expect("same size");
    assert_eq!(d.max_abs, 0, "the face shown again is the face drawn");
    // Not the red the pass was cleared to: the face image covers the viewport.
    assert!(again
        .pixels()
        .all(|p| !(p.0[0] > 200 && p.0[1] < 40 && p.0[2] < 40)));
    let looking = rest.clone().with_gaze(0.3, 0.0);
    let (drawn, moved) = paint_into(&mut r, &gpu, foreign_format(), &looking, &view);
    assert!(drawn, "a new frame is drawn");
    assert!(image_difference(&first, &moved, 8).expect("size").max_abs > 8);
    let balanced = look.quality.tier("balanced").expect("balanced").clone();
    r.set_quality(&gpu.device, &balanced).expect("balanced");
    let (drawn, _) = paint_into(&mut r, &gpu, foreign_format(), &looking, &view);
    assert!(drawn, "another tier draws anew");
}

#[test]
fn no_adapter_is_a_clear_error_not_a_panic() {
    let err = Gpu::new(&GpuOptions {
        backends: wgpu::Backends::empty(),
    })
    .expect_err("no backends");
    let msg = err.to_string();
    assert!(matches!(err, RenderError::NoAdapter { .. }), "{msg}");
    assert!(
        msg.contains("no graphics adapter") && msg.contains("mesa-vulkan-drivers"),
        "{msg}"
    );
}

/// The fine variation of luminance in a square of half-side `r` around a point: the mean
/// absolute difference of each pixel's luminance from the mean of its 7×7 neighbourhood, so
/// that broad shading cancels and lines and creases do not.
fn fine_variation(img: &RgbaImage, (x, y): (f32, f32), r: i32) -> f64 {
    let lum = |px: i32, py: i32| -> f64 {
        let p = img.get_pixel(
            px.clamp(0, img.width() as i32 - 1) as u32,
            py.clamp(0, img.height() as i32 - 1) as u32,
        );
        0.2126 * f64::from(p.0[0]) + 0.7152 * f64::from(p.0[1]) + 0.0722 * f64::from(p.0[2])
    };
    let (cx, cy) = (x.round() as i32, y.round() as i32);
    let (mut sum, mut n) = (0.0, 0.0);
    for py in cy - r..=cy + r {
        for px in cx - r..=cx + r {
            let mut local = 0.0;
            for dy in -3..=3 {
                for dx in -3..=3 {
                    local += lum(px + dx, py + dy);
                }
            }
            sum += (lum(px, py) - local / 49.0).abs();
            n += 1.0;
        }
    }
    sum / n
}

#[test]
fn compressed_skin_folds_where_the_muscles_bunch_it() {
    // Folds come from the simulated skin's compression, not from the expression's name: the
    // smile bunches the cheek against the lip (the nasolabial fold), raised brows the forehead.
    let (neutral, joy, surprise) = (settled("neutral"), settled("joy"), settled("surprise"));
    let mut f = fixture();
    let lm = |n: &str| f.head.landmark(n).expect(n);
    let nasolabial = [1.0f32, -1.0].map(|side| {
        let corner = lm(if side > 0.0 {
            "mouth_corner_l"
        } else {
            "mouth_corner_r"
        });
        let ala = lm("subnasale") + Vec3::X * (side * 0.02);
        f.project(corner.lerp(ala, 0.5))
    });
    let forehead = [
        f.project(lm("supraglabella").lerp(lm("frontal_eminence_l"), 0.5)),
        f.project(lm("supraglabella").lerp(lm("frontal_eminence_r"), 0.5)),
    ];
    let (n, j, s) = (f.front(&neutral), f.front(&joy), f.front(&surprise));
    let variation = |img: &RgbaImage, at: &[(f32, f32); 2]| {
        at.iter().map(|&p| fine_variation(img, p, 14)).sum::<f64>() / 2.0
    };
    let (n_cheek, j_cheek) = (variation(&n, &nasolabial), variation(&j, &nasolabial));
    let (n_brow, s_brow) = (variation(&n, &forehead), variation(&s, &forehead));
    println!(
        "fine luminance variation: nasolabial joy {j_cheek:.2} neutral {n_cheek:.2}; forehead surprise {s_brow:.2} neutral {n_brow:.2}"
    );
    assert!(
        j_cheek >= 2.0 * n_cheek,
        "beside the nose and mouth, joy's luminance varies {j_cheek:.2}, neutral's {n_cheek:.2}"
    );
    assert!(
        s_brow >= 2.0 * n_brow,
        "across the forehead, surprise's luminance varies {s_brow:.2}, neutral's {n_brow:.2}"
    );
}
