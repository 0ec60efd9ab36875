//! The `expression` and `emotions` commands, run as a user runs them.

mod common;

use common::cli::{stderr, stdout, talking_head};

#[test]
fn expression_json_has_the_stable_keys() {
    let out = talking_head(&["expression", "upset", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    for key in [
        "activation",
        "evaluation",
        "power",
        "r",
        "omega_deg",
        "basics",
        "muscles",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["activation"], 25.0);
    assert!((v["omega_deg"].as_f64().expect("number") - 296.6).abs() < 0.05);
    let basics = v["basics"].as_array().expect("array");
    assert_eq!(basics[0]["name"], "fear");
    assert_eq!(basics[1]["name"], "anger");
    let muscles = v["muscles"].as_object().expect("object");
    assert!(muscles.len() >= 30);
    assert!(muscles["corrugator_supercilii_l"].as_f64().expect("number") > 0.0);
}

#[test]
fn expression_accepts_coordinates_and_polar_form() {
    let cart = talking_head(&["expression", "a=25,e=-50", "--json"]);
    let polar = talking_head(&["expression", "r=55.9017,w=296.565", "--json"]);
    assert!(cart.status.success() && polar.status.success());
    let a: serde_json::Value = serde_json::from_slice(&cart.stdout).expect("JSON");
    let b: serde_json::Value = serde_json::from_slice(&polar.stdout).expect("JSON");
    let fa = a["muscles"]["risorius_l"].as_f64().expect("number");
    let fb = b["muscles"]["risorius_l"].as_f64().expect("number");
    assert!((fa - fb).abs() < 1e-3);
    let with_power = talking_head(&["expression", "a=25,e=-50,p=-10", "--json"]);
    let c: serde_json::Value = serde_json::from_slice(&with_power.stdout).expect("JSON");
    assert_eq!(c["power"], -10.0);
}

#[test]
fn expression_text_names_rule_basics_and_muscles() {
    let out = talking_head(&["expression", "Sorry for", "--rule", "paper"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("paper"));
    assert!(text.contains("sadness weight 1.000"), "{text}");
    assert!(text.contains("depressor_anguli_oris_l"));
}

#[test]
fn unknown_words_are_one_clear_line_with_suggestions() {
    let out = talking_head(&["expression", "angr"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("unknown emotion word `angr`") && err.contains("anger"),
        "{err}"
    );
    let out = talking_head(&["expression", "a=1"]);
    assert!(!out.status.success());
    let out = talking_head(&["expression", "joy", "--rule", "magic"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("paper"));
}

#[test]
fn emotions_lists_the_words_and_help_works() {
    let out = talking_head(&["emotions"]);
    assert!(out.status.success());
    let text = stdout(&out);
    for w in ["joy", "sorry-for", "panic-fear", "surprise"] {
        assert!(text.contains(w), "{w}");
    }
    for args in [
        &["--help"][..],
        &["expression", "--help"],
        &["emotions", "--help"],
    ] {
        let out = talking_head(args);
        assert!(out.status.success(), "{args:?}");
        assert!(stdout(&out).contains("Usage"));
    }
}
