//! Where a legend's box goes inside a chart: a place that leaves given features in sight (for the pitch, its
//! landmarks and goals) and hides as little of the data as it can, as matplotlib's `loc="best"` does, rather than
//! a fixed corner, where the pitch has a landmark.

/// A rectangle of pixels, its edges included.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PixelRect {
    /// The leftmost column.
    pub(crate) left: i32,
    /// The top row.
    pub(crate) top: i32,
    /// The rightmost column.
    pub(crate) right: i32,
    /// The bottom row.
    pub(crate) bottom: i32,
}

impl PixelRect {
    /// The rectangle between the corners `a` and `b` (in either order), grown by `by` on every side.
    pub(crate) fn spanning(a: (i32, i32), b: (i32, i32), by: i32) -> PixelRect {
        PixelRect {
            left: a.0.min(b.0) - by,
            top: a.1.min(b.1) - by,
            right: a.0.max(b.0) + by,
            bottom: a.1.max(b.1) + by,
        }
    }

    /// The box of `size` (width, height) whose top left pixel is `(left, top)`.
    pub(crate) fn sized((left, top): (i32, i32), (width, height): (i32, i32)) -> PixelRect {
        PixelRect {
            left,
            top,
            right: left + width,
            bottom: top + height,
        }
    }

    /// Whether the two share a pixel.
    pub(crate) fn overlaps(&self, other: &PixelRect) -> bool {
        self.left <= other.right
            && other.left <= self.right
            && self.top <= other.bottom
            && other.top <= self.bottom
    }

    /// The rectangle moved by `(dx, dy)`.
    pub(crate) fn shifted(self, (dx, dy): (i32, i32)) -> PixelRect {
        PixelRect {
            left: self.left + dx,
            top: self.top + dy,
            right: self.right + dx,
            bottom: self.bottom + dy,
        }
    }
}

/// The gap plotters leaves between a legend placed in a corner and the plotting area's edges, kept by every place
/// tried.
const INSET: i32 = 5;

/// The step between the places tried (pixels): finer than the clearance kept around a feature, and coarse enough
/// that a figure tries only a few thousand places.
const STEP: i32 = 4;

/// Where a box of `size` (width, height) goes in a plotting area of `area` pixels, both in the area's pixels from
/// its top left: of the places [`INSET`] inside its edges, on a grid of [`STEP`] from its lower right corner,
/// those that overlap none of `keep_visible`, the one that covers the least weight of `data` (pixels with a
/// weight each), and among equals the nearest the lower right corner, where the legends stood before. `None` when
/// every place hides something to keep visible, or the box does not fit.
pub(crate) fn legend_place(
    area: (i32, i32),
    size: (i32, i32),
    keep_visible: &[PixelRect],
    data: &[((i32, i32), u64)],
) -> Option<PixelRect> {
    let (width, height) = area;
    let (last_left, last_top) = lower_right(area, size);
    if last_left < INSET || last_top < INSET {
        return None;
    }
    let weights = Weights::new(width, height, data);
    let mut best: Option<(u64, i32, PixelRect)> = None;
    for top in (INSET..=last_top).rev().step_by(STEP as usize) {
        for left in (INSET..=last_left).rev().step_by(STEP as usize) {
            let place = PixelRect::sized((left, top), size);
            if keep_visible.iter().any(|kept| kept.overlaps(&place)) {
                continue;
            }
            let key = (
                weights.within(&place),
                (last_left - left) + (last_top - top),
            );
            if best.is_none_or(|(covered, distance, _)| key < (covered, distance)) {
                best = Some((key.0, key.1, place));
            }
        }
    }
    best.map(|(_, _, place)| place)
}

/// The top left pixel of a box of `size` in the lower right corner of `area`, as plotters puts a legend there.
pub(crate) fn lower_right(area: (i32, i32), size: (i32, i32)) -> (i32, i32) {
    (area.0 - size.0 - INSET, area.1 - size.1 - INSET)
}

/// The weight of the data within any rectangle at once: the sums of the weights above and left of every pixel
/// (a summed-area table), so trying a place costs four look-ups whatever the data.
struct Weights {
    width: i32,
    height: i32,
    /// `(width + 1) × (height + 1)` sums, row by row; row and column 0 are zero.
    sums: Vec<u64>,
}

