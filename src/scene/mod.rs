//! Scene files: the only input of a run.
//!
//! A scene is a TOML file in SI units. It is read in three passes, each with its own class of error:
//! the file is read (missing or unreadable file), parsed into [`Scene`] with unknown keys refused
//! (syntax, unknown key, wrong type, missing key), then every value is range-checked
//! ([`Scene::validate`]). Every error names the file, the key path, the value and what is allowed,
//! with the line and column where they are known. `spec/scene-format.md` documents every field.

mod locate;
mod spec;

pub use spec::{DragUpdate, Meta, OutputSpec, PorousSpec, RunSpec, Scene, SheetSpec};

use crate::error::{Error, FieldError, LocatedFieldError, Result};
use std::path::Path;

impl Scene {
    /// Reads, parses and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Read { file: path.to_path_buf(), message: format!("cannot read the scene: {e}") })?;
        Scene::parse(&text, path)
    }

    /// Parses and validates scene text; `path` is only used in messages.
    pub fn parse(text: &str, path: &Path) -> Result<Scene> {
        let scene = deserialize(text, path)?;
        let mut errs = Vec::new();
        scene.validate(&mut errs);
        if errs.is_empty() {
            // Limits that need the parts built (a fixed Δt above the stable step).
            errs = crate::run::check_time_step(&scene);
        }
        if errs.is_empty() {
            Ok(scene)
        } else {
            Err(Error::Scene { file: path.to_path_buf(), fields: locate::locate_all(text, errs) })
        }
    }

    /// The scene as TOML text (parsing it again gives the same scene).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }
}

fn deserialize(text: &str, path: &Path) -> Result<Scene> {
    let de = toml::de::Deserializer::parse(text).map_err(|e| syntax_error(text, path, &e, None))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        syntax_error(text, path, e.inner(), Some(key))
    })
}

/// A parse-stage error: the parser's message turned into key path, value and what is allowed.
fn syntax_error(text: &str, path: &Path, e: &toml::de::Error, key: Option<String>) -> Error {
    let location = e.span().map(|s| locate::line_column(text, s.start));
    let key = match key.as_deref() {
        None | Some(".") | Some("") => String::new(),
        Some(k) => k.to_string(),
    };
    let field = classify(&key, e.message().trim());
    Error::Scene { file: path.to_path_buf(), fields: vec![LocatedFieldError { field, location }] }
}

/// Reads serde's and the TOML parser's messages (`unknown field`, `missing field`, `invalid type`)
/// into the scene's own wording.
fn classify(key: &str, message: &str) -> FieldError {
    let (head, expected) = match message.split_once(", expected ") {
        Some((h, x)) => (h, Some(x.trim())),
        None => (message, None),
    };
    let join = |k: &str| if key.is_empty() { k.to_string() } else { format!("{key}.{k}") };
    if let Some(name) = head.strip_prefix("missing field ") {
        let name = name.trim_matches('`');
        return FieldError::new(join(name), "(missing)", "a value: this key is required");
    }
    if head.starts_with("unknown field ") {
        let allowed = expected.map_or("no keys here".to_string(), |x| x.replace('`', ""));
        return FieldError::new(if key.is_empty() { "(top level)" } else { key }, "(unknown key)", allowed);
    }
    if let Some(found) = head.strip_prefix("invalid type: ").or_else(|| head.strip_prefix("invalid value: ")) {
        let allowed = match expected.unwrap_or("") {
            "f64" => "a number".to_string(),
            "u64" | "usize" => "a whole number >= 0".to_string(),
            "a boolean" => "true or false".to_string(),
            other => other.to_string(),
        };
        return FieldError::new(key, format!("{found} (wrong type)"), allowed);
    }
    if head.starts_with("unknown variant ") {
        return FieldError::new(
            key,
            head.trim_start_matches("unknown variant ").to_string(),
            expected.unwrap_or("").replace('`', "\""),
        );
    }
    // Anything else is TOML syntax.
    let where_ = if key.is_empty() { "(syntax)" } else { key };
    FieldError::new(where_, format!("syntax error: {head}"), expected.map_or("valid TOML".to_string(), str::to_string))
}
