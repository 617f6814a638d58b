//! The demonstrations as a LeRobot dataset, format version v3.0 (parquet + mp4 + meta).
//!
//! ```text
//! <out>/meta/info.json                              codebase_version "v3.0", fps 20, features
//! <out>/meta/stats.json                             min/max/mean/std/count of every feature
//!                                                   (images: per channel, over sampled frames)
//! <out>/meta/tasks.parquet                          task_index, indexed by the task string (pandas)
//! <out>/meta/subtasks.parquet                       subtask_index, indexed by the step instruction
//! <out>/meta/episodes/chunk-000/file-000.parquet    one row per episode (lengths, ranges, videos,
//!                                                   `stats/<feature>/<stat>` of the episode)
//! <out>/meta/cerebra_episodes.json                  per episode: variant, attempt, steps, predicates
//! <out>/data/chunk-000/file-000.parquet             one row per frame
//! <out>/videos/observation.images.<key>/chunk-000/file-000.mp4   all episodes, concatenated
//! ```
//!
//! Frame columns: `observation.state` (8 × float32: eef position, eef axis-angle, the two gripper
//! finger joints, as openpi's LIBERO example feeds π0), `action` (7 × float32, the OSC_POSE delta
//! and gripper command), `observation.sim_state` (float64, `[time, qpos…, qvel…]`: the full
//! MuJoCo state, so an episode replays without the HDF5 files), `timestamp` (float32, frame / 20),
//! `frame_index`, `episode_index`, `index` (global), `task_index` and `subtask_index` (int64; the
//! step being executed, whose instruction is the System 1 training prompt). One episode is one
//! successful trajectory, in the order of [`crate::collect::finished`]. Videos are the ones
//! [`crate::render`] made (upright, 20 fps, H.264), joined with ffmpeg's concat demuxer without
//! re-encoding; without rendered videos for every episode the dataset is written without image
//! features and says so in the summary.
//!
//! `tasks.parquet` and `subtasks.parquet` carry the `pandas` schema metadata that makes pandas
//! restore the string column `__index_level_0__` as the index, which LeRobot reads
//! (`tasks.iloc[i].name`). Parquet files are Snappy-compressed.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{FixedSizeListBuilder, Float32Builder, Float64Builder};
use arrow_array::{
    Array, ArrayRef, FixedSizeListArray, Float32Array, Float64Array, Int64Array, RecordBatch,
    StringArray,
};
use arrow_schema::{DataType, Field, Schema};
use cerebra_bench::backend::{ANCHOR_SEED, compose};
use cerebra_env::{Env, EnvConfig};
use cerebra_policies::mapping::ObsMapping;
use cerebra_world::demo::Demo;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::DatasetError;
use crate::collect::{PredicateValue, StepRecord, demo_path, finished};
use crate::feature_stats::{self, Stats};
use crate::render::{CAMERAS, FPS, video_path};

/// The LeRobot format version written.
pub const CODEBASE_VERSION: &str = "v3.0";
/// The data file of chunk 0, file 0.
pub const DATA_FILE: &str = "data/chunk-000/file-000.parquet";
/// The episodes metadata file.
pub const EPISODES_FILE: &str = "meta/episodes/chunk-000/file-000.parquet";

/// Names of the 8 state values.
pub const STATE_NAMES: [&str; 8] = [
    "eef_x",
    "eef_y",
    "eef_z",
    "eef_ax",
    "eef_ay",
    "eef_az",
    "gripper_l",
    "gripper_r",
];
/// Names of the 7 action values.
pub const ACTION_NAMES: [&str; 7] = ["dx", "dy", "dz", "droll", "dpitch", "dyaw", "gripper"];

/// One episode's provenance (`meta/cerebra_episodes.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeInfo {
    /// Episode index.
    pub episode_index: usize,
    /// Variant.
    pub variant: String,
    /// Attempt.
    pub attempt: usize,
    /// Frames.
    pub length: usize,
    /// The steps (frame ranges relative to the episode).
    pub steps: Vec<StepRecord>,
    /// Final predicates recorded at collection.
    pub final_predicates: Vec<PredicateValue>,
}

/// What [`write()`] did.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LeRobotSummary {
    /// Episodes.
    pub episodes: usize,
    /// Frames.
    pub frames: usize,
    /// Tasks.
    pub tasks: usize,
    /// Subtasks (distinct step instructions).
    pub subtasks: usize,
    /// Image features written (empty when some episode had no rendered video).
    pub videos: Vec<String>,
    /// Why videos were left out, when they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub videos_missing: Option<String>,
}

