//! Results: the `cerebra.results/1` JSON object and paste-ready tables (markdown, LaTeX, CSV).
//!
//! # JSON (`cerebra.results/1`)
//! ```text
//! {"schema": "cerebra.results/1", "mode": "paper" | "closed-loop",
//!  "labels": {"baseline", "backend", "observation", "trials", "Acc_C"},
//!  "config": {...the resolved run configuration...},
//!  "by_type": {"<type>": {"episodes", "tasks", "SR", "SR_ci95", "SR_pooled", "success",
//!              "success_ci95", "bddl_goal_success", "Acc_P", "Acc_P_partial", "Len", "eta", "Acc_C",
//!              "failures": {"planner", "executor", "input", "disturbance"}}},
//!  "overall": {...same fields...},
//!  "memory": {"SR_Exp", "SR_Exp_only", "eta_Exp", "SR_Exe", "Acc_Dec", "Acc_Dec_mode", "explore_actions"},
//!  "usage": {...planner requests, tokens, latency...},
//!  "missing": <jobs without a record, interrupted ones included>,
//!  "failure_reasons": [{"culprit", "reason", "episodes"}, ...],
//!  "interrupted": <episodes a policy server interrupted, left out of the rates>,
//!  "policy_latency"?: {"queries", "mean_ms", "p50_ms", "p95_ms", "max_ms"}}
//! ```
//! Rates are percentages rounded to two decimals, as the paper prints them; `Len` is in subgoals
//! and `eta` in percent per subgoal. Metric definitions are in [`crate::metrics`]. This list may grow.

use std::collections::BTreeMap;

use cerebra_planners::Usage;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::episode::EpisodeRecord;
use crate::metrics::{MemoryRates, Rates, by_type, memory_rates, rates};

/// The results schema tag.
pub const RESULTS_SCHEMA: &str = "cerebra.results/1";

/// The results object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// Always [`RESULTS_SCHEMA`].
    pub schema: String,
    /// `paper` (anchor switching, comparable with the released evaluator) or `closed-loop`
    /// (free-running), the label every result carries (docs/metrics.md, "Anchor switching").
    pub mode: String,
    /// What the rows are: the baseline, backend, planner observation, trials and the Acc_C kind.
    #[serde(default)]
    pub labels: Labels,
    /// The resolved configuration.
    pub config: Value,
    /// Per task type.
    pub by_type: BTreeMap<String, Rates>,
    /// Over all episodes.
    pub overall: Rates,
    /// Memory metrics.
    pub memory: MemoryRates,
    /// Summed planner usage.
    pub usage: Usage,
    /// Jobs of the configuration that have no record yet.
    pub missing: usize,
    /// Failed episodes by culprit and reason (tick numbers removed), most frequent first.
    pub failure_reasons: Vec<FailureReason>,
    /// Episodes interrupted by a policy server (culprit `infrastructure`): left out of every rate
    /// and counted in `missing`; a rerun of the journal runs them again.
    #[serde(default)]
    pub interrupted: usize,
    /// Latency of a learned System 1's server queries over every episode (absent for local
    /// policies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy_latency: Option<cerebra_policies::LatencySummary>,
}

/// What a results table's numbers are, in words (every table prints them).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Labels {
    /// The baseline as the paper names it, with the planner (`HPE (closed loop), planner symbolic`).
    pub baseline: String,
    /// The backend.
    pub backend: String,
    /// What the planner observed (`images`, `images+symbolic`, `symbolic`, `blind`).
    pub observation: String,
    /// Trials per task and whose default it is.
    pub trials: String,
    /// How Acc_C was measured.
    #[serde(rename = "Acc_C")]
    pub acc_c: String,
}

impl Labels {
    /// The labels of a run configuration (`cerebra.run` JSON).
    pub fn of(config: &Value) -> Labels {
        let ep = &config["episode"];
        let protocol: Option<crate::episode::Protocol> =
            serde_json::from_value(ep["protocol"].clone()).ok();
        let planner = match config["planner"]["kind"].as_str() {
            Some("symbolic") if config["planner"]["memory"] == Value::Bool(false) => {
                "symbolic-nomem".to_string()
            }
            Some("llm") => format!("llm:{}", config["planner"]["model"].as_str().unwrap_or("")),
            Some(k) => k.to_string(),
            None => String::new(),
        };
        let baseline = match protocol {
            Some(p @ (crate::episode::Protocol::GtPlan | crate::episode::Protocol::VlaOnly)) => {
                p.baseline().to_string()
            }
            Some(p) => format!("{}, planner {planner}", p.baseline()),
            None => String::new(),
        };
        let backend = match config["policy"].as_str() {
            Some(p) => format!(
                "{} (System 1: {p})",
                config["backend"].as_str().unwrap_or("")
            ),
            None => config["backend"].as_str().unwrap_or("").to_string(),
        };
        let trials = match config["trials"].as_u64() {
            Some(10) => "10 per task (the paper's setting)".to_string(),
            Some(5) => "5 per task (the released evaluator's default)".to_string(),
            Some(n) => format!("{n} per task"),
            None => String::new(),
        };
        let observation = ep["observation"].as_str().unwrap_or("symbolic");
        let acc_c = if backend == "symbolic" {
            "proxy: questions from the predicate log, answered from the planner's own history"
                .into()
        } else if planner.starts_with("llm") && observation.starts_with("images") {
            "questions from the predicate log read from the simulator, asked over the episode's \
             camera frames (up to 8, attached to every question)"
                .into()
        } else {
            "proxy: questions from the predicate log read from the simulator, answered from the \
             planner's own history"
                .into()
        };
        Labels {
            baseline,
            backend,
            observation: ep["observation"].as_str().unwrap_or("symbolic").to_string(),
            trials,
            acc_c,
        }
    }

