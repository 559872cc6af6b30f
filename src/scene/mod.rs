//! Scene files: the only input of a run.
//!
//! A scene is a TOML file in SI units. It is read in three passes, each with its own class of error:
//! the file is read (missing or unreadable file), parsed into [`Scene`] with unknown keys refused
//! (syntax, unknown key, wrong type, missing key), then every value is range-checked
//! ([`Scene::validate`]). Every error names the file, the key path, the value and what is allowed,
//! with the line and column where they are known. `spec/scene-format.md` documents every field.

pub mod build;
pub mod cables;
mod locate;
pub mod parts;
mod spec;
mod strict;

pub use spec::{DragUpdate, Meta, OutputSpec, PorousSpec, RunSpec, Scene, SheetSpec};

use crate::error::{Error, FieldError, LocatedFieldError, Result};
use std::path::Path;

impl Scene {
    /// Reads, parses and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::Read { file: path.to_path_buf(), message: format!("cannot read the scene: {e}") })?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let bytes = e.as_bytes();
            let ok = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
            let field = FieldError::new("(encoding)", format!("byte 0x{:02x}", bytes[at]), "a UTF-8 text file");
            Error::Scene {
                file: path.to_path_buf(),
                fields: vec![LocatedFieldError { field, location: Some(locate::line_column(ok, at)) }],
            }
        })?;
        Scene::parse(&text, path)
    }

    /// Parses and validates scene text; `path` is only used in messages. Nothing is allocated for
    /// the parts before their memory estimate has been checked against the memory available.
    pub fn parse(text: &str, path: &Path) -> Result<Scene> {
        let scene = deserialize(text, path)?;
        let mut errs = strict::array_lengths(text, &scene);
        if errs.is_empty() {
            scene.validate(&mut errs);
        }
        if errs.is_empty() {
            crate::budget::check_memory(&scene, 0.0, &mut errs);
        }
        if errs.is_empty() {
            // Limits that need the parts built (a fixed Δt above the stable step, the initial
            // state, the step count and output size), on the model the run then takes.
            match crate::model::Model::build(&scene) {
                Err(e) => errs.push(e),
                Ok(mut model) => {
                    errs = build::check_model(&scene, &mut model);
                    if errs.is_empty() {
                        scene.keep_model(model);
                    }
                }
            }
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

/// Marks a message of a table read inside an entry (a `[[shells]]` entry): the path inside it
/// between two marks, then serde's message ([`syntax_error`] takes them apart).
const INNER: char = '\u{1}';

/// The message of an error at `path` inside an entry, for [`syntax_error`].
pub(crate) fn inner_error(path: &str, message: &str) -> String {
    let path = if path == "." { "" } else { path };
    format!("{INNER}{path}{INNER}{message}")
}

/// A parse-stage error: the parser's message turned into key path, value and what is allowed.
fn syntax_error(text: &str, path: &Path, e: &toml::de::Error, key: Option<String>) -> Error {
    let mut span = e.span();
    let mut key = match key.as_deref() {
        None | Some(".") | Some("") => String::new(),
        Some(k) => k.to_string(),
    };
    let mut message = e.message().trim();
    // An error inside an entry: its own path appended; the span is the entry's, so the key is
    // found in the text instead.
    if let Some((inner, rest)) = message.strip_prefix(INNER).and_then(|m| m.split_once(INNER)) {
        if !inner.is_empty() {
            key = if key.is_empty() { inner.to_string() } else { format!("{key}.{inner}") };
        }
        message = rest.trim();
        span = None;
    }
    let field = classify(text, span.clone(), &key, message);
    let location = match span {
        Some(s) => Some(locate::line_column(text, s.start)),
        // Some errors come without a span: find the key in the text instead.
        None => locate::locate_all(text, vec![field.clone()]).pop().and_then(|l| l.location),
    };
    Error::Scene { file: path.to_path_buf(), fields: vec![LocatedFieldError { field, location }] }
}

/// The scene text at a span, trimmed (what the user wrote there).
fn written(text: &str, span: &Option<std::ops::Range<usize>>) -> Option<String> {
    let s = span.as_ref()?;
    text.get(s.clone()).map(|t| t.trim().to_string()).filter(|t| !t.is_empty())
}

/// The table header (`[fluid.grid]`, `[[shell.fix]]`) above a byte offset, as a key prefix.
fn table_above(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    for line in before.lines().rev() {
        let l = line.trim();
        if l.starts_with('[') {
            let name = l.trim_start_matches('[').split(']').next().unwrap_or("").trim();
            return name.replace(['"', ' '], "");
        }
    }
    String::new()
}

/// The choices of an enum, learnt by parsing the scene again with `replacement` at `span`: serde
/// then names every variant it knows in an `unknown variant` message.
/// Without a span, the value at the key path `key` is replaced instead.
fn choices(text: &str, span: &Option<std::ops::Range<usize>>, key: &str, replacement: &str) -> Option<String> {
    let probe = match span {
        Some(s) => format!("{}{replacement}{}", text.get(..s.start)?, text.get(s.end..)?),
        None => replaced_at(text, key, replacement)?,
    };
    let de = toml::de::Deserializer::parse(&probe).ok()?;
    let err = serde_path_to_error::deserialize::<_, Scene>(de).err()?;
    let m = err.inner().message().to_string();
    let (_, expected) = m.split_once("unknown variant `?`, expected ")?;
    Some(expected.trim().replace('`', "\""))
}

/// `text` with the value at the key path `key` (`shells[0].mesh`) replaced by `replacement`.
fn replaced_at(text: &str, key: &str, replacement: &str) -> Option<String> {
    let mut doc: toml::Value = toml::Value::Table(text.parse::<toml::Table>().ok()?);
    let new: toml::Value = format!("x = {replacement}").parse::<toml::Table>().ok()?.remove("x")?;
    let mut cur = &mut doc;
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().ok()?)),
            None => (part, None),
        };
        cur = cur.get_mut(name)?;
        if let Some(i) = index {
            cur = cur.get_mut(i)?;
        }
    }
    *cur = new;
    toml::to_string(&doc).ok()
}