fn err(path: &Path, e: impl std::fmt::Display) -> DatasetError {
    DatasetError::new(path, e.to_string())
}

fn f32_list(values: &[Vec<f32>], width: usize) -> FixedSizeListArray {
    let mut b = FixedSizeListBuilder::new(Float32Builder::new(), width as i32);
    for v in values {
        b.values().append_slice(v);
        b.append(true);
    }
    b.finish()
}

fn f64_list(values: &[Vec<f64>], width: usize) -> FixedSizeListArray {
    let mut b = FixedSizeListBuilder::new(Float64Builder::new(), width as i32);
    for v in values {
        b.values().append_slice(v);
        b.append(true);
    }
    b.finish()
}

fn write_parquet(path: &Path, batch: &RecordBatch) -> Result<(), DatasetError> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| err(d, e))?;
    }
    let tmp = path.with_extension("parquet.part");
    let f = File::create(&tmp).map_err(|e| err(&tmp, e))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .build();
    let mut w = ArrowWriter::try_new(f, batch.schema(), Some(props)).map_err(|e| err(path, e))?;
    w.write(batch).map_err(|e| err(path, e))?;
    w.close().map_err(|e| err(path, e))?;
    std::fs::rename(&tmp, path).map_err(|e| err(path, e))
}

/// A table indexed by strings, as pandas writes a DataFrame whose index is the string column
/// (`__index_level_0__` plus the `pandas` schema metadata).
fn indexed_table(path: &Path, column: &str, names: &[String]) -> Result<(), DatasetError> {
    let pandas = json!({
        "index_columns": ["__index_level_0__"],
        "column_indexes": [{"name": null, "field_name": null, "pandas_type": "unicode",
                             "numpy_type": "object", "metadata": {"encoding": "UTF-8"}}],
        "columns": [
            {"name": column, "field_name": column, "pandas_type": "int64", "numpy_type": "int64",
             "metadata": null},
            {"name": null, "field_name": "__index_level_0__", "pandas_type": "unicode",
             "numpy_type": "object", "metadata": null}
        ],
        "creator": {"library": "cerebra", "version": env!("CARGO_PKG_VERSION")},
        "pandas_version": "2.2.3"
    });
    let schema = Schema::new(vec![
        Field::new(column, DataType::Int64, false),
        Field::new("__index_level_0__", DataType::Utf8, false),
    ])
    .with_metadata(std::collections::HashMap::from([(
        "pandas".to_string(),
        pandas.to_string(),
    )]));
    let batch = RecordBatch::try_new(
        Arc::new(schema),
        vec![
            Arc::new(Int64Array::from_iter_values(0..names.len() as i64)),
            Arc::new(StringArray::from_iter_values(names)),
        ],
    )
    .map_err(|e| err(path, e))?;
    write_parquet(path, &batch)
}

struct Episode {
    info: EpisodeInfo,
    task: String,
    demo: Demo,
    states8: Vec<Vec<f32>>,
    json: PathBuf,
}

/// The 8-D openpi state of every frame, from the recorded MuJoCo states.
fn states8(
    task: &cerebra_world::Task,
    home: &Path,
    demo: &Demo,
    src: &Path,
) -> Result<Vec<Vec<f32>>, DatasetError> {
    let scene = compose(task, home).map_err(|e| err(src, e))?;
    let mut env = Env::new(
        scene,
        EnvConfig {
            cameras: Vec::new(),
            ..EnvConfig::default()
        },
    );
    let first = demo.states.row(0).ok_or_else(|| err(src, "no frames"))?;
    env.reset(ANCHOR_SEED, Some(first))
        .map_err(|e| err(src, e))?;
    let map = ObsMapping::openpi_libero();
    let mut out = Vec::with_capacity(demo.states.rows());
    for i in 0..demo.states.rows() {
        let obs = env
            .set_flat_state(demo.states.row(i).unwrap_or_default())
            .map_err(|e| err(src, format!("frame {i}: {e}")))?;
        let v = map
            .state_vector(&obs)
            .map_err(|e| err(src, format!("frame {i}: {e}")))?;
        out.push(v.iter().map(|x| *x as f32).collect());
    }
    Ok(out)
}

