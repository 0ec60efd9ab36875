//! The `head` command, run as a user runs it: the summary, its JSON, the OBJ files, and a bad
//! `--asset`.

mod common;

use common::cli::{stderr, stdout, talking_head};

#[test]
fn the_summary_names_counts_box_and_landmarks() {
    let out = talking_head(&["head"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    for needle in [
        "skin: ",
        "triangles",
        "bounding box: x ",
        "head height (head_top to menton)",
        "muscles: 34",
        "zygomaticus_major_l",
        "orbicularis_oris",
        "landmarks: ",
        "mouth_corner_l",
        "jaw_joint_r",
        "skull: ",
        "mandible: ",
        "tissue depths",
    ] {
        assert!(text.contains(needle), "`{needle}` in:\n{text}");
    }
}

#[test]
fn json_gives_numbers_in_millimetres() {
    let out = talking_head(&["head", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let height = v["head_height_mm"].as_f64().expect("height");
    assert!((200.0..260.0).contains(&height), "{height}");
    assert_eq!(v["muscles"].as_array().map(Vec::len), Some(34));
    assert!(v["skin"]["nodes"].as_u64().expect("nodes") > 4000);
    let nose = &v["landmarks"]["nose_tip"]["position_mm"];
    assert!(
        nose[2].as_f64().expect("z") > 100.0,
        "the nose points to +Z: {nose}"
    );
    let size = &v["bounds_mm"]["size"];
    assert!(size[1].as_f64().expect("height") > 200.0);
}

#[test]
fn obj_writes_every_part() {
    let dir = std::env::temp_dir().join(format!("talking-head-objs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = talking_head(&["head", "--obj", dir.to_str().expect("utf-8 path")]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (file, object) in [
        ("skin.obj", "o skin"),
        ("skull.obj", "o skull"),
        ("mandible.obj", "o mandible"),
        ("muscles.obj", "o zygomaticus_major_l"),
        ("eyes.obj", "o eye_r"),
        ("teeth_upper.obj", "o teeth_upper"),
        ("teeth_lower.obj", "o teeth_lower"),
        ("tongue.obj", "o tongue"),
    ] {
        let text = std::fs::read_to_string(dir.join(file)).expect(file);
        assert!(text.contains(object), "{file}");
        let faces = text.lines().filter(|l| l.starts_with("f ")).count();
        let verts = text.lines().filter(|l| l.starts_with("v ")).count();
        assert!(
            faces > 50 && verts > 50,
            "{file}: {faces} faces, {verts} vertices"
        );
        // Every face refers to a vertex that exists.
        let max_index = text
            .lines()
            .filter(|l| l.starts_with("f "))
            .flat_map(|l| {
                l.split_whitespace().skip(1).map(|t| {
                    t.split('/')
                        .next()
                        .unwrap_or("0")
                        .parse::<usize>()
                        .unwrap_or(0)
                })
            })
            .max()
            .unwrap_or(0);
        assert!(max_index <= verts && max_index > 0, "{file}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_asset_path_is_one_clear_line() {
    let out = talking_head(&["head", "--asset", "/nonexistent/head.glb"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.starts_with("error: cannot read /nonexistent/head.glb"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}
