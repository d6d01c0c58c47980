//! The versioned JSON controller file: saving and loading controllers as strings (no file IO here).

use serde::{Deserialize, Serialize};

use crate::{Controller, ControllerDefinition, FuzzyError, InputVariable, Singleton, TNorm};

/// The `format` tag of a controller file.
const FORMAT: &str = "fuzzy-controller";
/// The version of the file shape this crate writes and reads.
const VERSION: u64 = 1;

/// Just the tag and version, read first so a wrong version gets its own error.
#[derive(Deserialize)]
struct FileHeader {
    format: String,
    version: u64,
}

/// The whole file; consequents are written by singleton name so a file reads like the rules.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerFile {
    format: String,
    version: u64,
    t_norm: TNorm,
    inputs: Vec<InputVariable>,
    output_dimensions: Vec<String>,
    singletons: Vec<Singleton>,
    consequents: Vec<String>,
}

impl Controller {
    /// Writes the controller as a pretty-printed, versioned JSON document.
    ///
    /// The document is tagged `"format": "fuzzy-controller"`, `"version": 1`, and holds the input
    /// variables, output dimensions, singletons, t-norm and the consequents by singleton name.
    ///
    /// # Examples
    ///
    /// ```
    /// use fuzzy::{Controller, ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};
    ///
    /// let controller = Controller::new(ControllerDefinition {
    ///     inputs: vec![InputVariable::new("x", 0.0, 1.0, vec![
    ///         FuzzySet::new("all", Membership::Trapezoid { a: 0.0, b: 0.0, c: 1.0, d: 1.0 }),
    ///     ])],
    ///     output_dimensions: vec!["y".to_owned()],
    ///     singletons: vec![Singleton::new("one", [1.0])],
    ///     t_norm: TNorm::Product,
    ///     consequents: vec![0],
    /// })?;
    /// let json = controller.to_json_pretty();
    /// assert!(json.contains("\"format\": \"fuzzy-controller\""));
    /// let loaded = Controller::from_json(&json)?;
    /// assert_eq!(loaded.definition(), controller.definition());
    /// # Ok::<(), fuzzy::FuzzyError>(())
    /// ```
    #[must_use]
    pub fn to_json_pretty(&self) -> String {
        let definition = self.definition();
        let file = ControllerFile {
            format: FORMAT.to_owned(),
            version: VERSION,
            t_norm: definition.t_norm,
            inputs: definition.inputs.clone(),
            output_dimensions: definition.output_dimensions.clone(),
            singletons: definition.singletons.clone(),
            consequents: definition
                .consequents
                .iter()
                .map(|&c| definition.singletons[c].name.clone())
                .collect(),
        };
        // Plain structs of strings, numbers and lists: serialising them cannot fail.
        serde_json::to_string_pretty(&file).expect("a controller file always serialises")
    }

    /// Reads a controller from a JSON document written by [`Controller::to_json_pretty`], and checks it.
    ///
    /// # Errors
    ///
    /// Returns [`FuzzyError::Json`] for malformed JSON or a missing, unknown or mistyped field (the
    /// message names the field, line and column), [`FuzzyError::UnsupportedFormat`] or
    /// [`FuzzyError::UnsupportedVersion`] for a wrong tag or version,
    /// [`FuzzyError::UnknownSingleton`] for a consequent that names no singleton, and any error of
    /// [`Controller::new`] for a definition that is not valid.
    pub fn from_json(json: &str) -> Result<Self, FuzzyError> {
        let header: FileHeader = serde_json::from_str(json)?;
        if header.format != FORMAT {
            return Err(FuzzyError::UnsupportedFormat {
                found: header.format,
            });
        }
        if header.version != VERSION {
            return Err(FuzzyError::UnsupportedVersion {
                found: header.version,
            });
        }
        let file: ControllerFile = serde_json::from_str(json)?;
        let consequents = file
            .consequents
            .iter()
            .enumerate()
            .map(|(rule, name)| {
                file.singletons
                    .iter()
                    .position(|singleton| singleton.name == *name)
                    .ok_or_else(|| FuzzyError::UnknownSingleton {
                        rule,
                        name: name.clone(),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(ControllerDefinition {
            inputs: file.inputs,
            output_dimensions: file.output_dimensions,
            singletons: file.singletons,
            t_norm: file.t_norm,
            consequents,
        })
    }
}