fn concat_videos(inputs: &[PathBuf], out: &Path) -> Result<(), DatasetError> {
    if let Some(d) = out.parent() {
        std::fs::create_dir_all(d).map_err(|e| err(d, e))?;
    }
    let list = out.with_extension("list.txt");
    let text: String = inputs
        .iter()
        .map(|p| {
            let abs = std::fs::canonicalize(p).unwrap_or_else(|_| p.clone());
            format!(
                "file '{}'\n",
                abs.display().to_string().replace('\'', "'\\''")
            )
        })
        .collect();
    std::fs::write(&list, text).map_err(|e| err(&list, e))?;
    let tmp = out.with_extension("part.mp4");
    let st = std::process::Command::new(cerebra_bench::video::ffmpeg())
        .args([
            "-y",
            "-loglevel",
            "error",
            "-f",
            "concat",
            "-safe",
            "0",
            "-i",
        ])
        .arg(&list)
        .args(["-c", "copy"])
        .arg(&tmp)
        .status()
        .map_err(|e| err(out, format!("could not start ffmpeg ({e})")))?;
    let _ = std::fs::remove_file(&list);
    if !st.success() {
        return Err(err(out, format!("ffmpeg concat exited with {st}")));
    }
    std::fs::rename(&tmp, out).map_err(|e| err(out, e))
}

