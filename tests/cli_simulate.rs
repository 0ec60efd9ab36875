//! `talking-head simulate`: the JSON report of an emotion's face after simulated time, and
//! clear errors for bad arguments.

mod common;

use common::cli::talking_head;

fn simulate(args: &[&str]) -> std::process::Output {
    talking_head(&[&["simulate"], args].concat())
}

#[test]
fn json_gives_rest_and_final_landmarks_displacement_and_step_time() {
    let out = simulate(&["--emotion", "joy", "--seconds", "0.5", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let corner = |key: &str| -> Vec<f64> {
        v[key]["mouth_corner_l"]
            .as_array()
            .expect("landmark")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect()
    };
    let (rest, last) = (corner("rest_mm"), corner("final_mm"));
    assert_eq!(rest.len(), 3);
    assert!(
        last[1] > rest[1] + 1.0,
        "a smile lifts the corner: {rest:?} -> {last:?}"
    );
    let max = v["max_displacement_mm"].as_f64().expect("max");
    assert!(max > 3.0 && max < 60.0, "{max}");
    assert!(v["step_ms"].as_f64().expect("step") > 0.0);
    assert_eq!(v["steps"].as_u64(), Some(20));
}

#[test]
fn neutral_text_report_and_bad_arguments() {
    let out = simulate(&["--seconds", "0.1"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("largest skin displacement: 0.0 mm"), "{text}");
    assert!(text.contains("mouth_corner_l"));
    let out = simulate(&["--seconds", "-1"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--seconds"));
    let out = simulate(&["--emotion", "zzzqx"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error:") && err.contains("zzzqx"), "{err}");
}
