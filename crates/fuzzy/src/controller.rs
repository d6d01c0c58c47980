//! The built, valid controller: allocation-free inference over the grid rule base, and its views.

use crate::controller_definition::check_consequents;
use crate::{
    ControllerDefinition, CrispOutput, FuzzyError, InputVariable, MAX_INPUTS,
    MAX_OUTPUT_DIMENSIONS, MAX_SETS_PER_INPUT, Singleton, TNorm,
};

/// A fuzzy logic controller that was checked when it was built, so inference cannot fail.
///
/// # Examples
///
/// ```
/// use fuzzy::{Controller, ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};
///
/// let definition = ControllerDefinition {
///     inputs: vec![InputVariable::new("distance", 0.0, 1000.0, vec![
///         FuzzySet::new("near", Membership::Trapezoid { a: 0.0, b: 0.0, c: 0.0, d: 1000.0 }),
///         FuzzySet::new("far", Membership::Trapezoid { a: 0.0, b: 1000.0, c: 1000.0, d: 1000.0 }),
///     ])],
///     output_dimensions: vec!["speed".to_owned()],
///     singletons: vec![Singleton::new("stop", [0.0]), Singleton::new("go", [1.0])],
///     t_norm: TNorm::Minimum,
///     consequents: vec![0, 1],
/// };
/// let controller = Controller::new(definition)?;
/// let output = controller.infer(&[250.0]).expect("a set fires everywhere");
/// assert_eq!(output.as_slice(), &[0.25]);
/// assert_eq!(controller.nearest_singleton(&output), 0);
/// assert_eq!(controller.rules_in_words()[1], "IF distance IS far THEN go");
/// # Ok::<(), fuzzy::FuzzyError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Controller {
    definition: ControllerDefinition,
    compiled_inputs: Vec<CompiledInput>,
    singleton_points: Vec<[f64; MAX_OUTPUT_DIMENSIONS]>,
    /// The point of each rule's consequent, kept in step with `definition.consequents`.
    rule_points: Vec<[f64; MAX_OUTPUT_DIMENSIONS]>,
    /// How far apart in the rule grid two neighbouring sets of each input are.
    strides: [usize; MAX_INPUTS],
}

// A bit per set must fit the `u8` masks of `infer`.
const _: () = assert!(MAX_SETS_PER_INPUT <= 8);
// `infer` has one arm per input count, 1 to 6.
const _: () = assert!(MAX_INPUTS == 6);

/// Up to this many inputs, inference visits all `2^N` combinations of fired sets rather than only the fired rules.
const PAIRED_INPUTS: usize = 2;

/// An input variable reduced to what inference reads.
#[derive(Clone, Debug)]
struct CompiledInput {
    min: f64,
    max: f64,
    set_count: usize,
    sets: [CompiledSet; MAX_SETS_PER_INPUT],
}

/// A trapezoid `[a, b, c, d]` as two edges, evaluated without branches:
/// the degree is `min(1, rise, fall)` on `[a, d]` and 0 elsewhere, where
/// `rise = (x - a) * rise_slope + rise_offset` and `fall = (d - x) * fall_slope + fall_offset`.
/// A vertical edge (`a == b` or `c == d`) has slope 0 and offset 1, so it never limits the degree.
#[derive(Clone, Copy, Debug, Default)]
struct CompiledSet {
    a: f64,
    d: f64,
    rise_slope: f64,
    rise_offset: f64,
    fall_slope: f64,
    fall_offset: f64,
}

impl CompiledSet {
    fn new([a, b, c, d]: [f64; 4]) -> Self {
        let edge = |from: f64, to: f64| {
            if to > from {
                (1.0 / (to - from), 0.0)
            } else {
                (0.0, 1.0)
            }
        };
        let (rise_slope, rise_offset) = edge(a, b);
        let (fall_slope, fall_offset) = edge(c, d);
        Self {
            a,
            d,
            rise_slope,
            rise_offset,
            fall_slope,
            fall_offset,
        }
    }

