//! Experiment files: one TOML file says which system, which learner with which settings, how
//! many runs and trials, the master seed, and what to write.
//!
//! ```toml
//! name = "Q-learning on the cleaning robot (Ex. 5.1)"
//! system = "cleaning-robot"
//! runs = 30
//! trials = 50
//! seed = 1
//! max_steps = 100
//!
//! [algorithm]
//! kind = "q-learning"
//! alpha = { kind = "exponential", initial = 1.0, decay = 0.99, per = "trial" }
//! exploration = { kind = "epsilon-greedy", epsilon = { kind = "exponential", initial = 1.0, decay = 0.99, per = "trial" } }
//!
//! [output]
//! plots = ["svg", "png"]
//! ```

use serde::{Deserialize, Serialize};

use super::TabularAlgorithm;
use crate::error::{Error, Result};

fn default_runs() -> usize {
    30
}

fn default_max_steps() -> usize {
    1000
}

/// Plot file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlotFormat {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

fn default_plots() -> Vec<PlotFormat> {
    vec![PlotFormat::Svg, PlotFormat::Png]
}

/// Deserializes TOML text; an error names the line, column and key (one line).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let place = e
            .span()
            .map(|span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                format!("line {line}, column {column}: ")
            })
            .unwrap_or_default();
        Error::Format(format!("{place}{}", e.message().trim().replace('\n', " ")))
    })
}

/// Reads `path` and deserializes it as TOML; errors name the file, line, column and key.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("read", path, e))?;
    parse_toml(&text).map_err(|e| e.in_file(path))
}

/// What an experiment writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// The output directory (default: `out/<file stem>`); the command line may override it.
    #[serde(default)]
    pub directory: Option<String>,
    /// Plot formats of the learning curves.
    #[serde(default = "default_plots")]
    pub plots: Vec<PlotFormat>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            directory: None,
            plots: default_plots(),
        }
    }
}

/// A learning experiment: `runs` independent runs of `trials` trials each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// A title for plots and summaries.
    #[serde(default)]
    pub name: Option<String>,
    /// The system: a built-in finite system (`name:key=value,...`) or a `.npz`/`.json` file.
    pub system: String,
    /// A discount factor overriding the system's.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Independent runs.
    #[serde(default = "default_runs")]
    pub runs: usize,
    /// Trials per run.
    pub trials: usize,
    /// Master seed; run `i` uses `derive_seed(seed, i)`.
    #[serde(default)]
    pub seed: u64,
    /// Step limit of a trial (the trial is truncated there).
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
    /// The learner and its settings.
    pub algorithm: TabularAlgorithm,
    /// What to write.
    #[serde(default)]
    pub output: OutputConfig,
}

impl ExperimentConfig {
    /// Parses an experiment from TOML text; errors give the line, column and key.
    ///
    /// ```
    /// let text = r#"
    /// system = "cleaning-robot"
    /// trials = 5
    /// [algorithm]
    /// kind = "q-learning"
    /// alpha = { kind = "constant", value = 0.5 }
    /// exploration = { kind = "epsilon-greedy", epsilon = { kind = "constant", value = 0.1 } }
    /// "#;
    /// let config = rlcontrol::experiment::ExperimentConfig::from_toml(text).unwrap();
    /// assert_eq!((config.runs, config.trials), (30, 5));
    /// let typo = text.replace("trials", "trails");
    /// let err = rlcontrol::experiment::ExperimentConfig::from_toml(&typo).unwrap_err();
    /// assert!(err.to_string().contains("trails"), "{err}");
    /// ```
    pub fn from_toml(text: &str) -> Result<Self> {
        let config: ExperimentConfig = parse_toml(text)?;
        config.check()?;
        Ok(config)
    }

    /// Reads and parses an experiment file.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let config: Self = read_toml(path)?;
        config.check().map_err(|e| e.in_file(path))?;
        Ok(config)
    }

    /// Checks the counts (the learner's settings are checked when its agent is built).
    pub fn check(&self) -> Result<()> {
        for (name, value) in [
            ("runs", self.runs),
            ("trials", self.trials),
            ("max_steps", self.max_steps),
        ] {
            if value == 0 {
                return Err(Error::setting(name, 0, "at least 1"));
            }
        }
        Ok(())
    }

    /// The title: `name`, or the algorithm on the system.
    pub fn title(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("{} on {}", self.algorithm.name(), self.system))
    }
}
