//! Feature statistics as LeRobot keeps them: `min`, `max`, `mean`, `std` per dimension and the
//! `count` of samples, for the whole dataset (`meta/stats.json`) and for every episode (the
//! `stats/<feature>/<stat>` columns of the episodes table).
//!
//! Image features are summarised per colour channel over frames sampled from the episode's video
//! (at most [`IMAGE_SAMPLES`] evenly spaced frames), with values in `[0, 1]` and the shape
//! `[3, 1, 1]` LeRobot gives image statistics. The dataset-wide statistics of an image feature
//! are the episodes' combined (count-weighted means, pooled variances).

use std::path::Path;
use std::sync::Arc;

use arrow_array::ArrayRef;
use arrow_array::builder::{Float64Builder, Int64Builder, ListBuilder};
use arrow_schema::Field;
use serde_json::{Value, json};

use crate::DatasetError;

/// Frames sampled from an episode's video for its image statistics.
pub const IMAGE_SAMPLES: usize = 100;

/// The statistics of one feature.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    /// Per dimension.
    pub min: Vec<f64>,
    /// Per dimension.
    pub max: Vec<f64>,
    /// Per dimension.
    pub mean: Vec<f64>,
    /// Per dimension (population standard deviation).
    pub std: Vec<f64>,
    /// Samples.
    pub count: usize,
    /// An image feature (written with the shape `[3, 1, 1]`).
    pub image: bool,
}

impl Stats {
    /// The statistics of `rows` (one row per sample, all of one width).
    pub fn of_rows(rows: &[Vec<f64>]) -> Stats {
        let w = rows.first().map_or(0, Vec::len);
        let n = rows.len().max(1) as f64;
        let mut min = vec![f64::INFINITY; w];
        let mut max = vec![f64::NEG_INFINITY; w];
        let mut mean = vec![0.0; w];
        for r in rows {
            for (j, x) in r.iter().enumerate() {
                min[j] = min[j].min(*x);
                max[j] = max[j].max(*x);
                mean[j] += x / n;
            }
        }
        let mut var = vec![0.0; w];
        for r in rows {
            for (j, x) in r.iter().enumerate() {
                var[j] += (x - mean[j]).powi(2) / n;
            }
        }
        Stats {
            min,
            max,
            mean,
            std: var.iter().map(|v| v.sqrt()).collect(),
            count: rows.len(),
            image: false,
        }
    }

    /// Several sets of statistics of one feature combined, as if computed over all their samples.
    pub fn combine(parts: &[Stats]) -> Option<Stats> {
        let first = parts.first()?;
        let w = first.mean.len();
        let n: usize = parts.iter().map(|p| p.count).sum();
        let nf = n.max(1) as f64;
        let mut out = Stats {
            min: vec![f64::INFINITY; w],
            max: vec![f64::NEG_INFINITY; w],
            mean: vec![0.0; w],
            std: vec![0.0; w],
            count: n,
            image: first.image,
        };
        for p in parts {
            let wt = p.count as f64 / nf;
            for j in 0..w {
                out.min[j] = out.min[j].min(p.min[j]);
                out.max[j] = out.max[j].max(p.max[j]);
                out.mean[j] += wt * p.mean[j];
            }
        }
        let mut var = vec![0.0; w];
        for p in parts {
            let wt = p.count as f64 / nf;
            for (j, v) in var.iter_mut().enumerate() {
                *v += wt * (p.std[j].powi(2) + (p.mean[j] - out.mean[j]).powi(2));
            }
        }
        out.std = var.iter().map(|v| v.sqrt()).collect();
        Some(out)
    }

    fn shaped(&self, v: &[f64]) -> Value {
        if self.image {
            json!(v.iter().map(|x| vec![vec![*x]]).collect::<Vec<_>>())
        } else {
            json!(v)
        }
    }

    /// The `stats.json` entry.
    pub fn json(&self) -> Value {
        json!({
            "min": self.shaped(&self.min),
            "max": self.shaped(&self.max),
            "mean": self.shaped(&self.mean),
            "std": self.shaped(&self.std),
            "count": [self.count],
        })
    }
}

/// Per-channel statistics of `frames` RGB24 frames (all their pixels), values scaled to `[0, 1]`.
pub fn image_stats(rgb: &[u8], frames: usize) -> Stats {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    let mut sum = [0.0f64; 3];
    let mut sq = [0.0f64; 3];
    let mut n = 0usize;
    for px in rgb.chunks_exact(3) {
        for c in 0..3 {
            let v = f64::from(px[c]) / 255.0;
            min[c] = min[c].min(v);
            max[c] = max[c].max(v);
            sum[c] += v;
            sq[c] += v * v;
        }
        n += 1;
    }
    let nf = n.max(1) as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / nf).collect();
    let std = (0..3)
        .map(|c| (sq[c] / nf - mean[c] * mean[c]).max(0.0).sqrt())
        .collect();
    Stats {
        min: min.to_vec(),
        max: max.to_vec(),
        mean,
        std,
        count: frames,
        image: true,
    }
}

