//! Local tuning probe (not committed): reads muscles.toml, physics.toml, anatomy.toml,
//! basics.toml and look.toml from disk at run time, settles each basic and prints the
//! magnitudes; with `--render DIR` also renders front and three-quarter views.
use glam::Vec3;
use std::sync::Arc;
use talking_head::controls::FaceControls;
use talking_head::emotion::{
    bodily::BodilySigns, Antagonists, BasicExpression, BlendRule, Blender, EmotionModel,
    DEFAULT_TOLERANCE_DEG,
};
use talking_head::face::muscles::MuscleLayout;
use talking_head::face::sim::params::Physics;
use talking_head::face::{Anatomy, FaceState, HeadAsset, HeadModel, Simulator};
use talking_head::render::{
    face_adapter, Camera, CameraPreset, Gpu, GpuOptions, Look, OffscreenTarget, RegionTint,
    Renderer, View,
};

fn read(p: &str) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut render_dir: Option<String> = None;
    let mut emotions: Vec<String> = Vec::new();
    let mut size = 512u32;
    let mut seconds = 2.0f64;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--render" => {
                render_dir = Some(args[i + 1].clone());
                i += 1;
            }
            "--size" => {
                size = args[i + 1].parse()?;
                i += 1;
            }
            "--seconds" => {
                seconds = args[i + 1].parse()?;
                i += 1;
            }
            e => emotions.push(e.to_string()),
        }
        i += 1;
    }
    if emotions.is_empty() {
        emotions = ["joy", "sadness", "anger", "fear", "disgust", "surprise"]
            .map(String::from)
            .to_vec();
    }
    let layout = MuscleLayout::from_toml(&read("assets/head/muscles.toml"), "muscles")?;
    let anatomy = Anatomy::from_toml(&read("assets/head/anatomy.toml"), "anatomy")?;
    let physics = Physics::from_toml(&read("assets/head/physics.toml"), "physics")?;
    let head = Arc::new(HeadModel::from_asset(
        HeadAsset::builtin()?,
        &anatomy,
        &layout,
    )?);
    let mut model = EmotionModel::builtin()?;
    let ant = Antagonists::builtin()?;
    let (basics, warnings) = BasicExpression::from_toml(
        "basics",
        &read("emotions/basics.toml"),
        &model.lexicon,
        &ant,
    )?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    model.blender = Blender::new(basics, ant, DEFAULT_TOLERANCE_DEG);
    let mut sim = Simulator::with_physics(head.clone(), physics)?;
    let rest = sim.rest_state();
    let lm = |s: &FaceState, n: &str| -> Vec3 {
        s.landmark(&head, n)
            .or_else(|| head.landmark(n))
            .unwrap_or_else(|| panic!("{n}"))
            * 1000.0
    };
    // A skin node near a mix of landmarks.
    let near = |mix: &[(&str, f32)], off: Vec3| -> usize {
        let mut p = Vec3::ZERO;
        for (n, w) in mix {
            p += head.landmark(n).expect("lm") * *w;
        }
        p += off * 1e-3;
        head.skin.nearest_node(p) as usize
    };
    let nose_side = {
        let root = head.landmark("nasion").expect("nasion");
        let end = head.landmark("end_of_nasals").expect("end");
        let p = root.lerp(end, 0.4);
        [
            head.skin.nearest_node(p + Vec3::X * 0.010) as usize,
            head.skin.nearest_node(p - Vec3::X * 0.010) as usize,
        ]
    };
    if let Ok(spec) = std::env::var("DUMP") {
        for item in spec.split(',') {
            let (m, l) = item.split_once(':').expect("muscle:landmark");
            dump_muscle(&head, talking_head::controls::Control::from_name(m).expect(m), l);
        }
    }
    if let Ok(texts) = std::env::var("SPEECH") {
        use talking_head::animation::{AnimationConfig, Animator, Utterance};
        use talking_head::speech::frontend::Frontend;
        use talking_head::speech::input::InputFormat;
        use talking_head::speech::voice::VoiceProsody;
        use talking_head::speech::Phone;
        let voice = VoiceProsody::builtin("kal")?;
        for item in texts.split('|') {
            let (emo, text) = item.split_once(':').unwrap_or(("neutral", item));
            let emotion = model.parse_point(emo)?;
            let doc = Frontend::shared()?.process(text, InputFormat::Text, &emotion, &voice)?;
            let config = AnimationConfig { idle: emotion, ..AnimationConfig::default() };
            let animator = Animator::new(&Utterance::new(&[doc], 16_000), &config, &model)?;
            let timeline = animator.timeline();
            let mut st = sim.rest_state();
            let mut gaps = Vec::new();
            let mut trace = Vec::new();
            for f in &timeline.frames {
                sim.step(&mut st, &f.controls);
                let u = st.landmark(&head, "upper_lip_mid").expect("u") * 1000.0;
                let l = st.landmark(&head, "lower_lip_mid").expect("l") * 1000.0;
                gaps.push(u.distance(l));
                let r0 = rest.landmark(&head, "upper_lip_mid").expect("u") * 1000.0;
                let r1 = rest.landmark(&head, "lower_lip_mid").expect("l") * 1000.0;
                trace.push(format!("t={:.0} jaw {:.2} oo {:.2} dli {:.2} lls {:.2} ment {:.2} | up d({:.1},{:.1}) low d({:.1},{:.1}) gap {:.2}", f.t_ms, f.controls.get(talking_head::controls::Control::JawOpen), f.controls.get(talking_head::controls::Control::OrbicularisOris), f.controls.get(talking_head::controls::Control::DepressorLabiiL), f.controls.get(talking_head::controls::Control::LevatorLabiiL), f.controls.get(talking_head::controls::Control::Mentalis), u.y - r0.y, u.z - r0.z, l.y - r1.y, l.z - r1.z, u.distance(l)));
            }
            if let Ok(at) = std::env::var("TRACE") {
                let at: f64 = at.parse()?;
                for (f, line) in timeline.frames.iter().zip(&trace) {
                    if (f.t_ms - at).abs() < 300.0 {
                        println!("   {line}");
                    }
                }
            }
            let first = timeline.frames[0].t_ms;
            let mut worst = 0.0f32;
            let mut line = Vec::new();
            for s in &animator.utterance().segments {
                if [Phone::P, Phone::B, Phone::M].contains(&s.phone) {
                    let t = s.start_ms + s.duration_ms / 2.0;
                    let k = (((t - first) / timeline.step_ms).round() as usize).min(gaps.len() - 1);
                    worst = worst.max(gaps[k]);
                    line.push(format!("{}@{:.0}:{:.2}", s.phone, t, gaps[k]));
                }
            }
            let widest = gaps.iter().copied().fold(0.0f32, f32::max);
            println!("speech {emo}: worst bilabial gap {worst:.2} mm, widest {widest:.1} | {}", line.join(" "));
        }
        return Ok(());
    }
    let mut renders = Vec::new();
    for word in &emotions {
        let (point, c) = if let Some(list) = word.strip_prefix("c:") {
            let mut c = FaceControls::neutral();
            for kv in list.split(',') {
                let (k, v) = kv.split_once('=').expect("k=v");
                c.set(talking_head::controls::Control::from_name(k).expect(k), v.parse()?);
            }
            (model.parse_point("neutral")?, c)
        } else {
            let point = model.parse_point(word)?;
            (point, model.blend(&point, BlendRule::Continuous).controls)
        };
        let t0 = std::time::Instant::now();
        let s = face_adapter::settle(&mut sim, &c, seconds);
        let el = t0.elapsed().as_secs_f64() * 1000.0 / (seconds / 0.025);
        if let Ok(secs) = std::env::var("RELEASE") {
            let secs: f64 = secs.parse()?;
            let mut st = s.clone();
            for _ in 0..(secs / 0.025).round() as usize {
                sim.step(&mut st, &FaceControls::neutral());
            }
            let (mut worst, mut at) = (0.0f32, 0usize);
            for i in 0..st.skin.len() {
                let d = (st.skin[i] - rest.skin[i]).length();
                if d > worst {
                    worst = d;
                    at = i;
                }
            }
            let r = rest.skin[at] * 1000.0;
            println!("   after {secs} s released: {:.2} mm at node {at} {:?} ({:.1},{:.1},{:.1})", worst * 1000.0, head.regions.labels[at], r.x, r.y, r.z);
        }
        let d = |n: &str| lm(&s, n) - lm(&rest, n);
        let avg = |a: &str, b: &str| 0.5 * (d(a) + d(b));
        let sep = |st: &FaceState, a: &str, b: &str| (lm(st, a) - lm(st, b)).length();
        let closer = |a: &str, b: &str| sep(&rest, a, b) - sep(&s, a, b);
        let out = |a: &str, b: &str| 0.5 * (d(a).x - d(b).x);
        let red = |st: &FaceState| lm(st, "upper_lip_margin").y - lm(st, "lower_lip_margin").y;
        let ns = 0.5
            * ((s.skin[nose_side[0]] - rest.skin[nose_side[0]]).y
                + (s.skin[nose_side[1]] - rest.skin[nose_side[1]]).y)
            * 1000.0;
        let crit: Vec<(&str, f32, f32)> = match word.as_str() {
            "joy" => vec![
                ("corners up", avg("mouth_corner_l", "mouth_corner_r").y, 4.0),
                ("corners out", out("mouth_corner_l", "mouth_corner_r"), 3.0),
                ("suborbital up", avg("suborbital_l", "suborbital_r").y, 2.5),
                ("malar up", avg("inferior_malar_l", "inferior_malar_r").y, 2.5),
                ("lower lids up", avg("lower_lid_l", "lower_lid_r").y, 1.5),
                ("upper lip mid up", d("upper_lip_mid").y, 0.0),
                ("lip gap", lm(&s, "upper_lip_mid").y - lm(&s, "lower_lip_mid").y, 0.0),
            ],
            "sadness" => vec![
                ("inner brows up", avg("brow_inner_l", "brow_inner_r").y, 3.0),
                ("inner brows together", closer("brow_inner_l", "brow_inner_r"), 0.5),
                ("corners down", -avg("mouth_corner_l", "mouth_corner_r").y, 2.0),
                ("chin up", d("chin").y, 1.5),
                ("upper lids down", -avg("upper_lid_l", "upper_lid_r").y, 1.0),
            ],
            "anger" => vec![
                ("inner brows down", -avg("brow_inner_l", "brow_inner_r").y, 3.0),
                ("inner brows together", closer("brow_inner_l", "brow_inner_r"), 3.0),
                ("upper lids up", avg("upper_lid_l", "upper_lid_r").y, 1.0),
                ("lower lids up", avg("lower_lid_l", "lower_lid_r").y, 1.0),
                ("red lip height down", red(&rest) - red(&s), 2.0),
            ],
            "fear" => vec![
                ("inner brows up", avg("brow_inner_l", "brow_inner_r").y, 4.0),
                ("outer brows up", avg("brow_outer_l", "brow_outer_r").y, 4.0),
                ("inner brows together", closer("brow_inner_l", "brow_inner_r"), 1.5),
                ("upper lids up", avg("upper_lid_l", "upper_lid_r").y, 2.0),
                ("corners out", out("mouth_corner_l", "mouth_corner_r"), 3.0),
                ("chin down", -d("chin").y, 2.0),
            ],
            "disgust" => vec![
                ("upper lip margin up", d("upper_lip_margin").y, 3.5),
                ("upper lip mid up", d("upper_lip_mid").y, 3.5),
                ("nose side up", ns, 2.0),
                ("inner brows down", -avg("brow_inner_l", "brow_inner_r").y, 1.5),
                ("lower lip down", -d("lower_lip_mid").y, 1.0),
                ("lower lip out", d("lower_lip_mid").z, 0.5),
            ],
            "surprise" => vec![
                ("inner brows up", avg("brow_inner_l", "brow_inner_r").y, 6.0),
                ("outer brows up", avg("brow_outer_l", "brow_outer_r").y, 6.0),
                ("chin down", -d("chin").y, 10.0),
                ("upper lids up", avg("upper_lid_l", "upper_lid_r").y, 2.0),
            ],
            _ => vec![
                ("corners up", avg("mouth_corner_l", "mouth_corner_r").y, f32::NAN),
                ("corners out", out("mouth_corner_l", "mouth_corner_r"), f32::NAN),
                ("inner brows up", avg("brow_inner_l", "brow_inner_r").y, f32::NAN),
                ("upper lids up", avg("upper_lid_l", "upper_lid_r").y, f32::NAN),
                ("lower lids up", avg("lower_lid_l", "lower_lid_r").y, f32::NAN),
                ("chin up", d("chin").y, f32::NAN),
                ("upper lip mid up", d("upper_lip_mid").y, f32::NAN),
            ],
        };
        let line: Vec<String> = crit
            .iter()
            .map(|(n, v, min)| {
                let mark = if min.is_nan() { "" } else if v >= min { "" } else { "!" };
                format!("{n} {v:.2}{mark}")
            })
            .collect();
        println!(
            "{word:9} {:.2}ms max{:.1} | {}",
            el,
            s.max_displacement(&head) * 1000.0,
            line.join(" | ")
        );
        if std::env::var("TOP").is_ok() {
            let mut v: Vec<(f32, usize)> = (0..s.skin.len()).map(|i| ((s.skin[i] - rest.skin[i]).length(), i)).collect();
            v.sort_by(|a, b| b.0.total_cmp(&a.0));
            for &(dd, i) in v.iter().take(8) {
                let r = rest.skin[i] * 1000.0;
                let dv = (s.skin[i] - rest.skin[i]) * 1000.0;
                println!("   node {i} {:?} at ({:.1},{:.1},{:.1}) moved ({:.1},{:.1},{:.1}) = {:.1}", head.regions.labels[i], r.x, r.y, r.z, dv.x, dv.y, dv.z, dd * 1000.0);
            }
        }
        if let Ok(name) = std::env::var("NEIGH") {
            let c = head.landmark_nodes[&name];
            let show = |i: usize| {
                let r = rest.skin[i] * 1000.0;
                let dv = (s.skin[i] - rest.skin[i]) * 1000.0;
                let m = head.muscle(talking_head::controls::Control::ZygomaticusMajorL).and_then(|m| m.influence.iter().find(|f| f.node as usize == i)).map(|f| f.weight).unwrap_or(0.0);
                println!("   node {i} {:?} w{:.2} jaw{:.2} at ({:.1},{:.1},{:.1}) n({:.2},{:.2},{:.2}) moved ({:.1},{:.1},{:.1})", head.regions.labels[i], m, head.regions.mandible_weight[i], r.x, r.y, r.z, head.skin.rest_normals[i].x, head.skin.rest_normals[i].y, head.skin.rest_normals[i].z, dv.x, dv.y, dv.z);
            };
            show(c as usize);
            for e in &head.skin.edges {
                if e[0] == c { show(e[1] as usize); } else if e[1] == c { show(e[0] as usize); }
            }
        }
        if let Ok(b) = std::env::var("BOX") {
            let v: Vec<f32> = b.split(',').map(|x| x.parse().expect("num")).collect();
            for i in 0..s.skin.len() {
                let r = rest.skin[i] * 1000.0;
                if r.x >= v[0] && r.x <= v[1] && r.y >= v[2] && r.y <= v[3] && r.z > v[4] {
                    let dv = (s.skin[i] - rest.skin[i]) * 1000.0;
                    println!("   node {i} {:?} at ({:.1},{:.1},{:.1}) moved ({:.1},{:.1},{:.1})", head.regions.labels[i], r.x, r.y, r.z, dv.x, dv.y, dv.z);
                }
            }
        }
        renders.push((word.clone(), point, s));
    }
    if let Some(dir) = render_dir {
        std::fs::create_dir_all(&dir)?;
        let look = Look::from_toml(&read("assets/render/look.toml"), "look")?;
        let signs = BodilySigns::builtin(&model.lexicon)?;
        let mesh = face_adapter::head_mesh(&head);
        let gpu = Gpu::new(&GpuOptions::from_env())?;
        let (mut renderer, _) = Renderer::offscreen(&gpu, look, &mesh)?;
        let mut target = OffscreenTarget::new(&gpu.device, size, size)?;
        for (word, point, s) in &renders {
            let mut frame = face_adapter::simulated_frame(&sim, s)?;
            let colour = Vec3::from_array(signs.blush.colour);
            let strengths = signs.blush.region_strength(signs.blush_target(point));
            for (tint, strength) in frame.tint.iter_mut().zip(strengths) {
                *tint = RegionTint {
                    color: colour,
                    strength,
                };
            }
            for preset in [CameraPreset::Front, CameraPreset::ThreeQuarter] {
                let camera = Camera::framing(&mesh, preset, &renderer.look().cameras);
                let view = View::new(camera);
                let image = renderer.render_image(&gpu, &mut target, &frame, &view)?;
                let name = format!("{dir}/{}-{}.png", word.replace(' ', "_"), preset.name());
                image.save_with_format(&name, image::ImageFormat::Png)?;
            }
        }
    }
    Ok(())
}

#[allow(dead_code)]
pub fn dump_muscle(head: &HeadModel, control: talking_head::controls::Control, lm_name: &str) {
    let Some(m) = head.muscle(control) else { return };
    let node = head.landmark_nodes[lm_name];
    println!("muscle {:?} kind {:?} radius {:.1}mm", control, m.kind, m.radius_m * 1e3);
    for (i, f) in m.fibres.iter().enumerate() {
        let pts: Vec<String> = f.points.iter().map(|p| format!("({:.1},{:.1},{:.1})", p.x * 1e3, p.y * 1e3, p.z * 1e3)).collect();
        println!("  fibre {i} len {:.1}: {}", f.length() * 1e3, pts.join(" "));
    }
    let total: f32 = m.influence.iter().map(|i| i.weight).sum();
    println!("  {} influenced nodes, total weight {:.1}", m.influence.len(), total);
    for inf in m.influence.iter().filter(|i| i.node == node) {
        println!("  {lm_name}: weight {:.2} fibre {} seg {} t {:.2}", inf.weight, inf.fibre, inf.segment, inf.t);
    }
}

