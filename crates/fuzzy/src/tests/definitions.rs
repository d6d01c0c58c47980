//! Tests of the checks on definitions: every kind of bad one is refused with a name.

use crate::{Controller, ControllerDefinition, Membership, TNorm};

use super::{distance, position_reaching};

#[test]
fn every_kind_of_bad_definition_is_refused_with_a_name() {
    type Mutation = fn(&mut ControllerDefinition);
    let cases: Vec<(Mutation, &str)> = vec![
        (|d| d.inputs.clear(), "no input variables"),
        (
            |d| d.inputs = (0..7).map(|i| distance(&format!("d{i}"))).collect(),
            "7 input variables",
        ),
        (
            |d| d.inputs[1].sets.clear(),
            "`target_angle` has no fuzzy sets",
        ),
        (
            |d| {
                let set = d.inputs[0].sets[0].clone();
                d.inputs[0].sets = vec![set; 9];
            },
            "`target_distance` has 9 fuzzy sets",
        ),
        (
            |d| d.inputs[0].max = 0.0,
            "`target_distance` has the range [0, 0]",
        ),
        (
            |d| d.inputs[0].max = -1.0,
            "`target_distance` has the range [0, -1]",
        ),
        (
            |d| d.inputs[1].min = f64::NEG_INFINITY,
            "`target_angle` has the range [-inf, 180]",
        ),
        (
            |d| d.inputs[0].min = f64::NAN,
            "`target_distance` has the range [NaN, 3000]",
        ),
        (
            |d| {
                d.inputs[0].sets[1].membership = Membership::Triangle {
                    a: 300.0,
                    b: 2000.0,
                    c: 1000.0,
                }
            },
            "fuzzy set `medium` of input variable `target_distance` has breakpoints [300.0, 2000.0, 1000.0]",
        ),
        (
            |d| {
                d.inputs[1].sets[0].membership = Membership::Trapezoid {
                    a: 0.0,
                    b: f64::NAN,
                    c: 1.0,
                    d: 2.0,
                }
            },
            "fuzzy set `left` of input variable `target_angle` has breakpoints",
        ),
        (
            |d| d.inputs[1].sets[2].name = "left".to_owned(),
            "`left` is used twice among the fuzzy sets of input variable `target_angle`",
        ),
        (
            |d| d.inputs[1].name = "target_distance".to_owned(),
            "`target_distance` is used twice among the input variables and output dimensions",
        ),
        (
            |d| d.output_dimensions[1] = "target_angle".to_owned(),
            "`target_angle` is used twice among the input variables",
        ),
        (
            |d| d.output_dimensions[1] = "forward_speed".to_owned(),
            "`forward_speed` is used twice",
        ),
        (
            |d| d.inputs[0].name = "target distance".to_owned(),
            "an input variable is named `target distance`",
        ),
        (
            |d| d.inputs[0].sets[0].name = "is".to_owned(),
            "a fuzzy set of input variable `target_distance` is named `is`",
        ),
        (
            |d| d.singletons[0].name = "2fast".to_owned(),
            "a singleton is named `2fast`",
        ),
        (
            |d| d.output_dimensions[0] = String::new(),
            "an output dimension is named ``",
        ),
        (|d| d.output_dimensions.clear(), "no output dimensions"),
        (
            |d| d.output_dimensions = (0..5).map(|i| format!("o{i}")).collect(),
            "5 output dimensions",
        ),
        (|d| d.singletons.clear(), "no output singletons"),
        (
            |d| d.singletons[2].point = vec![0.8],
            "singleton `right_forward` has 1 coordinates, the output space has 2",
        ),
        (
            |d| d.singletons[3].point[1] = f64::INFINITY,
            "singleton `left_turn` has a coordinate that is not finite",
        ),
        (
            |d| d.singletons[4].name = "stop".to_owned(),
            "`stop` is used twice among the singletons",
        ),
        (
            |d| d.consequents.pop().map_or((), drop),
            "8 consequents were given, the rule base has 9 rules",
        ),
        (
            |d| d.consequents[7] = 6,
            "rule 7 has the consequent 6, but there are only 6 singletons",
        ),
    ];
    for (mutate, expected) in cases {
        let mut definition = position_reaching(TNorm::Minimum, vec![0; 9]);
        mutate(&mut definition);
        match Controller::new(definition) {
            Ok(_) => panic!("accepted a definition that should fail with `{expected}`"),
            Err(error) => {
                let message = error.to_string();
                assert!(
                    message.contains(expected),
                    "`{message}` does not contain `{expected}`"
                );
            }
        }
    }
}