/// The image statistics of a video of `side`² frames: at most [`IMAGE_SAMPLES`] evenly spaced
/// frames decoded with ffmpeg.
///
/// # Errors
/// [`DatasetError`] naming the video when ffmpeg cannot decode it.
pub fn video_stats(path: &Path, side: usize, frames: usize) -> Result<Stats, DatasetError> {
    let every = frames.div_ceil(IMAGE_SAMPLES).max(1);
    let o = std::process::Command::new(cerebra_bench::video::ffmpeg())
        .args(["-loglevel", "error", "-i"])
        .arg(path)
        .args([
            "-vf",
            &format!("select=not(mod(n\\,{every}))"),
            "-vsync",
            "vfr",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-",
        ])
        .output()
        .map_err(|e| DatasetError::new(path, format!("could not start ffmpeg ({e})")))?;
    let size = side * side * 3;
    if !o.status.success() || size == 0 || o.stdout.len() < size {
        return Err(DatasetError::new(
            path,
            format!(
                "ffmpeg could not decode frames: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            ),
        ));
    }
    let n = o.stdout.len() / size;
    Ok(image_stats(&o.stdout[..n * size], n))
}

/// The `stats/<feature>/<stat>` columns of the episodes table, one row per episode.
pub fn episode_columns(feature: &str, per_episode: &[Stats]) -> Vec<(Field, ArrayRef)> {
    let mut out = Vec::new();
    let image = per_episode.first().is_some_and(|s| s.image);
    for (name, pick) in [
        ("min", (|s: &Stats| &s.min) as fn(&Stats) -> &Vec<f64>),
        ("max", |s| &s.max),
        ("mean", |s| &s.mean),
        ("std", |s| &s.std),
    ] {
        let col: ArrayRef = if image {
            let mut b = ListBuilder::new(ListBuilder::new(ListBuilder::new(Float64Builder::new())));
            for s in per_episode {
                for v in pick(s) {
                    b.values().values().values().append_value(*v);
                    b.values().values().append(true);
                    b.values().append(true);
                }
                b.append(true);
            }
            Arc::new(b.finish())
        } else {
            let mut b = ListBuilder::new(Float64Builder::new());
            for s in per_episode {
                b.values().append_slice(pick(s));
                b.append(true);
            }
            Arc::new(b.finish())
        };
        out.push((
            Field::new(
                format!("stats/{feature}/{name}"),
                col.data_type().clone(),
                true,
            ),
            col,
        ));
    }
    let mut b = ListBuilder::new(Int64Builder::new());
    for s in per_episode {
        b.values().append_value(s.count as i64);
        b.append(true);
    }
    let col: ArrayRef = Arc::new(b.finish());
    out.push((
        Field::new(
            format!("stats/{feature}/count"),
            col.data_type().clone(),
            true,
        ),
        col,
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combined_statistics_equal_those_of_all_samples() {
        let a = vec![vec![1.0, 10.0], vec![2.0, 20.0], vec![3.0, 30.0]];
        let b = vec![vec![-4.0, 0.5], vec![8.0, 1.5]];
        let all: Vec<Vec<f64>> = a.iter().chain(&b).cloned().collect();
        let want = Stats::of_rows(&all);
        let got = Stats::combine(&[Stats::of_rows(&a), Stats::of_rows(&b)]).unwrap();
        assert_eq!(got.count, 5);
        assert_eq!(got.min, want.min);
        assert_eq!(got.max, want.max);
        for j in 0..2 {
            assert!((got.mean[j] - want.mean[j]).abs() < 1e-12);
            assert!((got.std[j] - want.std[j]).abs() < 1e-12);
        }
    }

    #[test]
    fn image_statistics_are_per_channel_in_the_unit_range() {
        // Two pixels: black and (255, 51, 0).
        let s = image_stats(&[0, 0, 0, 255, 51, 0], 1);
        assert_eq!(s.min, vec![0.0, 0.0, 0.0]);
        assert_eq!(s.max, vec![1.0, 0.2, 0.0]);
        assert!((s.mean[0] - 0.5).abs() < 1e-12 && (s.std[0] - 0.5).abs() < 1e-12);
        assert_eq!(s.json()["mean"], json!([[[0.5]], [[0.1]], [[0.0]]]));
        assert_eq!(s.json()["count"], json!([1]));
    }
}
