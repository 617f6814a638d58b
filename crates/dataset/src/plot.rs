//! The Fig. 3 panels as SVG and PNG bar charts (plotters).
//!
//! Text is drawn with DejaVu Sans, which setup fetches into `$CEREBRA_HOME/fonts/DejaVuSans.ttf`
//! (`setup/lock.json`); both backends need it for laying labels out. Without it, [`plot_all`]
//! returns an error naming the missing file and the tables are still written.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::DatasetError;
use crate::stats::Stats;

/// The font file under the cache root.
pub const FONT: &str = "fonts/DejaVuSans.ttf";

const W: u32 = 900;
const H: u32 = 540;
const BAR: RGBColor = RGBColor(58, 110, 165);

static FONT_OK: OnceLock<Result<(), String>> = OnceLock::new();

fn load_font(home: &Path) -> Result<(), DatasetError> {
    let path = home.join(FONT);
    let r = FONT_OK.get_or_init(|| {
        let bytes = std::fs::read(&path).map_err(|e| format!("cannot read: {e}"))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "not a usable TrueType font".to_string())
    });
    r.clone().map_err(|m| {
        DatasetError::new(
            &path,
            format!("{m} (the plots' font; setup/fetch.py installs it)"),
        )
    })
}

/// One bar chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// File stem (`steps_per_task`).
    pub stem: String,
    /// Title.
    pub title: String,
    /// Category axis label.
    pub x_desc: String,
    /// Value axis label.
    pub y_desc: String,
    /// Bar labels.
    pub labels: Vec<String>,
    /// Bar values.
    pub values: Vec<f64>,
    /// Bars run left to right from a vertical category axis (for long labels).
    pub horizontal: bool,
}