    /// One line for the head of a table.
    pub fn line(&self) -> String {
        format!(
            "Baseline: {} · backend {} · planner observation: {} · trials: {} · Acc_C: {}",
            self.baseline, self.backend, self.observation, self.trials, self.acc_c
        )
    }
}

/// How often one failure reason occurred.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FailureReason {
    /// `planner`, `executor`, `disturbance` or `input`.
    pub culprit: String,
    /// The reason, without its tick.
    pub reason: String,
    /// Episodes.
    pub episodes: usize,
}

fn reasons(records: &[EpisodeRecord]) -> Vec<FailureReason> {
    let mut m: BTreeMap<(String, String), usize> = BTreeMap::new();
    for r in records {
        if let Some(c) = r.culprit {
            let why = r.reason.clone().unwrap_or_default();
            let why = match why.strip_prefix("tick ") {
                Some(rest) => rest
                    .split_once(": ")
                    .map(|x| x.1.to_string())
                    .unwrap_or(why),
                None => why,
            };
            let c = serde_json::to_value(c)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            *m.entry((c, why)).or_default() += 1;
        }
    }
    let mut v: Vec<FailureReason> = m
        .into_iter()
        .map(|((culprit, reason), episodes)| FailureReason {
            culprit,
            reason,
            episodes,
        })
        .collect();
    v.sort_by(|a, b| {
        b.episodes
            .cmp(&a.episodes)
            .then_with(|| a.reason.cmp(&b.reason))
    });
    v
}

impl Results {
    /// Computes the results of `records`.
    pub fn new(config: Value, all_records: &[EpisodeRecord], missing: usize) -> Results {
        let interrupted = all_records
            .iter()
            .filter(|r| r.culprit == Some(crate::episode::Culprit::Infrastructure))
            .count();
        let samples: Vec<f64> = all_records
            .iter()
            .flat_map(|r| r.policy_latency_ms.iter().map(|&x| f64::from(x)))
            .collect();
        let kept: Vec<EpisodeRecord> = all_records
            .iter()
            .filter(|r| r.culprit != Some(crate::episode::Culprit::Infrastructure))
            .cloned()
            .collect();
        let records = kept.as_slice();
        let all: Vec<&EpisodeRecord> = records.iter().collect();
        let mut usage = Usage::default();
        for r in records {
            usage.add(&r.usage);
        }
        let mode = match config["episode"]["switching"].as_str() {
            Some("free") => "closed-loop",
            _ => "paper",
        };
        Results {
            schema: RESULTS_SCHEMA.into(),
            mode: mode.into(),
            labels: Labels::of(&config),
            config,
            by_type: by_type(records),
            overall: rates(&all),
            memory: memory_rates(&all),
            usage,
            missing: missing + interrupted,
            failure_reasons: reasons(all_records),
            interrupted,
            policy_latency: (!samples.is_empty())
                .then(|| cerebra_policies::LatencySummary::of(&samples)),
        }
    }

    fn rows(&self) -> Vec<(String, &Rates)> {
        let mut v: Vec<(String, &Rates)> = self
            .by_type
            .iter()
            .map(|(k, r)| (k.replace('_', " "), r))
            .collect();
        v.push(("Overall".into(), &self.overall));
        v
    }

