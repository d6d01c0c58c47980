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

/// Parses `X,Y,HEADING` (mm, mm, degrees).
pub(crate) fn parse_pose(text: &str) -> Result<Pose, String> {
    let n = parse_numbers(text, 3)?;
    Ok(Pose {
        position: Point2::new(n[0], n[1]),
        heading: n[2].to_radians(),
    })
}