    /// Returns the degree of membership of `x` (0 for a NaN `x`).
    #[inline(always)]
    fn degree(&self, x: f64) -> f64 {
        let rise = (x - self.a) * self.rise_slope + self.rise_offset;
        let fall = (self.d - x) * self.fall_slope + self.fall_offset;
        let degree = min(min(rise, fall), 1.0);
        if x >= self.a && x <= self.d {
            degree
        } else {
            0.0
        }
    }
}

impl Controller {
    /// Checks a definition and builds the controller.
    ///
    /// # Errors
    ///
    /// Returns the first problem found, naming the variable, set or singleton concerned: no inputs,
    /// sets, output dimensions or singletons; too many of them (see [`MAX_INPUTS`],
    /// [`MAX_SETS_PER_INPUT`], [`MAX_OUTPUT_DIMENSIONS`]); an empty, inverted or non-finite range;
    /// non-finite or unordered breakpoints; a name that is not an identifier or is an FLL keyword;
    /// a repeated name; a singleton whose point has the wrong dimension or is not finite; a wrong
    /// number of consequents or a consequent that is not a singleton index.
    pub fn new(definition: ControllerDefinition) -> Result<Self, FuzzyError> {
        definition.validate_antecedents_and_singletons()?;
        check_consequents(
            &definition.consequents,
            definition.rule_count(),
            definition.singletons.len(),
        )?;
        let compiled_inputs = definition.inputs.iter().map(compile_input).collect();
        let singleton_points: Vec<_> = definition
            .singletons
            .iter()
            .map(|singleton| {
                let mut point = [0.0; MAX_OUTPUT_DIMENSIONS];
                point[..singleton.point.len()].copy_from_slice(&singleton.point);
                point
            })
            .collect();
        let rule_points = definition
            .consequents
            .iter()
            .map(|&c| singleton_points[c])
            .collect();
        let mut strides = [0; MAX_INPUTS];
        let mut stride = 1;
        for (slot, input) in strides.iter_mut().zip(&definition.inputs).rev() {
            *slot = stride;
            stride *= input.sets.len();
        }
        Ok(Self {
            definition,
            compiled_inputs,
            singleton_points,
            rule_points,
            strides,
        })
    }

    /// Infers the crisp output for one input vector: the centre of area `Σ wᵢcᵢ / Σ wᵢ` of the fired
    /// rules' singletons, `wᵢ` being the t-norm of rule `i`'s antecedent memberships.
    ///
    /// Each input is clamped to its variable's range first. Returns `None` where no rule fires (a
    /// NaN input, or a gap between the sets). Allocates nothing; only the rules whose sets all have
    /// a nonzero membership are visited (with one or two inputs and at most two fired sets each,
    /// every pair of them, without branching: the same sum to the bit). Memberships are computed
    /// with precomputed reciprocal slopes, so they agree with
    /// [`Membership::degree`](crate::Membership::degree) (and fuzzylite) to within rounding.
    ///
    /// # Panics
    ///
    /// Panics if `inputs` does not hold exactly one value per input variable.
    #[must_use]
    pub fn infer(&self, inputs: &[f64]) -> Option<CrispOutput> {
        self.infer_dispatched::<true>(inputs)
    }

    /// [`Controller::infer`] visiting only the fired rules whatever the shape, for the tests that check both ways
    /// give the same bits.
    #[cfg(test)]
    pub(crate) fn infer_visiting_fired_rules(&self, inputs: &[f64]) -> Option<CrispOutput> {
        self.infer_dispatched::<false>(inputs)
    }