/// The charts of a [`Stats`]: minimum steps per task, action-category frequencies, categories per
/// task, and trajectory lengths (binned) when a demonstration set was given.
pub fn charts(s: &Stats) -> Vec<Chart> {
    let hist = |h: &std::collections::BTreeMap<usize, usize>| -> (Vec<String>, Vec<f64>) {
        let (lo, hi) = (
            h.keys().next().copied().unwrap_or(0),
            h.keys().last().copied().unwrap_or(0),
        );
        (lo..=hi)
            .map(|k| (k.to_string(), h.get(&k).copied().unwrap_or(0) as f64))
            .unzip()
    };
    let (sl, sv) = hist(&s.steps_histogram);
    let (cl, cv) = hist(&s.categories_histogram);
    let mut out = vec![
        Chart {
            stem: "steps_per_task".into(),
            title: format!(
                "Minimum steps per task ({} tasks, mean {:.2})",
                s.tasks, s.mean_steps
            ),
            x_desc: "steps in the ground-truth plan".into(),
            y_desc: "tasks".into(),
            labels: sl,
            values: sv,
            horizontal: false,
        },
        Chart {
            stem: "action_types".into(),
            title: "Action-category frequencies (steps)".into(),
            x_desc: "steps".into(),
            y_desc: "action category".into(),
            labels: cerebra_world::ActionType::ALL
                .iter()
                .map(|a| a.name().to_string())
                .collect(),
            values: cerebra_world::ActionType::ALL
                .iter()
                .map(|a| s.action_types.get(a.name()).copied().unwrap_or(0) as f64)
                .collect(),
            horizontal: true,
        },
        Chart {
            stem: "categories_per_task".into(),
            title: format!("Action categories per task (mean {:.2})", s.mean_categories),
            x_desc: "distinct action categories".into(),
            y_desc: "tasks".into(),
            labels: cl,
            values: cv,
            horizontal: false,
        },
    ];
    if let Some(t) = s.trajectories.as_ref().filter(|t| !t.frames.is_empty()) {
        let bin = 250usize;
        let lo = t.min_frames / bin;
        let hi = t.max_frames / bin;
        let (labels, values) = (lo..=hi)
            .map(|b| {
                (
                    format!("{}–{}", b * bin, (b + 1) * bin - 1),
                    t.frames.iter().filter(|f| **f / bin == b).count() as f64,
                )
            })
            .unzip();
        out.push(Chart {
            stem: "trajectory_lengths".into(),
            title: format!(
                "Trajectory lengths ({} demonstrations, mean {:.0} steps)",
                t.successful, t.mean_frames
            ),
            x_desc: "control steps (20 Hz)".into(),
            y_desc: "demonstrations".into(),
            labels,
            values,
            horizontal: false,
        });
    }
    out
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &Chart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let n = c.labels.len().max(1);
    // Integer ranges are inclusive in plotters: 0..=n-1 gives exactly n segments.
    let last = n.max(2) - 1;
    let vmax = c.values.iter().copied().fold(0.0, f64::max).max(1.0) * 1.15;
    let font = |size: u32| ("sans-serif", size).into_font();
    let mut b = ChartBuilder::on(root);
    b.caption(&c.title, font(24))
        .margin(18)
        .x_label_area_size(if c.horizontal { 50 } else { 60 })
        .y_label_area_size(if c.horizontal { 110 } else { 70 });
    let label = |v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) => c.labels.get(*i).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    let count = |v: &f64| format!("{v:.0}");
    if c.horizontal {
        let mut chart = b.build_cartesian_2d(0f64..vmax, (0..last).into_segmented())?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(n)
            .y_label_formatter(&label)
            .x_label_formatter(&count)
            .x_desc(&c.x_desc)
            .y_desc(&c.y_desc)
            .max_light_lines(1)
            .label_style(font(16))
            .axis_desc_style(font(18))
            .draw()?;
        chart.draw_series(c.values.iter().enumerate().map(|(i, v)| {
            let mut r = Rectangle::new(
                [
                    (0.0, SegmentValue::Exact(i)),
                    (*v, SegmentValue::Exact(i + 1)),
                ],
                BAR.filled(),
            );
            r.set_margin(4, 4, 0, 0);
            r
        }))?;
        chart.draw_series(c.values.iter().enumerate().map(|(i, v)| {
            Text::new(
                format!("{v:.0}"),
                (*v + vmax * 0.01, SegmentValue::CenterOf(i)),
                TextStyle::from(font(15)).pos(Pos::new(HPos::Left, VPos::Center)),
            )
        }))?;
    } else {
        let mut chart = b.build_cartesian_2d((0..last).into_segmented(), 0f64..vmax)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&label)
            .y_label_formatter(&count)
            .x_desc(&c.x_desc)
            .y_desc(&c.y_desc)
            .max_light_lines(1)
            .label_style(font(16))
            .axis_desc_style(font(18))
            .draw()?;
        chart.draw_series(c.values.iter().enumerate().map(|(i, v)| {
            let mut r = Rectangle::new(
                [
                    (SegmentValue::Exact(i), 0.0),
                    (SegmentValue::Exact(i + 1), *v),
                ],
                BAR.filled(),
            );
            r.set_margin(0, 0, 6, 6);
            r
        }))?;
        chart.draw_series(c.values.iter().enumerate().filter(|(_, v)| **v > 0.0).map(
            |(i, v)| {
                Text::new(
                    format!("{v:.0}"),
                    (SegmentValue::CenterOf(i), *v + vmax * 0.01),
                    TextStyle::from(font(15)).pos(Pos::new(HPos::Center, VPos::Bottom)),
                )
            },
        ))?;
    }
    root.present()
}

/// Writes every chart of `s` as `<stem>.svg` and `<stem>.png` into `out`; returns the files.
///
/// # Errors
/// [`DatasetError`] naming the missing font or the file that could not be written.
pub fn plot_all(s: &Stats, home: &Path, out: &Path) -> Result<Vec<PathBuf>, DatasetError> {
    load_font(home)?;
    std::fs::create_dir_all(out)
        .map_err(|e| DatasetError::new(out, format!("cannot create: {e}")))?;
    let mut files = Vec::new();
    for c in charts(s) {
        let svg = out.join(format!("{}.svg", c.stem));
        {
            let root = SVGBackend::new(&svg, (W, H)).into_drawing_area();
            draw(&root, &c).map_err(|e| DatasetError::new(&svg, e.to_string()))?;
        }
        files.push(svg);
        let png = out.join(format!("{}.png", c.stem));
        let mut buf = vec![0u8; (W * H * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
            draw(&root, &c).map_err(|e| DatasetError::new(&png, e.to_string()))?;
        }
        let bytes = cerebra_bench::rollout::png(W as usize, H as usize, &buf)
            .map_err(|e| DatasetError::new(&png, e))?;
        crate::write_atomic(&png, &bytes)?;
        files.push(png);
    }
    Ok(files)
}