/// Writes the first `per_variant` successful trajectories of every variant of `demos` as a
/// LeRobot v3.0 dataset in `out` (replacing one there); with `problem`, only those of that problem
/// class (its BDDL problem name, any case): a data file has one `observation.sim_state` width, so
/// one dataset holds one scene.
///
/// # Errors
/// [`DatasetError`] naming the file that could not be read or written.
pub fn write(
    demos: &Path,
    out: &Path,
    home: &Path,
    per_variant: usize,
    problem: Option<&str>,
) -> Result<LeRobotSummary, DatasetError> {
    let mut count: std::collections::BTreeMap<String, usize> = Default::default();
    let mut episodes: Vec<Episode> = Vec::new();
    for (json, t) in finished(demos)? {
        if !t.success || count.get(&t.variant).is_some_and(|n| *n >= per_variant) {
            continue;
        }
        let task = crate::cases::load_task(demos, &t.variant)?;
        if problem.is_some_and(|p| !task.scene.problem.eq_ignore_ascii_case(p)) {
            continue;
        }
        *count.entry(t.variant.clone()).or_default() += 1;
        let h5 = demo_path(&json);
        let demo = Demo::read(&h5).map_err(|e| err(&h5, e))?;
        // Refuse before the costly state conversion of every demonstration.
        if let Some(first) = episodes.first()
            && demo.states.width != first.demo.states.width
        {
            return Err(err(
                &json,
                "episodes differ in state width (different scenes cannot share one data file)",
            ));
        }
        let s8 = states8(&task, home, &demo, &h5)?;
        episodes.push(Episode {
            info: EpisodeInfo {
                episode_index: episodes.len(),
                variant: t.variant.clone(),
                attempt: t.attempt,
                length: demo.states.rows(),
                steps: t.steps.clone(),
                final_predicates: t.final_predicates.clone(),
            },
            task: task.spec.instruction.clone(),
            demo,
            states8: s8,
            json,
        });
    }
    if episodes.is_empty() {
        return Err(DatasetError::new(
            demos,
            match problem {
                Some(p) => format!("no successful trajectories of problem class {p} to write"),
                None => "no successful trajectories to write".into(),
            },
        ));
    }
    if out.exists() {
        std::fs::remove_dir_all(out).map_err(|e| err(out, format!("cannot replace: {e}")))?;
    }
    let mut tasks: Vec<String> = Vec::new();
    let mut subtasks: Vec<String> = Vec::new();
    for e in &episodes {
        if !tasks.contains(&e.task) {
            tasks.push(e.task.clone());
        }
        for s in &e.info.steps {
            if !subtasks.contains(&s.instruction) {
                subtasks.push(s.instruction.clone());
            }
        }
    }
    let width = episodes[0].demo.states.width;
    // Frames.
    let (mut st8, mut act, mut sim, mut ts, mut fi, mut ei, mut gi, mut ti, mut si) = (
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
    );
    for e in &episodes {
        let task_index = tasks.iter().position(|t| *t == e.task).unwrap_or(0) as i64;
        for f in 0..e.info.length {
            st8.push(e.states8[f].clone());
            act.push(
                e.demo
                    .actions
                    .row(f)
                    .unwrap_or_default()
                    .iter()
                    .map(|x| *x as f32)
                    .collect::<Vec<f32>>(),
            );
            sim.push(e.demo.states.row(f).unwrap_or_default().to_vec());
            ts.push(f as f32 / FPS as f32);
            fi.push(f as i64);
            ei.push(e.info.episode_index as i64);
            gi.push(gi.len() as i64);
            ti.push(task_index);
            let step = e.info.steps.iter().find(|s| f >= s.start && f < s.end);
            si.push(
                step.and_then(|s| subtasks.iter().position(|x| *x == s.instruction))
                    .map_or(-1, |i| i as i64),
            );
        }
    }
    let data_path = out.join(DATA_FILE);
    let fields = vec![
        Field::new(
            "observation.state",
            DataType::FixedSizeList(Arc::new(Field::new("item", DataType::Float32, true)), 8),
            true,
        ),
        Field::new(
            "action",
            DataType::FixedSizeList(Arc::new(Field::new("item", DataType::Float32, true)), 7),
            true,
        ),
        Field::new(
            "observation.sim_state",
            DataType::FixedSizeList(
                Arc::new(Field::new("item", DataType::Float64, true)),
                width as i32,
            ),
            true,
        ),
        Field::new("timestamp", DataType::Float32, false),
        Field::new("frame_index", DataType::Int64, false),
        Field::new("episode_index", DataType::Int64, false),
        Field::new("index", DataType::Int64, false),
        Field::new("task_index", DataType::Int64, false),
        Field::new("subtask_index", DataType::Int64, false),
    ];
    let cols: Vec<ArrayRef> = vec![
        Arc::new(f32_list(&st8, 8)),
        Arc::new(f32_list(&act, 7)),
        Arc::new(f64_list(&sim, width)),
        Arc::new(Float32Array::from(ts.clone())),
        Arc::new(Int64Array::from(fi.clone())),
        Arc::new(Int64Array::from(ei.clone())),
        Arc::new(Int64Array::from(gi.clone())),
        Arc::new(Int64Array::from(ti.clone())),
        Arc::new(Int64Array::from(si.clone())),
    ];
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), cols)
        .map_err(|e| err(&data_path, e))?;
    write_parquet(&data_path, &batch)?;
    indexed_table(&out.join("meta/tasks.parquet"), "task_index", &tasks)?;
    indexed_table(
        &out.join("meta/subtasks.parquet"),
        "subtask_index",
        &subtasks,
    )?;
    // Videos.
    let missing = episodes
        .iter()
        .find(|e| {
            CAMERAS
                .iter()
                .any(|(k, _)| !video_path(&e.json, k).is_file())
        })
        .map(|e| {
            format!(
                "{} attempt {} has no rendered video (run cerebra render)",
                e.info.variant, e.info.attempt
            )
        });
    let mut summary = LeRobotSummary {
        episodes: episodes.len(),
        frames: gi.len(),
        tasks: tasks.len(),
        subtasks: subtasks.len(),
        videos: Vec::new(),
        videos_missing: missing.clone(),
    };
    let mut size = 0usize;
    if missing.is_none() {
        for (key, _) in CAMERAS {
            let feat = format!("observation.images.{key}");
            let inputs: Vec<PathBuf> = episodes.iter().map(|e| video_path(&e.json, key)).collect();
            concat_videos(
                &inputs,
                &out.join(format!("videos/{feat}/chunk-000/file-000.mp4")),
            )?;
            summary.videos.push(feat);
        }
        size = video_side(&video_path(&episodes[0].json, CAMERAS[0].0)).unwrap_or(256);
    }
    // Episodes metadata.
    let ep_path = out.join(EPISODES_FILE);
    let mut from = 0i64;
    let mut t0 = 0f64;
    let (mut e_idx, mut e_len, mut e_from, mut e_to, mut e_t0, mut e_t1) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for e in &episodes {
        e_idx.push(e.info.episode_index as i64);
        e_len.push(e.info.length as i64);
        e_from.push(from);
        from += e.info.length as i64;
        e_to.push(from);
        e_t0.push(t0);
        t0 += e.info.length as f64 / f64::from(FPS);
        e_t1.push(t0);
    }
    let zeros = || Arc::new(Int64Array::from(vec![0i64; episodes.len()])) as ArrayRef;
    let tasks_col = {
        let mut b =
            arrow_array::builder::ListBuilder::new(arrow_array::builder::StringBuilder::new());
        for e in &episodes {
            b.values().append_value(&e.task);
            b.append(true);
        }
        b.finish()
    };
    let mut ep_fields = vec![
        Field::new("episode_index", DataType::Int64, false),
        Field::new("tasks", tasks_col.data_type().clone(), true),
        Field::new("length", DataType::Int64, false),
        Field::new("data/chunk_index", DataType::Int64, false),
        Field::new("data/file_index", DataType::Int64, false),
        Field::new("dataset_from_index", DataType::Int64, false),
        Field::new("dataset_to_index", DataType::Int64, false),
    ];
    let mut ep_cols: Vec<ArrayRef> = vec![
        Arc::new(Int64Array::from(e_idx)),
        Arc::new(tasks_col),
        Arc::new(Int64Array::from(e_len)),
        zeros(),
        zeros(),
        Arc::new(Int64Array::from(e_from)),
        Arc::new(Int64Array::from(e_to)),
    ];
    for feat in &summary.videos {
        for (name, col) in [
            ("chunk_index", zeros()),
            ("file_index", zeros()),
            (
                "from_timestamp",
                Arc::new(Float64Array::from(e_t0.clone())) as ArrayRef,
            ),
            (
                "to_timestamp",
                Arc::new(Float64Array::from(e_t1.clone())) as ArrayRef,
            ),
        ] {
            ep_fields.push(Field::new(
                format!("videos/{feat}/{name}"),
                col.data_type().clone(),
                false,
            ));
            ep_cols.push(col);
        }
    }
    // Statistics, per episode and over the dataset.
    let as64 = |rows: &[Vec<f32>]| {
        rows.iter()
            .map(|r| r.iter().map(|x| f64::from(*x)).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    let col = |v: &[i64]| v.iter().map(|x| vec![*x as f64]).collect::<Vec<_>>();
    let features: Vec<(&str, Vec<Vec<f64>>)> = vec![
        ("observation.state", as64(&st8)),
        ("action", as64(&act)),
        ("observation.sim_state", sim),
        (
            "timestamp",
            ts.iter().map(|x| vec![f64::from(*x)]).collect(),
        ),
        ("frame_index", col(&fi)),
        ("episode_index", col(&ei)),
        ("index", col(&gi)),
        ("task_index", col(&ti)),
        ("subtask_index", col(&si)),
    ];
    let mut stats = serde_json::Map::new();
    for (name, rows) in &features {
        let mut from = 0;
        let per: Vec<Stats> = episodes
            .iter()
            .map(|e| {
                let s = Stats::of_rows(&rows[from..from + e.info.length]);
                from += e.info.length;
                s
            })
            .collect();
        for (f, c) in feature_stats::episode_columns(name, &per) {
            ep_fields.push(f);
            ep_cols.push(c);
        }
        stats.insert((*name).into(), Stats::of_rows(rows).json());
    }
    for (feat, (key, _)) in summary.videos.iter().zip(CAMERAS) {
        let per = episodes
            .iter()
            .map(|e| feature_stats::video_stats(&video_path(&e.json, key), size, e.info.length))
            .collect::<Result<Vec<Stats>, _>>()?;
        for (f, c) in feature_stats::episode_columns(feat, &per) {
            ep_fields.push(f);
            ep_cols.push(c);
        }
        if let Some(all) = Stats::combine(&per) {
            stats.insert(feat.clone(), all.json());
        }
    }
    ep_fields.push(Field::new(
        "meta/episodes/chunk_index",
        DataType::Int64,
        false,
    ));
    ep_cols.push(zeros());
    ep_fields.push(Field::new(
        "meta/episodes/file_index",
        DataType::Int64,
        false,
    ));
    ep_cols.push(zeros());
    let ep_batch = RecordBatch::try_new(Arc::new(Schema::new(ep_fields)), ep_cols)
        .map_err(|e| err(&ep_path, e))?;
    write_parquet(&ep_path, &ep_batch)?;
    // info.json
    let scalar = |dtype: &str| json!({"dtype": dtype, "shape": [1], "names": null});
    let mut features = serde_json::Map::new();
    features.insert(
        "observation.state".into(),
        json!({"dtype": "float32", "shape": [8], "names": STATE_NAMES}),
    );
    features.insert(
        "action".into(),
        json!({"dtype": "float32", "shape": [7], "names": ACTION_NAMES}),
    );
    features.insert(
        "observation.sim_state".into(),
        json!({"dtype": "float64", "shape": [width], "names": null}),
    );
    // The mesh detail the frames were rendered at (Cerebra's own key; `full` is the assets').
    let detail = crate::render::rendered_detail(demos).unwrap_or_else(|| "unknown".into());
    for feat in &summary.videos {
        features.insert(feat.clone(), json!({
            "dtype": "video", "shape": [size, size, 3], "names": ["height", "width", "channels"],
            "info": {"video.height": size, "video.width": size, "video.codec": "h264",
                     "video.pix_fmt": "yuv420p", "video.is_depth_map": false, "video.fps": FPS,
                     "video.channels": 3, "has_audio": false, "cerebra.mesh_detail": detail}
        }));
    }
    features.insert("timestamp".into(), scalar("float32"));
    for k in [
        "frame_index",
        "episode_index",
        "index",
        "task_index",
        "subtask_index",
    ] {
        features.insert(k.into(), scalar("int64"));
    }
    let info = json!({
        "codebase_version": CODEBASE_VERSION,
        "robot_type": "panda",
        "total_episodes": episodes.len(),
        "total_frames": gi.len(),
        "total_tasks": tasks.len(),
        "chunks_size": 1000,
        "data_files_size_in_mb": 100,
        "video_files_size_in_mb": 200,
        "fps": FPS,
        "splits": {"train": format!("0:{}", episodes.len())},
        "data_path": "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet",
        "video_path": if summary.videos.is_empty() { Value::Null } else {
            json!("videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4") },
        "features": features,
    });
    let pretty = |v: &Value| {
        serde_json::to_string_pretty(v)
            .map(|s| s + "\n")
            .unwrap_or_default()
    };
    crate::write_atomic(&out.join("meta/info.json"), pretty(&info).as_bytes())?;
    let stats = Value::Object(stats);
    crate::write_atomic(&out.join("meta/stats.json"), pretty(&stats).as_bytes())?;
    let infos: Vec<&EpisodeInfo> = episodes.iter().map(|e| &e.info).collect();
    crate::write_atomic(
        &out.join("meta/cerebra_episodes.json"),
        serde_json::to_string_pretty(&infos)
            .map(|s| s + "\n")
            .unwrap_or_default()
            .as_bytes(),
    )?;
    Ok(summary)
}

fn video_side(path: &Path) -> Option<usize> {
    cerebra_bench::video::video_size(path).map(|(w, _)| w)
}

/// One episode read back from the data file.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadEpisode {
    /// Episode index.
    pub episode_index: usize,
    /// Actions.
    pub actions: Vec<[f64; 7]>,
    /// Full MuJoCo states.
    pub sim_states: Vec<Vec<f64>>,
    /// 8-D states.
    pub states8: Vec<Vec<f32>>,
    /// Subtask index per frame.
    pub subtasks: Vec<i64>,
}

