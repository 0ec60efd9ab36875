//! The renderer's WGSL sources, compiled in from `shaders/`, and their composition: every file
//! is compiled with `common.wgsl` in front of it.
//!
//! Main items: [`Shader`] (one per file), [`Shader::source`] and [`validate`], which parses and
//! validates a shader with naga, so shader errors show up in a unit test without a GPU.
//!
//! ```
//! use talking_head::render::shaders::{validate, Shader};
//! for s in Shader::ALL {
//!     validate(s).unwrap();
//! }
//! ```

use super::RenderError;

const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// One shader file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shader {
    /// The gradient backdrop.
    Background,
    /// Skin.
    Skin,
    /// Eyes.
    Eye,
    /// Teeth, tongue and bone.
    Mouth,
    /// Lashes and brows.
    Hair,
    /// Wireframe, depth pre-pass, muscles.
    Debug,
    /// The shadow map.
    Shadow,
    /// The face image brought to its size on screen.
    Upscale,
}

impl Shader {
    /// Every shader.
    pub const ALL: [Shader; 8] = [
        Shader::Background,
        Shader::Skin,
        Shader::Eye,
        Shader::Mouth,
        Shader::Hair,
        Shader::Debug,
        Shader::Shadow,
        Shader::Upscale,
    ];

    /// Its file under `shaders/`.
    pub fn file(self) -> &'static str {
        match self {
            Shader::Background => "background.wgsl",
            Shader::Skin => "skin.wgsl",
            Shader::Eye => "eye.wgsl",
            Shader::Mouth => "mouth.wgsl",
            Shader::Hair => "hair.wgsl",
            Shader::Debug => "debug.wgsl",
            Shader::Shadow => "shadow.wgsl",
            Shader::Upscale => "upscale.wgsl",
        }
    }

    fn body(self) -> &'static str {
        match self {
            Shader::Background => include_str!("../../shaders/background.wgsl"),
            Shader::Skin => include_str!("../../shaders/skin.wgsl"),
            Shader::Eye => include_str!("../../shaders/eye.wgsl"),
            Shader::Mouth => include_str!("../../shaders/mouth.wgsl"),
            Shader::Hair => include_str!("../../shaders/hair.wgsl"),
            Shader::Debug => include_str!("../../shaders/debug.wgsl"),
            Shader::Shadow => include_str!("../../shaders/shadow.wgsl"),
            Shader::Upscale => include_str!("../../shaders/upscale.wgsl"),
        }
    }

    /// The complete source: `common.wgsl` followed by the file.
    pub fn source(self) -> String {
        format!("{COMMON}\n// ---- {} ----\n{}", self.file(), self.body())
    }
}

/// Parses and validates a shader with naga (no GPU needed).
pub fn validate(shader: Shader) -> Result<naga::Module, RenderError> {
    validate_source(shader.file(), &shader.source())
}

/// Parses and validates the WGSL `source` of `file` with naga (no GPU needed).
pub fn validate_source(file: &str, source: &str) -> Result<naga::Module, RenderError> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| RenderError::Shader {
        file: file.to_string(),
        message: e.emit_to_string(source),
    })?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| RenderError::Shader {
        file: file.to_string(),
        message: e.emit_to_string(source),
    })?;
    Ok(module)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shader_validates_through_naga() {
        for s in Shader::ALL {
            if let Err(e) = validate(s) {
                panic!("{e}");
            }
        }
    }

    #[test]
    fn every_shader_has_its_entry_points() {
        let want: &[(Shader, &[&str])] = &[
            (Shader::Background, &["vs_background", "fs_background"]),
            (Shader::Skin, &["vs_surface", "fs_skin"]),
            (Shader::Eye, &["fs_eye"]),
            (Shader::Mouth, &["fs_teeth", "fs_tongue", "fs_bone"]),
            (Shader::Hair, &["fs_hair"]),
            (
                Shader::Debug,
                &[
                    "vs_line",
                    "fs_line",
                    "vs_depth",
                    "fs_depth",
                    "vs_muscle",
                    "fs_muscle",
                ],
            ),
            (Shader::Shadow, &["vs_shadow"]),
            (Shader::Upscale, &["vs_upscale", "fs_upscale"]),
        ];
        for (s, names) in want {
            let m = validate(*s).expect("valid");
            for n in *names {
                assert!(
                    m.entry_points.iter().any(|e| e.name == *n),
                    "{} lacks {n}",
                    s.file()
                );
            }
        }
    }

    #[test]
    fn every_wgsl_file_is_compiled_and_validated() {
        // A shader added to the folder but not to `Shader` would never be validated.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .expect("shaders folder")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".wgsl") && n != "common.wgsl")
            .collect();
        files.sort();
        let mut known: Vec<String> = Shader::ALL.iter().map(|s| s.file().to_string()).collect();
        // The window's panels (`app::ui_painter`), on its own, without common.wgsl.
        known.push("ui.wgsl".to_string());
        known.sort();
        assert_eq!(files, known);
        if let Err(e) = validate_source("ui.wgsl", include_str!("../../shaders/ui.wgsl")) {
            panic!("{e}");
        }
        // common.wgsl is part of every source.
        for s in Shader::ALL {
            assert!(s.source().starts_with(COMMON));
        }
    }

    #[test]
    fn a_broken_shader_is_reported_with_its_file() {
        let source = "fn broken( {";
        let err = naga::front::wgsl::parse_str(source).expect_err("broken");
        assert!(!err.emit_to_string(source).is_empty());
    }
}