    #[inline(always)]
    fn infer_dispatched<const PAIRED: bool>(&self, inputs: &[f64]) -> Option<CrispOutput> {
        assert_eq!(
            inputs.len(),
            self.compiled_inputs.len(),
            "the controller takes {} inputs",
            self.compiled_inputs.len()
        );
        // One copy of the loop per input count, t-norm and (for the walking commands' two) output dimensions, so
        // the compiler unrolls it.
        macro_rules! dispatch {
            ($t_norm:expr, $dimensions:expr) => {
                match inputs.len() {
                    1 => self.infer_with::<1, $dimensions, PAIRED>(inputs, $t_norm),
                    2 => self.infer_with::<2, $dimensions, PAIRED>(inputs, $t_norm),
                    3 => self.infer_with::<3, $dimensions, PAIRED>(inputs, $t_norm),
                    4 => self.infer_with::<4, $dimensions, PAIRED>(inputs, $t_norm),
                    5 => self.infer_with::<5, $dimensions, PAIRED>(inputs, $t_norm),
                    _ => self.infer_with::<MAX_INPUTS, $dimensions, PAIRED>(inputs, $t_norm),
                }
            };
        }
        let two_dimensions = self.definition.output_dimensions.len() == 2;
        match (self.definition.t_norm, two_dimensions) {
            (TNorm::Minimum, true) => dispatch!(min, 2),
            (TNorm::Minimum, false) => dispatch!(min, MAX_OUTPUT_DIMENSIONS),
            (TNorm::Product, true) => dispatch!(product, 2),
            (TNorm::Product, false) => dispatch!(product, MAX_OUTPUT_DIMENSIONS),
        }
    }

    /// Infers with `N` inputs (`inputs.len() == N`, checked by `infer`) into the first `D` output dimensions
    /// (all of them: `infer` picks `D` 2 only for two-dimensional outputs).
    /// With `PAIRED` false it always visits only the fired rules.
    #[inline(always)]
    fn infer_with<const N: usize, const D: usize, const PAIRED: bool>(
        &self,
        inputs: &[f64],
        t_norm: impl Fn(f64, f64) -> f64,
    ) -> Option<CrispOutput> {
        let inputs: &[f64; N] = inputs.try_into().ok()?;
        let compiled: &[CompiledInput; N] = self.compiled_inputs.as_slice().try_into().ok()?;
        // Each input's set memberships, and a bit mask of its sets with a nonzero membership.
        let mut degrees = [[0.0f64; MAX_SETS_PER_INPUT]; N];
        let mut masks = [0u8; N];
        for i in 0..N {
            let input = &compiled[i];
            let x = inputs[i].clamp(input.min, input.max);
            for (j, set) in input.sets[..input.set_count].iter().enumerate() {
                let degree = set.degree(x);
                degrees[i][j] = degree;
                masks[i] |= u8::from(degree > 0.0) << j;
            }
            if masks[i] == 0 {
                return None;
            }
        }
        // With at most two sets fired per input (always so for a partition like the paper's) and one or two inputs,
        // every combination of the two is visited without branching, a missing second set weighing 0. It saves
        // a fifth for position-reaching's 9 rules; for ball-chasing's 27 the 8 combinations cost more than the
        // branches they save (BENCHMARKS.md).
        if PAIRED && N <= PAIRED_INPUTS && masks.iter().all(|mask| mask.count_ones() <= 2) {
            return self.infer_paired::<N, D>(&degrees, &masks, t_norm);
        }
        self.infer_fired::<N, D>(&degrees, &masks, t_norm)
    }