fn list_rows_f64(a: &ArrayRef, path: &Path, name: &str) -> Result<Vec<Vec<f64>>, DatasetError> {
    let l = a
        .as_any()
        .downcast_ref::<FixedSizeListArray>()
        .ok_or_else(|| err(path, format!("column {name} is not a fixed-size list")))?;
    let mut out = Vec::with_capacity(l.len());
    for i in 0..l.len() {
        let v = l.value(i);
        if let Some(f) = v.as_any().downcast_ref::<Float64Array>() {
            out.push(f.values().to_vec());
        } else if let Some(f) = v.as_any().downcast_ref::<Float32Array>() {
            out.push(f.values().iter().map(|x| f64::from(*x)).collect());
        } else {
            return Err(err(path, format!("column {name} holds no floats")));
        }
    }
    Ok(out)
}

/// Reads every episode of a LeRobot dataset written by [`write()`] (frames grouped by
/// `episode_index`, in `frame_index` order).
///
/// # Errors
/// [`DatasetError`] naming the file or column at fault.
pub fn read_episodes(root: &Path) -> Result<Vec<ReadEpisode>, DatasetError> {
    let path = root.join(DATA_FILE);
    let f = File::open(&path).map_err(|e| err(&path, e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(f)
        .map_err(|e| err(&path, e))?
        .build()
        .map_err(|e| err(&path, e))?;
    let mut eps: Vec<ReadEpisode> = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| err(&path, e))?;
        let get = |name: &str| {
            batch
                .column_by_name(name)
                .cloned()
                .ok_or_else(|| err(&path, format!("no column {name}")))
        };
        let ints = |name: &str| -> Result<Vec<i64>, DatasetError> {
            get(name)?
                .as_any()
                .downcast_ref::<Int64Array>()
                .map(|a| a.values().to_vec())
                .ok_or_else(|| err(&path, format!("column {name} is not int64")))
        };
        let actions = list_rows_f64(&get("action")?, &path, "action")?;
        let sims = list_rows_f64(
            &get("observation.sim_state")?,
            &path,
            "observation.sim_state",
        )?;
        let s8 = list_rows_f64(&get("observation.state")?, &path, "observation.state")?;
        let ep = ints("episode_index")?;
        let sub = ints("subtask_index")?;
        for i in 0..batch.num_rows() {
            let e = ep[i] as usize;
            if eps.last().is_none_or(|x| x.episode_index != e) {
                eps.push(ReadEpisode {
                    episode_index: e,
                    actions: Vec::new(),
                    sim_states: Vec::new(),
                    states8: Vec::new(),
                    subtasks: Vec::new(),
                });
            }
            let cur = eps.last_mut().ok_or_else(|| err(&path, "empty"))?;
            let a: [f64; 7] = actions[i]
                .as_slice()
                .try_into()
                .map_err(|_| err(&path, format!("row {i}: action is not 7 wide")))?;
            cur.actions.push(a);
            cur.sim_states.push(sims[i].clone());
            cur.states8.push(s8[i].iter().map(|x| *x as f32).collect());
            cur.subtasks.push(sub[i]);
        }
    }
    Ok(eps)
}

