//! Tests of the FLL export and of the rules in words.

use crate::{
    Controller, ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm,
};

use super::{LEFT_TURN, MOVE_FORWARD, STOP, ball_chasing};

#[test]
fn fll_of_a_small_controller() {
    let definition = ControllerDefinition {
        inputs: vec![InputVariable::new(
            "distance",
            0.0,
            1000.0,
            vec![
                FuzzySet::new(
                    "near",
                    Membership::Trapezoid {
                        a: 0.0,
                        b: 0.0,
                        c: 200.0,
                        d: 800.0,
                    },
                ),
                FuzzySet::new(
                    "far",
                    Membership::Triangle {
                        a: 200.0,
                        b: 1000.0,
                        c: 1000.0,
                    },
                ),
            ],
        )],
        output_dimensions: vec!["speed".to_owned(), "turn".to_owned()],
        singletons: vec![
            Singleton::new("stop", [0.0, 0.0]),
            Singleton::new("go", [1.5, -0.25]),
        ],
        t_norm: TNorm::Product,
        consequents: vec![0, 1],
    };
    let expected = "\
Engine: small_one
InputVariable: distance
  enabled: true
  range: 0 1000
  lock-range: true
  term: near Trapezoid 0 0 200 800
  term: far Triangle 200 1000 1000
OutputVariable: speed
  enabled: true
  range: 0 1.5
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage
  default: nan
  lock-previous: false
  term: stop Constant 0
  term: go Constant 1.5
OutputVariable: turn
  enabled: true
  range: -0.25 0
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage
  default: nan
  lock-previous: false
  term: stop Constant 0
  term: go Constant -0.25
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: none
  implication: none
  activation: General
  rule: if distance is near then speed is stop and turn is stop
  rule: if distance is far then speed is go and turn is go
";
    assert_eq!(
        Controller::new(definition).unwrap().to_fll("small one"),
        expected
    );
}

#[test]
fn rules_in_words_follow_the_grid() {
    let mut consequents = vec![STOP; 27];
    consequents[1] = LEFT_TURN;
    consequents[26] = MOVE_FORWARD;
    let controller = Controller::new(ball_chasing(TNorm::Minimum, consequents)).unwrap();
    let rules = controller.rules_in_words();
    assert_eq!(rules.len(), 27);
    assert_eq!(
        rules[0],
        "IF ball_distance IS near AND ball_angle IS left AND goal_angle IS left THEN stop"
    );
    assert_eq!(
        rules[1],
        "IF ball_distance IS near AND ball_angle IS left AND goal_angle IS centre THEN left_turn"
    );
    assert_eq!(
        rules[14],
        "IF ball_distance IS medium AND ball_angle IS centre AND goal_angle IS right THEN stop"
    );
    assert_eq!(
        rules[26],
        "IF ball_distance IS far AND ball_angle IS right AND goal_angle IS right THEN move_forward"
    );
    // The same grid as indices: medium (1), centre (1), right (2).
    assert_eq!(controller.antecedents(14), Some(vec![1, 1, 2]));
    assert_eq!(controller.antecedents(27), None);
}