impl Weights {
    fn new(width: i32, height: i32, data: &[((i32, i32), u64)]) -> Weights {
        let stride = width as usize + 1;
        let mut sums = vec![0; stride * (height as usize + 1)];
        for &((x, y), weight) in data {
            // Data outside the plotting area is drawn nowhere a legend could hide it.
            if (0..width).contains(&x) && (0..height).contains(&y) {
                sums[(y as usize + 1) * stride + x as usize + 1] += weight;
            }
        }
        for y in 1..=height as usize {
            for x in 1..=width as usize {
                let (up, left, diagonal) = (
                    sums[(y - 1) * stride + x],
                    sums[y * stride + x - 1],
                    sums[(y - 1) * stride + x - 1],
                );
                sums[y * stride + x] += up + left - diagonal;
            }
        }
        Weights {
            width,
            height,
            sums,
        }
    }

    /// The weight of the data inside `rect` (clipped to the area).
    fn within(&self, rect: &PixelRect) -> u64 {
        let clip = |v: i32, most: i32| v.clamp(0, most) as usize;
        let (left, top) = (clip(rect.left, self.width), clip(rect.top, self.height));
        let (right, bottom) = (
            clip(rect.right + 1, self.width),
            clip(rect.bottom + 1, self.height),
        );
        if left >= right || top >= bottom {
            return 0;
        }
        let stride = self.width as usize + 1;
        let at = |x: usize, y: usize| self.sums[y * stride + x];
        (at(right, bottom) + at(left, top)) - (at(left, bottom) + at(right, top))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AREA: (i32, i32) = (400, 300);
    const SIZE: (i32, i32) = (100, 60);

    #[test]
    fn with_nothing_in_the_way_the_legend_stands_in_the_lower_right_corner() {
        let place = legend_place(AREA, SIZE, &[], &[]).unwrap();
        assert_eq!(place, PixelRect::sized(lower_right(AREA, SIZE), SIZE));
        assert_eq!((place.right, place.bottom), (395, 295));
    }

    #[test]
    fn a_feature_to_keep_visible_is_never_covered_and_the_nearest_free_place_taken() {
        // A wide feature in the corner: moving up past it is a shorter way than moving left.
        let corner = PixelRect::spanning((340, 285), (390, 292), 2);
        let place = legend_place(AREA, SIZE, &[corner], &[]).unwrap();
        assert!(!place.overlaps(&corner), "{place:?}");
        // Just above the feature (a step of the grid at most further).
        assert_eq!(place.right, 395);
        assert!(
            place.bottom < corner.top && place.bottom >= corner.top - STEP,
            "{place:?}"
        );
    }

    #[test]
    fn the_data_covered_weighs_more_than_the_distance_from_the_corner() {
        // A line of data along the bottom edge: the legend goes above it rather than over it.
        let data: Vec<((i32, i32), u64)> = (0..400).map(|x| ((x, 270), 1)).collect();
        let place = legend_place(AREA, SIZE, &[], &data).unwrap();
        assert!(place.bottom < 270, "{place:?}");
        let weights = Weights::new(AREA.0, AREA.1, &data);
        assert_eq!(weights.within(&place), 0);
        assert_eq!(
            weights.within(&PixelRect::sized((0, 260), (400, 20))),
            400,
            "the table sums every pixel of a rectangle"
        );
        assert_eq!(
            weights.within(&PixelRect::sized((-50, 265), (100, 10))),
            51,
            "clipped to the area"
        );
    }

    #[test]
    fn no_place_when_everything_is_to_stay_visible_or_the_box_does_not_fit() {
        let everything = PixelRect::spanning((0, 0), AREA, 0);
        assert_eq!(legend_place(AREA, SIZE, &[everything], &[]), None);
        assert_eq!(legend_place(AREA, (500, 60), &[], &[]), None);
    }

    #[test]
    fn rectangles_overlap_when_they_share_a_pixel() {
        let a = PixelRect::sized((0, 0), (10, 10));
        assert!(a.overlaps(&PixelRect::sized((10, 10), (5, 5))));
        assert!(!a.overlaps(&PixelRect::sized((11, 0), (5, 5))));
        assert_eq!(a.shifted((3, 4)), PixelRect::sized((3, 4), (10, 10)));
    }
}
