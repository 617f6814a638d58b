//! The box model of the hand: the hand's and the open fingers' boxes in the grip-site frame,
//! checked against obstacles' axis-aligned boxes (how low the hand may go over them, how deep
//! an approach would run into them).

use cerebra_sim::Sim;

use crate::geometry::{Aabb, world_bounds};
use crate::math::{Mat3, add, column, scale};

/// The hand's collision box in the grip-site frame (fingers open): `(min, max)`.
pub(super) const HAND_BOX: ([f64; 3], [f64; 3]) =
    ([-0.106, -0.032, -0.125], [0.106, 0.032, -0.026]);

/// The open fingers' box in the grip-site frame.
pub(super) const FINGER_BOX: ([f64; 3], [f64; 3]) = ([-0.07, -0.011, -0.05], [0.07, 0.011, 0.0125]);

/// The lowest point of the hand box at grip-site pose `(pos, rot)`.
pub(super) fn hand_lowest(pos: [f64; 3], rot: &Mat3) -> f64 {
    let (lo, hi) = HAND_BOX;
    let mut z = f64::INFINITY;
    for sx in [lo[0], hi[0]] {
        for sy in [lo[1], hi[1]] {
            for sz in [lo[2], hi[2]] {
                z = z.min(add(pos, crate::math::mat_vec(rot, [sx, sy, sz]))[2]);
            }
        }
    }
    z
}

/// The lowest grip-site height at `(pos xy, rot)` that keeps the hand box 1 cm above every
/// obstacle under its footprint.
pub(super) fn hand_floor(sim: &Sim, obstacles: &[usize], pos: [f64; 3], rot: &Mat3) -> f64 {
    floor_over(obstacles.iter().map(|&g| world_bounds(sim, &[g])), pos, rot)
}