    /// A markdown report: the per-type table and the memory table.
    pub fn markdown(&self) -> String {
        let acc_c = if self.labels.acc_c.starts_with("proxy") {
            "Acc_C (proxy)"
        } else {
            "Acc_C"
        };
        let mut s = format!(
            "{}\n\n| Task type | Episodes | SR | SR 95% CI | SR (pooled) | Success (all_done) | BDDL goal | Acc_P | Acc_P (partial) | Len | η | {acc_c} | Fail: planner | Fail: executor | Fail: disturbance |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
            self.labels.line()
        );
        for (name, r) in self.rows() {
            s.push_str(&format!(
                "| {name} | {} | {:.2} | [{:.2}, {:.2}] | {:.2} | {:.2} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {} |\n",
                r.episodes,
                r.SR,
                r.SR_ci95[0],
                r.SR_ci95[1],
                r.SR_pooled,
                r.success,
                opt(r.bddl_goal_success),
                r.Acc_P,
                r.Acc_P_partial,
                r.Len,
                r.eta,
                opt(r.Acc_C),
                r.failures.planner,
                r.failures.executor,
                r.failures.disturbance
            ));
        }
        let m = &self.memory;
        s.push_str(
            "\n| SR_Exp | SR_Exp-only | η_Exp | SR_Exe | Acc_Dec | Acc_Dec (mode only) |\n|---:|---:|---:|---:|---:|---:|\n",
        );
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            opt(m.SR_Exp),
            opt(m.SR_Exp_only),
            opt(m.eta_Exp),
            opt(m.SR_Exe),
            opt(m.Acc_Dec),
            opt(m.Acc_Dec_mode)
        ));
        if !self.failure_reasons.is_empty() {
            s.push_str("\n| Failed episodes | Culprit | First fault |\n|---:|---|---|\n");
            for f in self.failure_reasons.iter().take(8) {
                s.push_str(&format!(
                    "| {} | {} | {} |\n",
                    f.episodes,
                    f.culprit,
                    f.reason.replace('|', "\\|")
                ));
            }
        }
        if let Some(l) = &self.policy_latency {
            s.push_str(&format!(
                "\nSystem 1 server queries: {} · latency mean {:.2} ms · p50 {:.2} ms · p95 {:.2} ms · max {:.2} ms\n",
                l.queries, l.mean_ms, l.p50_ms, l.p95_ms, l.max_ms
            ));
        }
        if self.interrupted > 0 {
            s.push_str(&format!(
                "\n{} episode(s) interrupted by the policy server are left out of the rates; rerun \
                 the same command to complete them.\n",
                self.interrupted
            ));
        }
        s
    }

    /// Writes `results.json`, `results.md`, `results.tex` and `results.csv` into `dir`.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_all(&self, dir: &std::path::Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        let json = serde_json::to_string_pretty(self).map_err(std::io::Error::other)? + "\n";
        std::fs::write(dir.join("results.json"), json)?;
        std::fs::write(dir.join("results.md"), self.markdown())?;
        std::fs::write(dir.join("results.tex"), self.latex())?;
        std::fs::write(dir.join("results.csv"), self.csv())
    }

    /// A LaTeX `tabular` in the paper's layout: one row per task type with SR and the plan metrics.
    pub fn latex(&self) -> String {
        let mut s = format!(
            "% {}\n\\begin{{tabular}}{{lrrrrrrr}}\n\\toprule\nTask type & SR & 95\\% CI & Success & Acc$_P$ & Len & $\\eta$ & Acc$_C${} \\\\\n\\midrule\n",
            self.labels.line(),
            if self.labels.acc_c.starts_with("proxy") {
                " (proxy)"
            } else {
                ""
            }
        );
        for (name, r) in self.rows() {
            s.push_str(&format!(
                "{name} & {:.2} & [{:.2}, {:.2}] & {:.2} & {:.2} & {:.2} & {:.2} & {} \\\\\n",
                r.SR,
                r.SR_ci95[0],
                r.SR_ci95[1],
                r.success,
                r.Acc_P,
                r.Len,
                r.eta,
                opt(r.Acc_C)
            ));
        }
        let m = &self.memory;
        s.push_str(&format!(
            "\\midrule\n\\multicolumn{{8}}{{l}}{{SR$_{{Exp}}$ {} \\quad SR$_{{Exp\\text{{-}}only}}$ {} \\quad $\\eta_{{Exp}}$ {} \\quad SR$_{{Exe}}$ {} \\quad Acc$_{{Dec}}$ {}}} \\\\\n",
            opt(m.SR_Exp),
            opt(m.SR_Exp_only),
            opt(m.eta_Exp),
            opt(m.SR_Exe),
            opt(m.Acc_Dec)
        ));
        s.push_str("\\bottomrule\n\\end{tabular}\n");
        s
    }

    /// CSV, one row per task type plus `Overall`.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "baseline,observation,task_type,episodes,tasks,SR,SR_ci95_lo,SR_ci95_hi,SR_pooled,success,success_ci95_lo,success_ci95_hi,bddl_goal_success,Acc_P,Acc_P_partial,Len,eta,Acc_C,fail_planner,fail_executor,fail_input,fail_disturbance\n",
        );
        for (name, r) in self.rows() {
            s.push_str(&format!(
                "\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                self.labels.baseline.replace('"', "'"),
                self.labels.observation,
                name.replace(' ', "_"),
                r.episodes,
                r.tasks,
                r.SR,
                r.SR_ci95[0],
                r.SR_ci95[1],
                r.SR_pooled,
                r.success,
                r.success_ci95[0],
                r.success_ci95[1],
                r.bddl_goal_success
                    .map(|x| x.to_string())
                    .unwrap_or_default(),
                r.Acc_P,
                r.Acc_P_partial,
                r.Len,
                r.eta,
                r.Acc_C.map(|x| x.to_string()).unwrap_or_default(),
                r.failures.planner,
                r.failures.executor,
                r.failures.input,
                r.failures.disturbance
            ));
        }
        s
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.2}")).unwrap_or_else(|| "–".into())
}
