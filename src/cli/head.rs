//! `talking-head head`: builds the anatomical head and prints what it is made of; `--obj DIR`
//! writes its parts as OBJ files.

use anyhow::Context;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;
use talking_head::face::{obj, HeadModel, Region};

/// Arguments of `talking-head head`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A glTF head to load instead of the built-in one (with `landmarks.toml` beside it).
    #[arg(long, value_name = "PATH")]
    asset: Option<PathBuf>,
    /// Write skin, skull, mandible, muscles, eyes, teeth and tongue as OBJ files into DIR.
    #[arg(long, value_name = "DIR")]
    obj: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

fn mm(v: glam::Vec3) -> [f32; 3] {
    let r = |x: f32| (x * 10000.0).round() / 10.0;
    [r(v.x), r(v.y), r(v.z)]
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let head = match &args.asset {
        Some(path) => HeadModel::load(path)?,
        None => HeadModel::builtin()?,
    };
    let load_ms = started.elapsed().as_secs_f64() * 1000.0;
    if let Some(dir) = &args.obj {
        write_objs(&head, dir)?;
    }
    let (lo, hi) = head.bounds();
    let height_m = head
        .landmark("head_top")
        .zip(head.landmark("menton"))
        .map(|(t, m)| t.y - m.y);
    let mut region_counts: BTreeMap<&str, usize> = BTreeMap::new();
    for r in &head.regions.labels {
        *region_counts.entry(r.name()).or_default() += 1;
    }
    let on_jaw = head
        .regions
        .mandible_weight
        .iter()
        .filter(|&&w| w >= 0.5)
        .count();

    if args.json {
        let landmarks: BTreeMap<&str, serde_json::Value> = head
            .landmarks
            .iter()
            .map(|(name, l)| {
                (
                    name.as_str(),
                    serde_json::json!({
                        "position_mm": mm(l.position),
                        "mesh": l.mesh,
                        "vertex": l.vertex,
                        "node": head.landmark_nodes.get(name),
                    }),
                )
            })
            .collect();
        let muscles: Vec<serde_json::Value> = head
            .muscles
            .iter()
            .map(|m| {
                serde_json::json!({
                    "name": m.control.name(),
                    "kind": m.kind,
                    "bone": m.bone,
                    "fibres": m.fibres.len(),
                    "segments": m.fibres.iter().map(|f| f.segment_count()).sum::<usize>(),
                    "length_mm": m.fibres.iter().map(|f| f.length()).sum::<f32>() / m.fibres.len().max(1) as f32 * 1000.0,
                    "influenced_nodes": m.influence.len(),
                })
            })
            .collect();
        let tissue: Vec<serde_json::Value> = head
            .bones
            .tissue_checks
            .iter()
            .map(|c| {
                serde_json::json!({
                    "name": c.name, "landmark": c.landmark,
                    "table_mm": c.table_m * 1000.0, "depth_mm": c.depth_m * 1000.0, "thin": c.thin,
                })
            })
            .collect();
        let out = serde_json::json!({
            "source": head.source,
            "load_ms": load_ms,
            "skin": {
                "vertices": head.skin.mesh.positions.len(),
                "nodes": head.skin.node_count(),
                "triangles": head.skin.triangles.len(),
                "edges": head.skin.edges.len(),
            },
            "triangles": {
                "skin": head.skin.mesh.triangles.len(),
                "skull": head.bones.skull.mesh.triangles.len(),
                "mandible": head.bones.mandible.mesh.triangles.len(),
                "eye_l": head.eyes[0].mesh.triangles.len(),
                "eye_r": head.eyes[1].mesh.triangles.len(),
                "teeth_upper": head.teeth_upper.mesh.triangles.len(),
                "teeth_lower": head.teeth_lower.mesh.triangles.len(),
                "tongue": head.tongue.mesh.triangles.len(),
            },
            "bounds_mm": { "min": mm(lo), "max": mm(hi), "size": mm(hi - lo) },
            "head_height_mm": height_m.map(|h| h * 1000.0),
            "eyes": head.eyes.iter().map(|e| serde_json::json!({
                "centre_mm": mm(e.centre), "radius_mm": e.radius_m * 1000.0,
            })).collect::<Vec<_>>(),
            "hinge_mm": { "left": mm(head.bones.hinge.left), "right": mm(head.bones.hinge.right) },
            "regions": region_counts,
            "nodes_on_mandible": on_jaw,
            "landmarks": landmarks,
            "muscles": muscles,
            "tissue_depths": tissue,
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }

    outln!("head: {} (built in {load_ms:.1} ms)", head.source);
    outln!(
        "skin: {} vertices ({} nodes after welding UV seams), {} triangles, {} edges",
        head.skin.mesh.positions.len(),
        head.skin.node_count(),
        head.skin.triangles.len(),
        head.skin.edges.len()
    );
    let size = hi - lo;
    outln!(
        "bounding box: x {:.1}..{:.1}, y {:.1}..{:.1}, z {:.1}..{:.1} mm (size {:.1} x {:.1} x {:.1} mm)",
        lo.x * 1e3,
        hi.x * 1e3,
        lo.y * 1e3,
        hi.y * 1e3,
        lo.z * 1e3,
        hi.z * 1e3,
        size.x * 1e3,
        size.y * 1e3,
        size.z * 1e3
    );
    if let Some(h) = height_m {
        outln!("head height (head_top to menton): {:.1} mm", h * 1e3);
    }
    for (e, name) in head.eyes.iter().zip(["eye_l", "eye_r"]) {
        let [x, y, z] = mm(e.centre);
        outln!(
            "{name}: centre ({x}, {y}, {z}) mm, radius {:.2} mm, {} triangles",
            e.radius_m * 1e3,
            e.mesh.triangles.len()
        );
    }
    outln!(
        "teeth: upper {} triangles (skull), lower {} triangles (mandible); tongue {} triangles; eyelashes {}",
        head.teeth_upper.mesh.triangles.len(),
        head.teeth_lower.mesh.triangles.len(),
        head.tongue.mesh.triangles.len(),
        head.eyelashes.len()
    );
    let [lx, ly, lz] = mm(head.bones.hinge.left);
    let [rx, ry, rz] = mm(head.bones.hinge.right);
    outln!(
        "skull: {} vertices, {} triangles; mandible: {} vertices, {} triangles; hinge ({lx}, {ly}, {lz}) to ({rx}, {ry}, {rz}) mm",
        head.bones.skull.mesh.positions.len(),
        head.bones.skull.mesh.triangles.len(),
        head.bones.mandible.mesh.positions.len(),
        head.bones.mandible.mesh.triangles.len(),
    );
    outln!("skin nodes on the mandible (weight >= 0.5): {on_jaw}");
    outln!("regions:");
    for r in Region::ALL {
        outln!(
            "  {:<16} {:>5} nodes",
            r.name(),
            region_counts.get(r.name()).unwrap_or(&0)
        );
    }
    outln!("tissue depths (table -> reached):");
    for c in &head.bones.tissue_checks {
        outln!(
            "  {:<20} {:<20} {:>5.2} -> {:>5.2} mm{}",
            c.name,
            c.landmark,
            c.table_m * 1e3,
            c.depth_m * 1e3,
            if c.thin { "  (thin tissue)" } else { "" }
        );
    }
    outln!("muscles: {}", head.muscles.len());
    for m in &head.muscles {
        let len = m.fibres.iter().map(|f| f.length()).sum::<f32>() / m.fibres.len().max(1) as f32;
        outln!(
            "  {:<31} {:<9} {} fibre(s), {:>5.1} mm, on {:<8} moves {:>4} nodes",
            m.control.name(),
            format!("{:?}", m.kind).to_lowercase(),
            m.fibres.len(),
            len * 1e3,
            m.bone
                .map(|b| format!("{b:?}").to_lowercase())
                .unwrap_or_else(|| "-".into()),
            m.influence.len()
        );
    }
    outln!("landmarks: {} found", head.landmarks.len());
    for (name, l) in &head.landmarks {
        let [x, y, z] = mm(l.position);
        let at = match (&l.mesh, l.vertex) {
            (Some(m), Some(v)) => format!("{m} vertex {v}"),
            _ => "inside the head".to_string(),
        };
        outln!("  {name:<20} ({x:>6.1}, {y:>6.1}, {z:>6.1}) mm  {at}");
    }
    if let Some(dir) = &args.obj {
        outln!("wrote OBJ files to {}", dir.display());
    }
    Ok(())
}

fn write_objs(head: &HeadModel, dir: &std::path::Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let write =
        |name: &str, f: &dyn Fn(&mut Vec<u8>) -> std::io::Result<()>| -> anyhow::Result<()> {
            let mut buf = Vec::new();
            f(&mut buf)?;
            let path = dir.join(name);
            std::fs::write(&path, buf).with_context(|| format!("cannot write {}", path.display()))
        };
    write("skin.obj", &|o| obj::write_mesh(o, "skin", &head.skin.mesh))?;
    write("skull.obj", &|o| {
        obj::write_mesh(o, "skull", &head.bones.skull.mesh)
    })?;
    write("mandible.obj", &|o| {
        obj::write_mesh(o, "mandible", &head.bones.mandible.mesh)
    })?;
    write("muscles.obj", &|o| obj::write_muscles(o, &head.muscles))?;
    write("eyes.obj", &|o| {
        obj::write_meshes(
            o,
            &[("eye_l", &head.eyes[0].mesh), ("eye_r", &head.eyes[1].mesh)],
        )
    })?;
    write("teeth_upper.obj", &|o| {
        obj::write_mesh(o, "teeth_upper", &head.teeth_upper.mesh)
    })?;
    write("teeth_lower.obj", &|o| {
        obj::write_mesh(o, "teeth_lower", &head.teeth_lower.mesh)
    })?;
    write("tongue.obj", &|o| {
        obj::write_mesh(o, "tongue", &head.tongue.mesh)
    })?;
    Ok(())
}