    /// Sums the rules of every combination of each input's (at most two) fired sets, `2^N` of them in ascending rule
    /// order, a missing second set weighing 0.
    ///
    /// The sums are bit for bit those of [`Controller::infer_fired`]: the same products are added in the same order,
    /// and the extra terms are exact zeros.
    #[inline(always)]
    fn infer_paired<const N: usize, const D: usize>(
        &self,
        degrees: &[[f64; MAX_SETS_PER_INPUT]; N],
        masks: &[u8; N],
        t_norm: impl Fn(f64, f64) -> f64,
    ) -> Option<CrispOutput> {
        // Per input: the grid offsets of its lower and higher fired set, and their memberships.
        let mut offsets = [[0usize; 2]; N];
        let mut weights = [[0.0f64; 2]; N];
        for i in 0..N {
            let low = masks[i].trailing_zeros() as usize;
            let high = 7 - masks[i].leading_zeros() as usize;
            offsets[i] = [low * self.strides[i], high * self.strides[i]];
            weights[i] = [
                degrees[i][low],
                if high == low { 0.0 } else { degrees[i][high] },
            ];
        }
        let mut sum = [0.0f64; MAX_OUTPUT_DIMENSIONS];
        let mut total = 0.0;
        for combination in 0..1usize << N {
            // The first input's choice is the most significant bit, so rules come in ascending order.
            let side = |i: usize| (combination >> (N - 1 - i)) & 1;
            let mut strength = weights[0][side(0)];
            let mut rule = offsets[0][side(0)];
            for i in 1..N {
                strength = t_norm(strength, weights[i][side(i)]);
                rule += offsets[i][side(i)];
            }
            let point = &self.rule_points[rule];
            for d in 0..D {
                sum[d] += strength * point[d];
            }
            total += strength;
        }
        self.centre_of_area(sum, total)
    }

    /// Sums the rules whose sets all have a nonzero membership, in ascending rule order.
    #[inline(always)]
    fn infer_fired<const N: usize, const D: usize>(
        &self,
        degrees: &[[f64; MAX_SETS_PER_INPUT]; N],
        masks: &[u8; N],
        t_norm: impl Fn(f64, f64) -> f64,
    ) -> Option<CrispOutput> {
        // Walk the product of the fired sets like an odometer, the last input turning fastest:
        // `remaining[i]` holds input i's fired sets not yet visited, its lowest bit the current one.
        let mut remaining = *masks;
        let mut sum = [0.0f64; MAX_OUTPUT_DIMENSIONS];
        let mut total = 0.0;
        loop {
            let j = remaining[0].trailing_zeros() as usize;
            let mut strength = degrees[0][j];
            let mut rule = j * self.strides[0];
            for i in 1..N {
                let j = remaining[i].trailing_zeros() as usize;
                strength = t_norm(strength, degrees[i][j]);
                rule += j * self.strides[i];
            }
            let point = &self.rule_points[rule];
            for d in 0..D {
                sum[d] += strength * point[d];
            }
            total += strength;

            let mut i = N;
            loop {
                if i == 0 {
                    return self.centre_of_area(sum, total);
                }
                i -= 1;
                remaining[i] &= remaining[i] - 1;
                if remaining[i] != 0 {
                    break;
                }
                remaining[i] = masks[i];
            }
        }
    }

    fn centre_of_area(&self, sum: [f64; MAX_OUTPUT_DIMENSIONS], total: f64) -> Option<CrispOutput> {
        // A product of tiny memberships can underflow to zero: then nothing fired in effect.
        if total <= 0.0 {
            return None;
        }
        let values = sum.map(|s| s / total);
        Some(CrispOutput::new(
            values,
            self.definition.output_dimensions.len(),
            total,
        ))
    }

