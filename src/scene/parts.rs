//! Named lists of parts: `[[shells]]` and `[[couplings]]` (spec/scene-format.md, "Named parts").
//!
//! A `[[shells]]` entry is a `[shell]` section with a `name`; a `[[couplings]]` entry names its
//! shell and carries its own law. The single `[shell]`, `[coupling]` and `[porous]` are a
//! shorthand for one shell named `shell` and one coupling named `coupling` (their columns follow
//! the one rule, `shell_…`, `coupling_…`: spec/scene-format.md, "Column names"). [`Scene::shell_parts`] and [`Scene::coupling_parts`] give both forms as one list.

use super::{PorousSpec, Scene};
use crate::coupling::{DragUpdate, Law, Sides};
use crate::error::FieldError;
use crate::model::coupling::{CouplingReference, CouplingSpec};
use crate::porous::PorousLayer;
use crate::shell::config::ShellSpec;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One `[[shells]]` entry: a name and every key of `[shell]`.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedShell {
    /// The part's name: the prefix of its columns and VTK frames (`canopy_kinetic_energy [J]`,
    /// `vtk/canopy_0000.vtk`). Letters, digits and `_`, unique among the shells.
    pub name: String,
    pub spec: ShellSpec,
}

impl<'de> Deserialize<'de> for NamedShell {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(d)?;
        let name = match table.remove("name") {
            Some(toml::Value::String(s)) => s,
            Some(other) => {
                return Err(D::Error::custom(format!("invalid type: {}, expected a string", other.type_str())))
            }
            None => return Err(D::Error::missing_field("name")),
        };
        // The entry's own keys are read here, below the document's parser: their path inside the
        // entry goes up with the message, so that the error names the key (`shells[0].velocity`).
        let spec = serde_path_to_error::deserialize::<_, ShellSpec>(toml::Value::Table(table))
            .map_err(|e| D::Error::custom(super::inner_error(&e.path().to_string(), e.inner().message())))?;
        Ok(Self { name, spec })
    }
}

impl Serialize for NamedShell {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut table = match toml::Value::try_from(&self.spec).map_err(serde::ser::Error::custom)? {
            toml::Value::Table(t) => t,
            _ => return Err(serde::ser::Error::custom("a shell serialises as a table")),
        };
        table.insert("name".into(), toml::Value::String(self.name.clone()));
        table.serialize(s)
    }
}

/// One `[[couplings]]` entry: a coupling of the shell part `shell` with the fluid.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NamedCoupling {
    /// The coupling's name: the prefix of its columns (`canopy_flow_force_x [N]`). Letters, digits
    /// and `_`, unique among the couplings.
    pub name: String,
    /// The name of the shell part it couples.
    pub shell: String,
    /// The Ergun law of this fabric (the keys of `[porous]`). Default: the scene's `[porous]`.
    /// A porous coupling needs one of the two; a wall reads none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub porous: Option<PorousSpec>,
    /// `{ kind = "porous" }` or `{ kind = "impermeable", factor = 0.1 }`, as `coupling.law`.
    #[serde(default = "crate::model::coupling::default_law")]
    pub law: Law,
    /// As `coupling.drag_update`.
    #[serde(default)]
    pub drag_update: DragUpdate,
    /// As `coupling.sides`.
    #[serde(default)]
    pub sides: Sides,
    /// As `coupling.reference`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<CouplingReference>,
}

/// A shell part as the model builds it: name, key path in the scene (for messages), section.
pub struct ShellPartSpec<'a> {
    pub name: &'a str,
    pub key: String,
    pub spec: &'a ShellSpec,
}

/// A coupling as the model builds it: name, key path, section, its shell's name, its law's section.
pub struct CouplingPartSpec<'a> {
    pub name: &'a str,
    pub key: String,
    pub spec: CouplingSpec,
    pub shell: &'a str,
    pub porous: Option<&'a PorousSpec>,
}