/// The round trip of a LeRobot dataset: every episode's last stored state (`observation.sim_state`,
/// float64) loaded and its action stepped, against the predicates recorded at collection; its
/// actions as stored (float32) are replayed from its first state too and reported, not required
/// ([`crate::cases::RoundTrip::actions_exact`]).
///
/// # Errors
/// [`DatasetError`] naming the file at fault.
pub fn verify(
    root: &Path,
    demos: &Path,
    home: &Path,
) -> Result<Vec<crate::cases::RoundTrip>, DatasetError> {
    let infos_path = root.join("meta/cerebra_episodes.json");
    let infos: Vec<EpisodeInfo> = serde_json::from_str(
        &std::fs::read_to_string(&infos_path).map_err(|e| err(&infos_path, e))?,
    )
    .map_err(|e| err(&infos_path, e))?;
    let eps = read_episodes(root)?;
    let mut out = Vec::new();
    for (info, ep) in infos.iter().zip(&eps) {
        let task = crate::cases::load_task(demos, &info.variant)?;
        let src = root.join(DATA_FILE);
        let first = ep
            .sim_states
            .first()
            .ok_or_else(|| err(&src, "an episode has no frames"))?;
        let (replayed, max_diff) =
            crate::cases::replay(&task, home, &src, first, &ep.actions, Some(&ep.sim_states))?;
        let last = ep.sim_states.len() - 1;
        let (from_state, _) = crate::cases::replay(
            &task,
            home,
            &src,
            &ep.sim_states[last],
            &[ep.actions[last]],
            None,
        )?;
        // Subtask ranges read back from the per-frame index.
        let mut ranges_match = ep.subtasks.len() == info.length;
        for s in &info.steps {
            let idx = ep.subtasks.get(s.start).copied();
            ranges_match &= (s.start..s.end).all(|f| ep.subtasks.get(f).copied() == idx);
        }
        out.push(crate::cases::RoundTrip {
            source: format!("{} episode {}", root.display(), ep.episode_index),
            frames: ep.actions.len(),
            ranges_match,
            max_state_diff: max_diff,
            recorded: info.final_predicates.clone(),
            replayed,
            from_state: Some(from_state),
            actions_exact: false,
        });
    }
    if infos.len() != eps.len() {
        return Err(err(
            root,
            format!(
                "{} episodes in the metadata, {} in the data",
                infos.len(),
                eps.len()
            ),
        ));
    }
    Ok(out)
}