/// [`hand_floor`] over the obstacles' boxes: `NEG_INFINITY` when none is under the footprint.
fn floor_over(boxes: impl Iterator<Item = Aabb>, pos: [f64; 3], rot: &Mat3) -> f64 {
    let (lo, hi) = HAND_BOX;
    let mut foot = Aabb::EMPTY;
    for sx in [lo[0], hi[0]] {
        for sy in [lo[1], hi[1]] {
            foot.grow(add(pos, crate::math::mat_vec(rot, [sx, sy, hi[2]])));
        }
    }
    // The hand's lowest point sits -hi[2] above the grip site when pointing down.
    boxes
        .filter(|b| {
            !b.is_empty()
                && b.min[0] < foot.max[0]
                && b.max[0] > foot.min[0]
                && b.min[1] < foot.max[1]
                && b.max[1] > foot.min[1]
        })
        .map(|b| b.max[2] + hi[2] + 0.01)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// How deep the hand and fingers, descending the last 10 cm to `(pos, rot)`, would overlap
/// the obstacles' bounding boxes (sum of overlap depths; 0 when clear).
pub(super) fn hand_overlap(sim: &Sim, obstacles: &[usize], pos: [f64; 3], rot: &Mat3) -> f64 {
    let boxes = obstacles
        .iter()
        .map(|&g| world_bounds(sim, &[g]))
        .collect::<Vec<_>>();
    overlap_over(&boxes, pos, rot)
}

/// [`hand_overlap`] over the obstacles' boxes.
fn overlap_over(boxes: &[Aabb], pos: [f64; 3], rot: &Mat3) -> f64 {
    let mut total = 0.0;
    // Back along the approach (the grip site's z axis points into the grasp).
    let back = scale(column(rot, 2), -1.0);
    for lift in [0.0, 0.05, 0.10] {
        let p = add(pos, scale(back, lift));
        for part in [HAND_BOX, FINGER_BOX] {
            total += box_overlap(boxes, p, rot, part);
        }
    }
    total
}

/// How deep the box `part` (in the grip-site frame) at grip-site pose `(pos, rot)`, taken as
/// the world box round its corners, overlaps `boxes`: for each box the smallest of the three
/// overlap lengths (0 when apart), summed.
pub(super) fn box_overlap(
    boxes: &[Aabb],
    pos: [f64; 3],
    rot: &Mat3,
    part: ([f64; 3], [f64; 3]),
) -> f64 {
    let mut hb = Aabb::EMPTY;
    let (lo, hi) = part;
    for sx in [lo[0], hi[0]] {
        for sy in [lo[1], hi[1]] {
            for sz in [lo[2], hi[2]] {
                hb.grow(add(pos, crate::math::mat_vec(rot, [sx, sy, sz])));
            }
        }
    }
    boxes
        .iter()
        .map(|b| {
            let d: Vec<f64> = (0..3)
                .map(|i| (hb.max[i].min(b.max[i]) - hb.min[i].max(b.min[i])).max(0.0))
                .collect();
            d.iter().copied().fold(f64::INFINITY, f64::min)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::super::pose::{down, front_grasp};
    use super::*;

    fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
        Aabb { min, max }
    }

    const AT: [f64; 3] = [0.1, -0.2, 1.0];

    #[test]
    fn a_box_far_from_the_hand_does_not_overlap() {
        let r = down(0.3);
        let far = aabb([1.0, 1.0, 1.0], [1.2, 1.2, 1.2]);
        assert_eq!(box_overlap(&[far], AT, &r, HAND_BOX), 0.0);
        assert_eq!(box_overlap(&[far], AT, &r, FINGER_BOX), 0.0);
        assert_eq!(overlap_over(&[far], AT, &r), 0.0);
        assert_eq!(box_overlap(&[], AT, &r, HAND_BOX), 0.0);
    }

    #[test]
    fn a_box_through_the_hand_overlaps_more_as_it_moves_in() {
        // Pointing down with the fingers along x, the hand box spans x ± 0.106, y ± 0.032 and
        // z from 2.6 to 12.5 cm above the grip site.
        let r = down(0.0);
        let wall = |x0: f64| aabb([x0, -0.5, 0.0], [x0 + 0.5, 0.5, 2.0]);
        // Just clear of the hand's +x end.
        assert_eq!(box_overlap(&[wall(AT[0] + 0.107)], AT, &r, HAND_BOX), 0.0);
        let mut last = 0.0;
        for depth in [0.01, 0.03, 0.06] {
            let d = box_overlap(&[wall(AT[0] + 0.106 - depth)], AT, &r, HAND_BOX);
            assert!((d - depth).abs() < 1e-9, "{depth}: {d}");
            assert!(d > last);
            last = d;
        }
        // Once the wall holds the whole hand, the overlap is the hand's width, its smallest side.
        let d = box_overlap(&[wall(AT[0] - 0.2)], AT, &r, HAND_BOX);
        assert!((d - 0.064).abs() < 1e-9, "{d}");
        // Two boxes add up.
        let two = box_overlap(&[wall(AT[0] + 0.1), wall(AT[0] + 0.1)], AT, &r, HAND_BOX);
        assert!((two - 0.012).abs() < 1e-9, "{two}");
    }

    #[test]
    fn the_overlap_follows_the_hand_box_s_rotation() {
        // A post 5 cm off the grip site along y: clear of the hand (± 3.2 cm) when its long side
        // runs along x, inside it when turned a quarter.
        let post = aabb(
            [AT[0] - 0.01, AT[1] + 0.04, 0.0],
            [AT[0] + 0.01, AT[1] + 0.06, 2.0],
        );
        assert_eq!(box_overlap(&[post], AT, &down(0.0), HAND_BOX), 0.0);
        let turned = box_overlap(&[post], AT, &down(std::f64::consts::FRAC_PI_2), HAND_BOX);
        assert!((turned - 0.02).abs() < 1e-9, "{turned}");
    }

    #[test]
    fn the_approach_counts_what_the_hand_passes_on_the_way_down() {
        // A shelf 20 cm above the grip site: clear of the hand there, in the way 10 cm higher.
        let r = down(0.0);
        let shelf = aabb([-1.0, -1.0, AT[2] + 0.20], [1.0, 1.0, AT[2] + 0.21]);
        assert_eq!(box_overlap(&[shelf], AT, &r, HAND_BOX), 0.0);
        let d = overlap_over(&[shelf], AT, &r);
        // At 10 cm up the hand's top is at 22.5 cm: the shelf's whole 1 cm is inside it.
        assert!((d - 0.01).abs() < 1e-9, "{d}");
    }

    #[test]
    fn the_lowest_point_of_the_hand() {
        // Pointing down, the hand's lowest corner is 2.6 cm above the grip site, whatever the yaw.
        for yaw in [0.0, 0.7, -2.0] {
            let z = hand_lowest(AT, &down(yaw));
            assert!((z - (AT[2] - HAND_BOX.1[2])).abs() < 1e-12, "{z}");
        }
        // Approaching horizontally, the fingers closing vertically: the hand's long side hangs
        // 10.6 cm below the grip site.
        let z = hand_lowest(AT, &front_grasp([1.0, 0.0, 0.0], 0.0));
        assert!((z - (AT[2] - 0.106)).abs() < 1e-12, "{z}");
    }

    #[test]
    fn the_floor_keeps_the_hand_a_centimetre_over_what_is_under_it() {
        let r = down(0.0);
        let table = aabb([-1.0, -1.0, 0.8], [1.0, 1.0, 0.9]);
        let z = floor_over([table].into_iter(), AT, &r);
        assert!((z - (0.9 + HAND_BOX.1[2] + 0.01)).abs() < 1e-12, "{z}");
        // The higher of two.
        let block = aabb(
            [AT[0] + 0.05, AT[1] - 0.01, 0.9],
            [AT[0] + 0.08, AT[1] + 0.01, 0.95],
        );
        let z = floor_over([table, block].into_iter(), AT, &r);
        assert!((z - (0.95 + HAND_BOX.1[2] + 0.01)).abs() < 1e-12, "{z}");
        // The block is off the footprint of the hand turned a quarter; empty boxes never count.
        let z = floor_over(
            [block, Aabb::EMPTY].into_iter(),
            AT,
            &down(std::f64::consts::FRAC_PI_2),
        );
        assert_eq!(z, f64::NEG_INFINITY);
    }
}
