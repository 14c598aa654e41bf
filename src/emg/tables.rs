//! Muscle inputs and the target from tables, on the analysis time base.
//!
//! Until the muscles come from recruit's own model, the MTU lengths, moment arms and the
//! target's generalized force come from tables: OpenSim MuscleAnalysis outputs (the Rajagopal
//! trial's `reference/mtu_length.csv` and `reference/moment_arm_<coordinate>.csv`, or `.sto`
//! files), and an inverse-dynamics table (`reference/id_opensim_lp6.csv`). Muscle parameters
//! (F0, optimal fibre length, tendon slack length, pennation) come from a CSV with OpenSim's
//! names (`model_facts/muscles.csv`).
//!
//! Every curve is a natural cubic spline through its table, evaluated on the analysis time
//! base `t_k = start + k / rate`. MTU speeds are the spline's first derivative of the lengths,
//! after an optional zero-lag low-pass of the lengths (default 6 Hz, the filter of the 6 Hz ID).
//!
//! **Target.** The Achilles force implied by the ID ankle moment is `F(t) = τ(t) / r_ref(t)`
//! with OpenSim's signs (τ < 0 plantarflexor, r_ref < 0 for the soleus about ankle_angle_r), i.e.
//! `−τ / |r_ref|` with the magnitude of the moment arm, the issue's `−τ/r_soleus`. A moment target
//! is τ itself, matched by `Σ_m r_m(t)·F_m(t)` with band `b·|r_ref(t)|`.

use super::cost::{CostSettings, CostTarget};
use super::error::{EmgError, list_names};
use crate::motion::{CubicSpline, FilterSettings, Table, filtfilt, read_table, uniform_interval};
use std::path::Path;

/// A muscle's parameters as OpenSim states them (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleParameters {
    /// Name, e.g. `soleus_r`.
    pub name: String,
    /// Maximum isometric force F0, N.
    pub max_isometric_force: f64,
    /// Optimal fibre length, m.
    pub optimal_fiber_length: f64,
    /// Tendon slack length, m.
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fibre length, rad.
    pub pennation_at_optimal: f64,
}

/// Reads a muscle parameter CSV with columns `muscle, max_isometric_force_N,
/// optimal_fiber_length_m, tendon_slack_length_m, pennation_angle_at_optimal_rad` (others are
/// ignored; the Rajagopal trial's `model_facts/muscles.csv`).
pub fn read_muscle_parameters(path: &Path) -> Result<Vec<MuscleParameters>, EmgError> {
    let file = path.display().to_string();
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| EmgError::Io {
            file: file.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
    let header: Vec<String> = r
        .headers()
        .map_err(|e| EmgError::setting(&file, "muscles.parameters", &file, e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| EmgError::MissingColumn {
                file: file.clone(),
                column: name.to_string(),
                setting: "muscles.parameters".into(),
                available: list_names(&header),
            })
    };
    let (im, if0, il0, ils, ip) = (
        col("muscle")?,
        col("max_isometric_force_N")?,
        col("optimal_fiber_length_m")?,
        col("tendon_slack_length_m")?,
        col("pennation_angle_at_optimal_rad")?,
    );
    let mut out = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| {
            EmgError::setting(
                &file,
                "muscles.parameters",
                format!("row {}", k + 2),
                e.to_string(),
            )
        })?;
        let num = |i: usize| -> Result<f64, EmgError> {
            rec.get(i)
                .and_then(|v| v.trim().parse::<f64>().ok())
                .ok_or_else(|| {
                    EmgError::setting(
                        &file,
                        format!("{} (row {})", header[i], k + 2),
                        rec.get(i).unwrap_or(""),
                        "not a number",
                    )
                })
        };
        out.push(MuscleParameters {
            name: rec.get(im).unwrap_or("").trim().to_string(),
            max_isometric_force: num(if0)?,
            optimal_fiber_length: num(il0)?,
            tendon_slack_length: num(ils)?,
            pennation_at_optimal: num(ip)?,
        });
    }
    Ok(out)
}

/// The analysis time base `t_k = start + k / rate`, k = 0 … round((end − start)·rate).
pub fn time_base(start: f64, end: f64, rate_hz: f64) -> Vec<f64> {
    let n = ((end - start) * rate_hz).round() as usize;
    (0..=n).map(|k| start + k as f64 / rate_hz).collect()
}