/// Names usable in column and file names.
fn good_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl Scene {
    /// Every shell part: the single `[shell]` (named `shell`), then `[[shells]]` in order.
    pub fn shell_parts(&self) -> Vec<ShellPartSpec<'_>> {
        let mut v = Vec::new();
        if let Some(s) = &self.shell {
            v.push(ShellPartSpec { name: "shell", key: "shell".into(), spec: s });
        }
        for (i, s) in self.shells.iter().enumerate() {
            v.push(ShellPartSpec { name: &s.name, key: format!("shells[{i}]"), spec: &s.spec });
        }
        v
    }

    /// Every coupling: the single `[coupling]` (named `coupling`, of the shell `shell`, with the
    /// law of `[porous]`), then `[[couplings]]` in order.
    pub fn coupling_parts(&self) -> Vec<CouplingPartSpec<'_>> {
        let mut v = Vec::new();
        if let Some(c) = &self.coupling {
            v.push(CouplingPartSpec {
                name: "coupling",
                key: "coupling".into(),
                spec: c.clone(),
                shell: "shell",
                porous: self.porous.as_ref(),
            });
        }
        for (i, c) in self.couplings.iter().enumerate() {
            v.push(CouplingPartSpec {
                name: &c.name,
                key: format!("couplings[{i}]"),
                spec: c_spec(c),
                shell: &c.shell,
                porous: c.porous.as_ref().or(self.porous.as_ref()),
            });
        }
        v
    }

    /// Range checks of the named lists: names, the shells the couplings name, their laws.
    pub(crate) fn validate_parts(&self, errs: &mut Vec<FieldError>) {
        let mut names = Vec::new();
        for p in self.shell_parts() {
            if p.key != "shell" {
                if !good_name(p.name) {
                    errs.push(FieldError::new(format!("{}.name", p.key), format!("{:?}", p.name), NAME_RULE));
                }
                p.spec.validate(&p.key, errs);
            }
            if names.contains(&p.name) || ["fluid", "sheet"].contains(&p.name) {
                errs.push(FieldError::new(
                    format!("{}.name", p.key),
                    format!("{:?}", p.name),
                    "a name no other shell has (not \"fluid\" or \"sheet\": their columns and frames)",
                ));
            }
            names.push(p.name);
        }
        // Names prefix columns (`NAME_stable_dt [s]`) in one name space across the kinds.
        let cables: Vec<&str> = self.cables.iter().map(|c| c.config.name.as_str()).collect();
        let mut coupled: Vec<&str> = self.coupling.iter().map(|_| "shell").collect();
        let mut seen = Vec::new();
        for (i, c) in self.couplings.iter().enumerate() {
            let key = format!("couplings[{i}]");
            if !good_name(&c.name) {
                errs.push(FieldError::new(format!("{key}.name"), format!("{:?}", c.name), NAME_RULE));
            }
            if c.name == "coupling" && self.coupling.is_some() || seen.contains(&&c.name) {
                errs.push(FieldError::new(
                    format!("{key}.name"),
                    format!("{:?}", c.name),
                    "a name no other coupling has",
                ));
            }
            seen.push(&c.name);
            if names.contains(&c.name.as_str())
                || cables.contains(&c.name.as_str())
                || ["fluid", "sheet"].contains(&c.name.as_str())
            {
                errs.push(FieldError::new(
                    format!("{key}.name"),
                    format!("{:?}", c.name),
                    "a name no shell or cable has (not \"fluid\" or \"sheet\"): it prefixes the coupling's columns",
                ));
            }
            // The implicit drag's and the wall's predictor of a shell's v* leaves the force
            // buffer out, so a second coupling on the same shell would not see the first's impulse.
            if coupled.contains(&c.shell.as_str()) {
                errs.push(FieldError::new(
                    format!("{key}.shell"),
                    format!("{:?}", c.shell),
                    "a shell no other coupling couples (one coupling per shell)",
                ));
            }
            coupled.push(&c.shell);
            if !names.contains(&c.shell.as_str()) {
                errs.push(FieldError::new(
                    format!("{key}.shell"),
                    format!("{:?}", c.shell),
                    format!("the name of a shell part: one of {names:?}"),
                ));
            }
            if let Some(p) = &c.porous {
                let mut own = Vec::new();
                p.validate(&mut own);
                errs.extend(own.into_iter().map(|mut e| {
                    e.path = format!("{key}.{}", e.path);
                    e
                }));
            } else if c.law == Law::Porous && self.porous.is_none() {
                errs.push(FieldError::new(
                    format!("{key}.porous"),
                    "(missing)",
                    "the fabric's Ergun law: a [couplings.porous] table or the scene's [porous]",
                ));
            }
            c_spec(c).validate_at(&key, errs);
            if self.fluid.is_none() {
                errs.push(FieldError::new(key.clone(), "a coupling without a fluid", "a scene with [fluid]"));
            }
        }
    }
}

const NAME_RULE: &str = "a non-empty name of letters, digits and _ (it prefixes column and file names)";

fn c_spec(c: &NamedCoupling) -> CouplingSpec {
    CouplingSpec { law: c.law, drag_update: c.drag_update, sides: c.sides, reference: c.reference }
}

/// The law a wall carries but never reads (C62): its pushes come from the constraint alone.
pub fn wall_layer() -> PorousLayer {
    PorousLayer::new(crate::porous::Ergun::new(1.0, 0.0).expect("a valid law"), 1.0).expect("a valid layer")
}
