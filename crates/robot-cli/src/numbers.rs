//! The comma-separated numbers of the command line: points, poses and controller inputs.

use nalgebra::Point2;
use sim::Pose;

/// Parses `count` finite comma-separated numbers.
pub(crate) fn parse_numbers(text: &str, count: usize) -> Result<Vec<f64>, String> {
    let numbers = text
        .split(',')
        .map(|part| {
            part.trim()
                .parse::<f64>()
                .map_err(|error| format!("`{part}`: {error}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if numbers.len() != count || numbers.iter().any(|x| !x.is_finite()) {
        return Err(format!(
            "expected {count} finite comma-separated numbers, got `{text}`"
        ));
    }
    Ok(numbers)
}

/// Parses `X,Y` (mm).
pub(crate) fn parse_point(text: &str) -> Result<Point2<f64>, String> {
    let n = parse_numbers(text, 2)?;
    Ok(Point2::new(n[0], n[1]))
}

/// Parses `X,Y,HEADING` (mm, mm, degrees); the heading must lie within a turn either way.
pub(crate) fn parse_pose(text: &str) -> Result<Pose, String> {
    let n = parse_numbers(text, 3)?;
    if n[2].abs() > 360.0 {
        return Err(format!(
            "the heading `{}` must be in degrees within [-360, 360]",
            n[2]
        ));
    }
    Ok(Pose {
        position: Point2::new(n[0], n[1]),
        heading: n[2].to_radians(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pose_names_what_is_wrong() {
        let pose = parse_pose("100,-200,90").unwrap();
        assert_eq!(pose.position, Point2::new(100.0, -200.0));
        assert!((pose.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(parse_pose("0,0,1e308").unwrap_err().contains("heading"));
        assert!(parse_pose("0,0,-361").unwrap_err().contains("heading"));
        assert!(parse_pose("0,inf,0").unwrap_err().contains("finite"));
        assert!(parse_pose("0,0").unwrap_err().contains("3 finite"));
    }
}
