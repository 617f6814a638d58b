//! RoboCerebra's pseudo-predicates `pick` and `pour`, which watch an object over time
//! (robocerebra-protocol.md §3.2). They keep per-object logs, so they are monitors.

use std::collections::BTreeMap;

/// `pick_log_length`, `pick_quat_threshold`.
pub const PICK_LOG: usize = 40;
/// Pick: the object's quaternion may change at most this much (raw 2-norm) over the log.
pub const PICK_QUAT_THRESHOLD: f64 = 0.1;
/// Pour: the two bodies must come closer than this at some time in the log.
pub const POUR_DISTANCE: f64 = 0.3;
/// Pour quaternion change threshold: 0.2 in the coffee-table class, 0.1 in kitchen and study.
pub const POUR_QUAT_THRESHOLD_COFFEE: f64 = 0.2;
/// Pour quaternion change threshold for kitchen and study.
pub const POUR_QUAT_THRESHOLD: f64 = 0.1;

fn qdist(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// State of the pick monitor for one object.
#[derive(Debug, Clone, Default)]
struct PickState {
    log: Vec<[f64; 4]>,
    first_regions: Option<Vec<String>>,
}

/// State of the pour monitor for one object pair.
#[derive(Debug, Clone, Default)]
struct PourState {
    log: Vec<([f64; 3], [f64; 4], [f64; 3])>,
}

/// The monitors of one episode; `reset` clears them.
#[derive(Debug, Clone, Default)]
pub struct Monitors {
    picks: BTreeMap<String, PickState>,
    pours: BTreeMap<(String, String), PourState>,
    /// Skip the quaternion test of the next pick (set after a teleport).
    pub skip_pick_quat_once: bool,
}

impl Monitors {
    /// Clears every log.
    pub fn reset(&mut self) {
        *self = Monitors::default();
    }

    /// One evaluation of `(pick obj)`: `quat` is the object's body quaternion, `regions` the
    /// tracked regions containing it now (empty for none). True once the object has left every
    /// tracked region it started in and its orientation stayed within the threshold.
    pub fn pick(&mut self, obj: &str, quat: [f64; 4], regions: &[String]) -> bool {
        let st = self.picks.entry(obj.to_string()).or_default();
        st.log.push(quat);
        if st.log.len() > PICK_LOG {
            st.log.remove(0);
        }
        let curr: Vec<String> = if regions.is_empty() {
            vec!["None".into()]
        } else {
            regions.to_vec()
        };
        let Some(prev) = st.first_regions.clone() else {
            st.first_regions = Some(curr);
            return false;
        };
        let lifted = prev != ["None".to_string()] && curr == ["None".to_string()];
        if !lifted {
            return false;
        }
        if self.skip_pick_quat_once {
            self.skip_pick_quat_once = false;
            return true;
        }
        match (st.log.first(), st.log.last()) {
            (Some(a), Some(b)) => qdist(b, a) <= PICK_QUAT_THRESHOLD,
            _ => false,
        }
    }

    /// One evaluation of `(pour a b)` with body positions and `a`'s quaternion. True once the
    /// 40-entry log is full, the bodies came within 0.3 m, and `a` turned more than `threshold`.
    pub fn pour(
        &mut self,
        a: &str,
        b: &str,
        pa: [f64; 3],
        qa: [f64; 4],
        pb: [f64; 3],
        threshold: f64,
    ) -> bool {
        let st = self
            .pours
            .entry((a.to_string(), b.to_string()))
            .or_default();
        st.log.push((pa, qa, pb));
        if st.log.len() > PICK_LOG {
            st.log.remove(0);
        }
        if st.log.len() < PICK_LOG {
            return false;
        }
        let min_d = st
            .log
            .iter()
            .map(|(p1, _, p2)| {
                ((p1[0] - p2[0]).powi(2) + (p1[1] - p2[1]).powi(2) + (p1[2] - p2[2]).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        let turned = qdist(&st.log[st.log.len() - 1].1, &st.log[0].1);
        min_d < POUR_DISTANCE && turned > threshold
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pick_needs_leaving_the_regions_without_tumbling() {
        let mut m = Monitors::default();
        let q = [1.0, 0.0, 0.0, 0.0];
        assert!(!m.pick("bowl", q, &["table".into()]));
        assert!(!m.pick("bowl", q, &["table".into()]));
        assert!(m.pick("bowl", q, &[]));
        let mut m = Monitors::default();
        assert!(!m.pick("bowl", q, &["table".into()]));
        assert!(!m.pick("bowl", [0.0, 1.0, 0.0, 0.0], &[]));
    }

    #[test]
    fn pour_needs_a_full_log_proximity_and_a_turn() {
        let mut m = Monitors::default();
        let mut last = false;
        for k in 0..40 {
            let a = k as f64 / 39.0;
            last = m.pour(
                "mug",
                "bowl",
                [0.0; 3],
                [(1.0 - a * a).sqrt(), a, 0.0, 0.0],
                [0.1, 0.0, 0.0],
                0.1,
            );
            if k < 39 {
                assert!(!last);
            }
        }
        assert!(last);
    }
}