/// The length the array at `key` takes, learnt by parsing the scene again with arrays of zeros
/// there (an entry's table read below the parser says only "fewer elements").
fn wanted_length(text: &str, key: &str) -> Option<String> {
    (1..=8).find_map(|n| {
        let probe = replaced_at(text, key, &format!("[{}]", vec!["0"; n].join(", ")))?;
        let de = toml::de::Deserializer::parse(&probe).ok()?;
        match serde_path_to_error::deserialize::<_, Scene>(de) {
            Err(e) if e.inner().message().contains("invalid length") => None,
            _ => Some(n.to_string()),
        }
    })
}

/// serde's description of a found value without its markup: `integer `-1`` → `-1`.
fn found_value(found: &str) -> String {
    let out_of_range = found.contains(" as i128") || found.contains(" as u128");
    let inner = match (found.find('`'), found.rfind('`')) {
        (Some(a), Some(b)) if b > a && !found.starts_with("string") => found[a + 1..b].to_string(),
        _ => found.to_string(),
    };
    if out_of_range {
        format!("{inner} (out of range)")
    } else {
        inner
    }
}

/// Reads serde's and the TOML parser's messages (`unknown field`, `missing field`, `invalid type`)
/// into the scene's own wording.
fn classify(text: &str, span: Option<std::ops::Range<usize>>, key: &str, message: &str) -> FieldError {
    let (head, expected) = match message.split_once(", expected ") {
        Some((h, x)) => (h, Some(x.trim())),
        None => (message, None),
    };
    let join = |k: &str| if key.is_empty() { k.to_string() } else { format!("{key}.{k}") };
    if let Some(name) = head.strip_prefix("missing field ") {
        let name = name.trim_matches('`');
        return FieldError::new(join(name), "(missing)", "a value: this key is required");
    }
    if let Some(name) = head.strip_prefix("unknown field ") {
        let name = name.trim_matches('`');
        let allowed = expected.map_or("only the keys of this table in spec/scene-format.md".to_string(), |x| {
            format!("one of {}", x.trim_start_matches("one of ").replace('`', ""))
        });
        // Inside an internally tagged enum (`shell.mesh`) the path stops at the enum: add the key.
        let path = if key.is_empty() {
            name.to_string()
        } else if key.rsplit('.').next() == Some(name) {
            key.to_string()
        } else {
            join(name)
        };
        return FieldError::new(path, "(unknown key)", allowed);
    }
    if let Some(found) = head.strip_prefix("invalid type: ").or_else(|| head.strip_prefix("invalid value: ")) {
        let expected = expected.unwrap_or("");
        let allowed = match expected {
            "f64" => "a number".to_string(),
            "u64" | "usize" => format!("a whole number from 0 to {}", u64::MAX),
            "a boolean" => "true or false".to_string(),
            x if x.starts_with("internally tagged enum") => match choices(text, &span, key, "{ kind = \"?\" }") {
                Some(c) => format!("a table {{ kind = {c}, ... }} (keys in spec/scene-format.md)"),
                None => "a table { kind = ..., ... } (keys in spec/scene-format.md)".to_string(),
            },
            other => other.to_string(),
        };
        let kind = if head.starts_with("invalid type") { " (wrong type)" } else { "" };
        let negative = found.contains("integer `-");
        let value = format!("{}{kind}", found_value(found));
        let allowed = if negative && kind.is_empty() { format!("{allowed} (not negative)") } else { allowed };
        return FieldError::new(key, value, allowed);
    }
    if let Some(n) = head.strip_prefix("invalid length ") {
        let want = expected
            .and_then(|x| x.strip_prefix("an array of length "))
            .map(str::to_string)
            .or_else(|| wanted_length(text, key))
            .unwrap_or_else(|| "?".into());
        let value = written(text, &span).map_or(format!("{n} elements"), |w| format!("{w} ({n} elements)"));
        return FieldError::new(key, value, format!("exactly {want} elements"));
    }
    if head.starts_with("unknown variant ") {
        return FieldError::new(
            key,
            head.trim_start_matches("unknown variant ").to_string(),
            expected.unwrap_or("").replace('`', "\""),
        );
    }
    if head.contains("wanted string or table") {
        let value = written(text, &span).map_or("(this value)".to_string(), |w| format!("{w} (wrong type)"));
        let allowed = choices(text, &span, key, "\"?\"")
            .map_or("a string naming a choice (spec/scene-format.md)".into(), |c| format!("one of {c}"));
        return FieldError::new(key, value, allowed);
    }
    if head.contains("overflowed") {
        let value =
            written(text, &span).map_or("(this number)".to_string(), |w| format!("{w} (overflows 64-bit floats)"));
        return FieldError::new(
            if key.is_empty() { "(syntax)" } else { key },
            value,
            "a number of magnitude below 1.8e308",
        );
    }
    if head.starts_with("duplicate key") {
        let name = written(text, &span).unwrap_or_default();
        let table = span.as_ref().map(|s| table_above(text, s.start)).unwrap_or_default();
        let path = match (table.is_empty(), name.is_empty()) {
            (_, true) => "(duplicate key)".to_string(),
            (true, false) => name,
            (false, false) => format!("{table}.{name}"),
        };
        return FieldError::new(path, "(given twice)", "each key once in its table");
    }
    // Anything else is TOML syntax.
    let where_ = if key.is_empty() { "(syntax)" } else { key };
    FieldError::new(where_, format!("syntax error: {head}"), expected.map_or("valid TOML".to_string(), str::to_string))
}
