//! Export to the FuzzyLite Language (FLL), so fuzzylite and pyfuzzylite compute the same outputs.

use std::fmt::Write as _;

use crate::Controller;

impl Controller {
    /// Writes the controller in the FuzzyLite Language.
    ///
    /// fuzzylite (6 and later) and pyfuzzylite (8) load the text and compute the same crisp outputs
    /// as [`Controller::infer`] (up to rounding; where nothing fires they give NaN where `infer`
    /// gives `None`):
    /// - each input variable has `lock-range: true`, which clamps inputs to the range as `infer` does;
    /// - each output dimension is an `OutputVariable` with `aggregation: none` and the
    ///   `WeightedAverage` defuzzifier, and each singleton is a `Constant` term of every output
    ///   variable (`aggregation: none` makes fuzzylite 8 add up the strengths of rules that share a
    ///   singleton, which is our `Σ wᵢcᵢ / Σ wᵢ`);
    /// - the rule block's `conjunction` is the t-norm (`Minimum` or `AlgebraicProduct`), with
    ///   `implication: none` and `activation: General`.
    ///
    /// Characters of `engine_name` other than ASCII letters, digits and `_` are written as `_`.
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
    ///     t_norm: TNorm::Minimum,
    ///     consequents: vec![0],
    /// })?;
    /// let fll = controller.to_fll("demo");
    /// assert!(fll.starts_with("Engine: demo\n"));
    /// assert!(fll.contains("  rule: if x is all then y is one\n"));
    /// # Ok::<(), fuzzy::FuzzyError>(())
    /// ```
    #[must_use]
    pub fn to_fll(&self, engine_name: &str) -> String {
        let engine_name: String = engine_name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        // Writing to a String cannot fail, hence the ignored results below.
        let mut fll = String::new();
        let _ = writeln!(fll, "Engine: {engine_name}");
        for input in self.inputs() {
            let _ = writeln!(fll, "InputVariable: {}", input.name);
            let _ = writeln!(fll, "  enabled: true");
            let _ = writeln!(fll, "  range: {} {}", input.min, input.max);
            let _ = writeln!(fll, "  lock-range: true");
            for set in &input.sets {
                let _ = writeln!(fll, "  term: {} {}", set.name, set.membership.fll());
            }
        }
        for (d, dimension) in self.output_dimensions().iter().enumerate() {
            let coordinates = self.singletons().iter().map(|s| s.point[d]);
            let min = coordinates.clone().fold(f64::INFINITY, f64::min);
            let max = coordinates.fold(f64::NEG_INFINITY, f64::max);
            let _ = writeln!(fll, "OutputVariable: {dimension}");
            let _ = writeln!(fll, "  enabled: true");
            let _ = writeln!(fll, "  range: {min} {max}");
            let _ = writeln!(fll, "  lock-range: false");
            let _ = writeln!(fll, "  aggregation: none");
            let _ = writeln!(fll, "  defuzzifier: WeightedAverage");
            let _ = writeln!(fll, "  default: nan");
            let _ = writeln!(fll, "  lock-previous: false");
            for singleton in self.singletons() {
                let _ = writeln!(
                    fll,
                    "  term: {} Constant {}",
                    singleton.name, singleton.point[d]
                );
            }
        }
        let _ = writeln!(fll, "RuleBlock: rules");
        let _ = writeln!(fll, "  enabled: true");
        let _ = writeln!(fll, "  conjunction: {}", self.t_norm().fll_name());
        let _ = writeln!(fll, "  disjunction: none");
        let _ = writeln!(fll, "  implication: none");
        let _ = writeln!(fll, "  activation: General");
        for rule in 0..self.rule_count() {
            let sets = self.antecedent_sets(rule);
            let antecedent: Vec<String> = self
                .inputs()
                .iter()
                .zip(sets)
                .map(|(input, j)| format!("{} is {}", input.name, input.sets[j].name))
                .collect();
            let singleton = &self.singletons()[self.consequents()[rule]].name;
            let consequent: Vec<String> = self
                .output_dimensions()
                .iter()
                .map(|dimension| format!("{dimension} is {singleton}"))
                .collect();
            let _ = writeln!(
                fll,
                "  rule: if {} then {}",
                antecedent.join(" and "),
                consequent.join(" and ")
            );
        }
        fll
    }
}