    /// Writes the firing strength of every rule at `inputs` into `strengths`, in rule order (0 for a rule that
    /// does not fire): the same t-norm products, of the same memberships, that [`Controller::infer`] weighs the
    /// rules' singletons with. A learner uses them to tell, without running anything, whether another consequent
    /// of one rule could change the crisp output at `inputs`.
    ///
    /// # Panics
    ///
    /// Panics if `inputs` does not hold exactly one value per input variable.
    ///
    /// # Examples
    ///
    /// ```
    /// use fuzzy::{Controller, ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};
    ///
    /// let angle = InputVariable::new("angle", -90.0, 90.0, vec![
    ///     FuzzySet::new("left", Membership::Trapezoid { a: -90.0, b: -90.0, c: -45.0, d: 0.0 }),
    ///     FuzzySet::new("right", Membership::Trapezoid { a: -45.0, b: 0.0, c: 90.0, d: 90.0 }),
    /// ]);
    /// let controller = Controller::new(ControllerDefinition {
    ///     inputs: vec![angle],
    ///     output_dimensions: vec!["turn".into()],
    ///     singletons: vec![Singleton::new("a", [-1.0]), Singleton::new("b", [1.0])],
    ///     consequents: vec![0, 1],
    ///     t_norm: TNorm::Minimum,
    /// })
    /// .unwrap();
    /// let mut strengths = Vec::new();
    /// controller.firing_strengths(&[-22.5], &mut strengths);
    /// assert_eq!(strengths, vec![0.5, 0.5]);
    /// ```
    pub fn firing_strengths(&self, inputs: &[f64], strengths: &mut Vec<f64>) {
        assert_eq!(
            inputs.len(),
            self.compiled_inputs.len(),
            "the controller takes {} inputs",
            self.compiled_inputs.len()
        );
        let mut degrees = [[0.0f64; MAX_SETS_PER_INPUT]; MAX_INPUTS];
        for (i, input) in self.compiled_inputs.iter().enumerate() {
            let x = inputs[i].clamp(input.min, input.max);
            for (j, set) in input.sets[..input.set_count].iter().enumerate() {
                degrees[i][j] = set.degree(x);
            }
        }
        let t_norm = match self.definition.t_norm {
            TNorm::Minimum => min,
            TNorm::Product => product,
        };
        strengths.clear();
        strengths.extend((0..self.rule_points.len()).map(|rule| {
            let set = |i: usize| (rule / self.strides[i]) % self.compiled_inputs[i].set_count;
            let mut strength = degrees[0][set(0)];
            for (i, input_degrees) in degrees
                .iter()
                .enumerate()
                .take(self.compiled_inputs.len())
                .skip(1)
            {
                strength = t_norm(strength, input_degrees[set(i)]);
            }
            strength
        }));
    }

    /// Returns the index of the singleton nearest to `output` (Euclidean; ties go to the lower index).
    ///
    /// This is how a walking layer turns the crisp output into one walking command.
    ///
    /// # Panics
    ///
    /// Panics if `output` does not have this controller's number of output dimensions.
    #[must_use]
    pub fn nearest_singleton(&self, output: &CrispOutput) -> usize {
        let point = output.as_slice();
        assert_eq!(
            point.len(),
            self.definition.output_dimensions.len(),
            "the output has the wrong number of dimensions"
        );
        let mut best = 0;
        let mut best_distance = f64::INFINITY;
        for (k, singleton) in self.singleton_points.iter().enumerate() {
            let distance: f64 = point
                .iter()
                .zip(singleton)
                .map(|(x, y)| (x - y) * (x - y))
                .sum();
            if distance < best_distance {
                best = k;
                best_distance = distance;
            }
        }
        best
    }

    /// Returns the number of rules, `M = L1 × … × LN`.
    #[must_use]
    pub fn rule_count(&self) -> usize {
        self.rule_points.len()
    }

    /// Returns the input variables.
    #[must_use]
    pub fn inputs(&self) -> &[InputVariable] {
        &self.definition.inputs
    }

    /// Returns the names of the output dimensions.
    #[must_use]
    pub fn output_dimensions(&self) -> &[String] {
        &self.definition.output_dimensions
    }

    /// Returns the output singletons.
    #[must_use]
    pub fn singletons(&self) -> &[Singleton] {
        &self.definition.singletons
    }

    /// Returns the t-norm.
    #[must_use]
    pub fn t_norm(&self) -> TNorm {
        self.definition.t_norm
    }

    /// Returns the consequents, one singleton index per rule in the grid order.
    #[must_use]
    pub fn consequents(&self) -> &[usize] {
        &self.definition.consequents
    }

    /// Returns the definition the controller was built from, with its current consequents.
    #[must_use]
    pub fn definition(&self) -> &ControllerDefinition {
        &self.definition
    }

    /// Replaces all consequents at once (what the GA does for each chromosome); allocates nothing.
    ///
    /// # Errors
    ///
    /// Returns [`FuzzyError::ConsequentCount`] if there is not one consequent per rule, and
    /// [`FuzzyError::ConsequentOutOfRange`] if one is not a singleton index; the controller is
    /// then left unchanged.
    pub fn set_consequents(&mut self, consequents: &[usize]) -> Result<(), FuzzyError> {
        check_consequents(consequents, self.rule_count(), self.singleton_points.len())?;
        self.definition.consequents.copy_from_slice(consequents);
        for (point, &c) in self.rule_points.iter_mut().zip(consequents) {
            *point = self.singleton_points[c];
        }
        Ok(())
    }

