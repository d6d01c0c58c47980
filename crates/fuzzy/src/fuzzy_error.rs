//! The one error type of the crate: everything that can be wrong with a controller definition or file.

/// What is wrong with a controller definition, a consequent list or a controller file.
///
/// A [`Controller`](crate::Controller) that was built is valid, so inference never returns this;
/// it comes from [`Controller::new`](crate::Controller::new),
/// [`Controller::set_consequents`](crate::Controller::set_consequents) and
/// [`Controller::from_json`](crate::Controller::from_json).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FuzzyError {
    /// The definition has no input variables.
    #[error("the controller has no input variables")]
    NoInputs,
    /// The definition has more input variables than [`MAX_INPUTS`](crate::MAX_INPUTS).
    #[error("the controller has {count} input variables, at most {max} are supported")]
    TooManyInputs {
        /// How many input variables the definition has.
        count: usize,
        /// The supported maximum.
        max: usize,
    },
    /// An input variable has no fuzzy sets.
    #[error("input variable `{variable}` has no fuzzy sets")]
    NoSets {
        /// The input variable.
        variable: String,
    },
    /// An input variable has more fuzzy sets than [`MAX_SETS_PER_INPUT`](crate::MAX_SETS_PER_INPUT).
    #[error("input variable `{variable}` has {count} fuzzy sets, at most {max} are supported")]
    TooManySets {
        /// The input variable.
        variable: String,
        /// How many sets it has.
        count: usize,
        /// The supported maximum.
        max: usize,
    },
    /// An input variable's range is empty, inverted or not finite.
    #[error(
        "input variable `{variable}` has the range [{min}, {max}]: it must be finite with min < max"
    )]
    InvalidRange {
        /// The input variable.
        variable: String,
        /// The given minimum.
        min: f64,
        /// The given maximum.
        max: f64,
    },
    /// A fuzzy set's breakpoints are not finite or not in non-decreasing order.
    #[error(
        "fuzzy set `{set}` of input variable `{variable}` has breakpoints {breakpoints:?}: they must be finite and non-decreasing"
    )]
    InvalidBreakpoints {
        /// The input variable.
        variable: String,
        /// The fuzzy set.
        set: String,
        /// The breakpoints as given.
        breakpoints: Vec<f64>,
    },
    /// The definition has no output dimensions.
    #[error("the controller has no output dimensions")]
    NoOutputDimensions,
    /// The definition has more output dimensions than [`MAX_OUTPUT_DIMENSIONS`](crate::MAX_OUTPUT_DIMENSIONS).
    #[error("the controller has {count} output dimensions, at most {max} are supported")]
    TooManyDimensions {
        /// How many output dimensions the definition has.
        count: usize,
        /// The supported maximum.
        max: usize,
    },
    /// The definition has no singletons.
    #[error("the controller has no output singletons")]
    NoSingletons,
    /// A singleton's point does not have one coordinate per output dimension.
    #[error(
        "singleton `{singleton}` has {found} coordinates, the output space has {expected} dimensions"
    )]
    DimensionMismatch {
        /// The singleton.
        singleton: String,
        /// The number of output dimensions.
        expected: usize,
        /// The number of coordinates the singleton has.
        found: usize,
    },
    /// A singleton's point has a coordinate that is not finite.
    #[error("singleton `{singleton}` has a coordinate that is not finite: {point:?}")]
    NonFinitePoint {
        /// The singleton.
        singleton: String,
        /// The point as given.
        point: Vec<f64>,
    },
    /// A name is not an identifier (letters, digits, `_`, not starting with a digit) or is an FLL keyword.
    #[error(
        "{what} is named `{name}`: a name must be letters, digits and `_`, not start with a digit, and not be an FLL keyword"
    )]
    InvalidName {
        /// What carries the name, e.g. "fuzzy set of input variable `ball_angle`".
        what: String,
        /// The name as given.
        name: String,
    },
    /// Two things that must have distinct names share one.
    #[error("the name `{name}` is used twice among {among}")]
    DuplicateName {
        /// Where the names must be distinct, e.g. "the singletons".
        among: String,
        /// The repeated name.
        name: String,
    },
    /// The number of consequents is not the number of rules.
    #[error("{found} consequents were given, the rule base has {expected} rules")]
    ConsequentCount {
        /// The number of rules.
        expected: usize,
        /// The number of consequents given.
        found: usize,
    },
    /// A consequent is not the index of a singleton.
    #[error(
        "rule {rule} has the consequent {consequent}, but there are only {singletons} singletons"
    )]
    ConsequentOutOfRange {
        /// The rule (its index in the grid order).
        rule: usize,
        /// The consequent given.
        consequent: usize,
        /// The number of singletons.
        singletons: usize,
    },
    /// A controller file names a consequent that is not one of its singletons.
    #[error("rule {rule} has the consequent `{name}`, which is not one of the singletons")]
    UnknownSingleton {
        /// The rule (its index in the grid order).
        rule: usize,
        /// The name given.
        name: String,
    },
    /// A controller file is not tagged as a fuzzy controller.
    #[error("the file's `format` is `{found}`, expected `fuzzy-controller`")]
    UnsupportedFormat {
        /// The `format` tag found.
        found: String,
    },
    /// A controller file has a version this crate does not read.
    #[error("the file's `version` is {found}, this crate reads version 1")]
    UnsupportedVersion {
        /// The `version` found.
        found: u64,
    },
    /// A controller file is not valid JSON of the expected shape (the message names the field, line and column).
    #[error("bad controller file: {0}")]
    Json(serde_json::Error),
}

// By hand rather than `#[from]`: the message already says the inner error, which as a `source` would be said a
// second time by every printer of the chain (`anyhow`'s `{:#}`).
impl From<serde_json::Error> for FuzzyError {
    fn from(error: serde_json::Error) -> Self {
        FuzzyError::Json(error)
    }
}