/// Checks that `table` covers `[times[0], times[last]]`.
fn covers(table: &Table, setting: &str, times: &[f64]) -> Result<(), EmgError> {
    let (t0, t1) = (table.time[0], *table.time.last().unwrap());
    let (a, b) = (times[0], *times.last().unwrap());
    if a < t0 - 1e-9 || b > t1 + 1e-9 {
        return Err(EmgError::TooShort {
            file: table.source.clone(),
            setting: setting.to_string(),
            start: t0,
            end: t1,
            need_start: a,
            need_end: b,
            hint: String::new(),
        });
    }
    Ok(())
}

/// A column of a table, or an error naming the file and the setting that asked for it.
pub fn column<'a>(table: &'a Table, name: &str, setting: &str) -> Result<&'a [f64], EmgError> {
    table.column(name).ok_or_else(|| EmgError::MissingColumn {
        file: table.source.clone(),
        column: name.to_string(),
        setting: setting.to_string(),
        available: list_names(&table.names),
    })
}

/// Spline of a column evaluated at `times`: values (and first derivatives).
fn spline_at(table: &Table, y: &[f64], times: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EmgError> {
    let s = CubicSpline::natural(&table.time, y)?;
    Ok((
        times.iter().map(|&t| s.value(t)).collect(),
        times.iter().map(|&t| s.first(t)).collect(),
    ))
}

/// The kinematic tables of the muscles, read once and evaluated on any window.
#[derive(Clone, Debug)]
pub struct MuscleTables {
    /// MTU lengths (m), one column per muscle.
    pub lengths: Table,
    /// Moment arms about the target coordinate (m), one column per muscle.
    pub moment_arms: Table,
    /// Parameters of every muscle in the parameter file.
    pub parameters: Vec<MuscleParameters>,
    /// Zero-lag low-pass of the lengths before differentiation, Hz (`None`: none). Default 6.
    pub lengths_lowpass_hz: Option<f64>,
}

/// One muscle's inputs on the analysis time base.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleDrive {
    /// Parameters.
    pub parameters: MuscleParameters,
    /// MTU length, m.
    pub length: Vec<f64>,
    /// MTU lengthening speed, m/s.
    pub speed: Vec<f64>,
    /// Moment arm about the target coordinate, m (empty for a muscle that does not cross it,
    /// see [`MuscleTables::drive`]).
    pub moment_arm: Vec<f64>,
    /// Normalised EMG excitation (after delay), dimensionless.
    pub excitation: Vec<f64>,
}

impl MuscleTables {
    /// Reads the three tables.
    pub fn read(
        lengths: &Path,
        moment_arms: &Path,
        parameters: &Path,
        lengths_lowpass_hz: Option<f64>,
    ) -> Result<Self, EmgError> {
        Ok(Self {
            lengths: read_table(lengths)?,
            moment_arms: read_table(moment_arms)?,
            parameters: read_muscle_parameters(parameters)?,
            lengths_lowpass_hz,
        })
    }

    /// Names of the muscles that can be driven: present in the parameter and length tables.
    /// (A muscle absent from the moment-arm table does not cross the target coordinate; it can
    /// be simulated, e.g. for `--compare`, but not enter the grid.)
    pub fn muscle_names(&self) -> Vec<String> {
        self.parameters
            .iter()
            .map(|p| p.name.clone())
            .filter(|n| self.lengths.column(n).is_some())
            .collect()
    }