    /// Returns the index of each input's fuzzy set in rule `rule` (row-major, last input fastest).
    pub(crate) fn antecedent_sets(&self, rule: usize) -> [usize; MAX_INPUTS] {
        let mut sets = [0; MAX_INPUTS];
        let mut rest = rule;
        for (i, input) in self.compiled_inputs.iter().enumerate().rev() {
            sets[i] = rest % input.set_count;
            rest /= input.set_count;
        }
        sets
    }

    /// Returns rule `rule`'s antecedents: for each input, in the inputs' order, the index of its fuzzy set in the
    /// rule (the grid's row-major order, the last input varying fastest); `None` past the last rule.
    ///
    /// # Examples
    ///
    /// ```
    /// use fuzzy::{Controller, ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};
    ///
    /// let sets = vec![
    ///     FuzzySet::new("low", Membership::Trapezoid { a: 0.0, b: 0.0, c: 0.0, d: 1.0 }),
    ///     FuzzySet::new("high", Membership::Trapezoid { a: 0.0, b: 1.0, c: 1.0, d: 1.0 }),
    /// ];
    /// let controller = Controller::new(ControllerDefinition {
    ///     inputs: vec![InputVariable::new("x", 0.0, 1.0, sets.clone()), InputVariable::new("y", 0.0, 1.0, sets)],
    ///     output_dimensions: vec!["speed".to_owned()],
    ///     singletons: vec![Singleton::new("slow", [0.0])],
    ///     t_norm: TNorm::Minimum,
    ///     consequents: vec![0; 4],
    /// })?;
    /// assert_eq!(controller.antecedents(1), Some(vec![0, 1]));
    /// assert_eq!(controller.antecedents(2), Some(vec![1, 0]));
    /// assert_eq!(controller.antecedents(4), None);
    /// # Ok::<(), fuzzy::FuzzyError>(())
    /// ```
    #[must_use]
    pub fn antecedents(&self, rule: usize) -> Option<Vec<usize>> {
        (rule < self.rule_count())
            .then(|| self.antecedent_sets(rule)[..self.compiled_inputs.len()].to_vec())
    }

    /// Lists the rules in words, one per rule in the grid order, e.g.
    /// `IF ball_distance IS near AND ball_angle IS left AND goal_angle IS centre THEN left_turn`.
    #[must_use]
    pub fn rules_in_words(&self) -> Vec<String> {
        (0..self.rule_count())
            .map(|rule| {
                let sets = self.antecedent_sets(rule);
                let antecedent: Vec<String> = self
                    .inputs()
                    .iter()
                    .zip(sets)
                    .map(|(input, j)| format!("{} IS {}", input.name, input.sets[j].name))
                    .collect();
                let consequent = &self.singletons()[self.consequents()[rule]].name;
                format!("IF {} THEN {consequent}", antecedent.join(" AND "))
            })
            .collect()
    }
}

fn compile_input(input: &InputVariable) -> CompiledInput {
    let mut sets = [CompiledSet::default(); MAX_SETS_PER_INPUT];
    for (slot, set) in sets.iter_mut().zip(&input.sets) {
        *slot = CompiledSet::new(set.membership.trapezoid());
    }
    CompiledInput {
        min: input.min,
        max: input.max,
        set_count: input.sets.len(),
        sets,
    }
}

/// The smaller of two numbers that are not NaN (one `minsd`, unlike the NaN-aware `f64::min`).
#[inline(always)]
fn min(x: f64, y: f64) -> f64 {
    if x < y { x } else { y }
}

/// The product t-norm.
#[inline(always)]
fn product(x: f64, y: f64) -> f64 {
    x * y
}
