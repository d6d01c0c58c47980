//! Tests of the membership functions: the default sets and the breakpoints.

use crate::Membership;

use super::{angle, distance};

#[test]
fn default_sets_sum_to_one_across_the_range() {
    for input in [distance("d"), angle("a")] {
        let steps = 3600;
        for step in 0..=steps {
            let x = input.min + (input.max - input.min) * f64::from(step) / f64::from(steps);
            let sum: f64 = input.sets.iter().map(|s| s.membership.degree(x)).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{} at {x}: {sum}", input.name);
        }
    }
}

#[test]
fn memberships_follow_the_breakpoints() {
    let check = |m: Membership, x: f64, expected: f64| {
        assert_eq!(m.degree(x), expected, "{m:?} at {x}");
    };
    let triangle = Membership::Triangle {
        a: 300.0,
        b: 1000.0,
        c: 2000.0,
    };
    check(triangle, 299.0, 0.0);
    check(triangle, 650.0, 0.5);
    check(triangle, 1000.0, 1.0);
    check(triangle, 1500.0, 0.5);
    check(triangle, 2000.0, 0.0);
    check(triangle, f64::NAN, 0.0);
    let shoulder = Membership::Trapezoid {
        a: -180.0,
        b: -180.0,
        c: -45.0,
        d: 0.0,
    };
    check(shoulder, -180.0, 1.0);
    check(shoulder, -45.0, 1.0);
    check(shoulder, -22.5, 0.5);
    check(shoulder, 0.0, 0.0);
    check(shoulder, 10.0, 0.0);
}