    /// The inputs of `muscle` at `times`, with `excitation` already on that base. With
    /// `need_moment_arm` the muscle must be in the moment-arm table (the grid and calibration
    /// weigh forces by it); without, its moment arm comes from the table when the muscle is
    /// there and is left empty otherwise (a muscle whose force alone is wanted, e.g. for
    /// `--compare`, and that does not cross the target coordinate, e.g. a hamstring).
    pub fn drive(
        &self,
        muscle: &str,
        times: &[f64],
        excitation: Vec<f64>,
        need_moment_arm: bool,
    ) -> Result<MuscleDrive, EmgError> {
        let parameters = self
            .parameters
            .iter()
            .find(|p| p.name == muscle)
            .cloned()
            .ok_or_else(|| {
                EmgError::setting(
                    "(muscle parameters)",
                    "muscles.parameters",
                    muscle,
                    "no such muscle in the parameter file",
                )
            })?;
        covers(&self.lengths, "window (muscles.lengths)", times)?;
        let mut l = column(&self.lengths, muscle, "muscles.lengths")?.to_vec();
        if let Some(fc) = self.lengths_lowpass_hz {
            let dt = uniform_interval(&self.lengths.source, &self.lengths.time, 1e-6)?;
            let fs = FilterSettings {
                cutoff_hz: fc,
                ..Default::default()
            };
            l = filtfilt(&l, dt, &fs).map_err(|e| {
                EmgError::setting(
                    &self.lengths.source,
                    "muscles.lowpass_hz",
                    fc,
                    e.to_string(),
                )
            })?;
        }
        let (length, speed) = spline_at(&self.lengths, &l, times)?;
        let moment_arm = if need_moment_arm || self.moment_arms.column(muscle).is_some() {
            covers(&self.moment_arms, "window (muscles.moment_arms)", times)?;
            let r = column(&self.moment_arms, muscle, "muscles.moment_arms")?;
            spline_at(&self.moment_arms, r, times)?.0
        } else {
            Vec::new()
        };
        Ok(MuscleDrive {
            parameters,
            length,
            speed,
            moment_arm,
            excitation,
        })
    }
}

/// What the predicted curves are matched against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TargetKind {
    /// The tendon force implied by the coordinate's ID moment, τ / r_ref (N). The default.
    #[default]
    Force,
    /// The ID moment itself (N·m), matched by Σ r_m F_m.
    Moment,
}

/// The target on the analysis time base.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Kind.
    pub kind: TargetKind,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// ID generalized force τ, N·m.
    pub moment: Vec<f64>,
    /// Reference muscle's moment arm r_ref, m.
    pub reference_arm: Vec<f64>,
    /// The values and bands the costs use.
    pub cost: CostTarget,
}

impl Target {
    /// The target from the ID table `id` (column `coordinate`) and the reference muscle's
    /// moment arm, at `times`.
    pub fn from_tables(
        kind: TargetKind,
        id: &Table,
        coordinate: &str,
        tables: &MuscleTables,
        reference_muscle: &str,
        times: &[f64],
        costs: &CostSettings,
    ) -> Result<Self, EmgError> {
        covers(id, "window (target.generalized_forces)", times)?;
        covers(&tables.moment_arms, "window (muscles.moment_arms)", times)?;
        let tau = column(id, coordinate, "target.coordinate")?;
        let (moment, _) = spline_at(id, tau, times)?;
        let r = column(
            &tables.moment_arms,
            reference_muscle,
            "target.reference_muscle",
        )?;
        let (reference_arm, _) = spline_at(&tables.moment_arms, r, times)?;
        if let Some(k) = reference_arm.iter().position(|r| r.abs() < 1e-4) {
            return Err(EmgError::setting(
                &tables.moment_arms.source,
                "target.reference_muscle",
                reference_muscle,
                format!(
                    "its moment arm is {:.2e} m at t = {:.4} s: too small to turn the moment into a force",
                    reference_arm[k], times[k]
                ),
            ));
        }
        let h = (costs.window_s * costs.rate_hz).round() as usize;
        let cost = match kind {
            TargetKind::Force => CostTarget::constant_band(
                moment
                    .iter()
                    .zip(&reference_arm)
                    .map(|(t, r)| t / r)
                    .collect(),
                costs.band_n,
                h,
            ),
            TargetKind::Moment => CostTarget {
                values: moment.clone(),
                band: reference_arm
                    .iter()
                    .map(|r| costs.band_n * r.abs())
                    .collect(),
                half_window: h,
            },
        };
        Ok(Self {
            kind,
            time: times.to_vec(),
            moment,
            reference_arm,
            cost,
        })
    }

    /// The unit of the target values, `N` or `N·m`.
    pub fn unit(&self) -> &'static str {
        match self.kind {
            TargetKind::Force => "N",
            TargetKind::Moment => "N·m",
        }
    }

    /// The weight of a muscle's force in the predicted curve at each sample: 1 for a force
    /// target, the muscle's moment arm for a moment target.
    pub fn weight(&self, drive: &MuscleDrive, k: usize) -> f64 {
        match self.kind {
            TargetKind::Force => 1.0,
            TargetKind::Moment => drive.moment_arm[k],
        }
    }
}
