//! Winter's normal-cadence gait table (D. A. Winter, *Biomechanics and Motor Control of Human
//! Gait*): 51 samples at 2 % of the cycle from heel contact.
//!
//! Sign conventions are converted to OpenSim's at this boundary: Winter's hip and ankle moments
//! (positive in hip extension and plantar flexion) are negated, the knee's (positive in
//! extension) kept; Winter's knee angle (positive in flexion) is negated and his ankle angle
//! (positive in dorsiflexion) kept, all angles in radians.

use std::path::Path;

/// Winter's table in OpenSim conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct WinterGait {
    /// Percent of the gait cycle from heel contact.
    pub percent: Vec<f64>,
    /// hip_flexion, knee_angle, ankle_angle (rad, OpenSim signs), per sample.
    pub angles: [Vec<f64>; 3],
    /// Generalized forces of hip_flexion, knee_angle, ankle_angle per kg body mass
    /// (N·m/kg, OpenSim signs).
    pub moments_per_kg: [Vec<f64>; 3],
}

/// Errors reading the table.
pub type WinterError = super::TableError;

/// Reads Winter's normal-gait CSV (`sample,%gait cycle,,,hip angle,knee angle,ankle angle,
/// horizontal GRF,vertical GRF,hip moment,knee moment,ankle moment`; rows starting with a
/// sample number; other lines ignored).
pub fn read_winter_normal(path: &Path) -> Result<WinterGait, WinterError> {
    let p = path.display().to_string();
    let text = crate::io::read_input_text(path).map_err(|source| WinterError::Io {
        what: "Winter's normal-gait table",
        path: p.clone(),
        source,
    })?;
    let mut out = WinterGait {
        percent: vec![],
        angles: [vec![], vec![], vec![]],
        moments_per_kg: [vec![], vec![], vec![]],
    };
    let deg = std::f64::consts::PI / 180.0;
    for (i, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.first().is_none_or(|f| f.parse::<u32>().is_err()) {
            continue;
        }
        let num = |k: usize| -> Result<f64, WinterError> {
            fields
                .get(k)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite() && v.abs() <= crate::io::MAX_MAGNITUDE)
                .ok_or_else(|| WinterError::Parse {
                    path: p.clone(),
                    line: i + 1,
                    message: format!(
                        "column {} is not a number within ±{:e}",
                        k + 1,
                        crate::io::MAX_MAGNITUDE
                    ),
                })
        };
        let percent = num(1)?;
        // The comparison interpolates over the cycle: a repeated or decreasing percentage
        // would divide by zero there (NaN in winter_comparison.md).
        if !(0.0..=100.0).contains(&percent) || out.percent.last().is_some_and(|&l| percent <= l) {
            return Err(WinterError::Parse {
                path: p,
                line: i + 1,
                message: format!(
                    "column 2 (% gait cycle) is {percent}: must increase from row to row within 0–100"
                ),
            });
        }
        out.percent.push(percent);
        out.angles[0].push(num(4)? * deg);
        out.angles[1].push(-num(5)? * deg);
        out.angles[2].push(num(6)? * deg);
        out.moments_per_kg[0].push(-num(9)?);
        out.moments_per_kg[1].push(num(10)?);
        out.moments_per_kg[2].push(-num(11)?);
    }
    if out.percent.len() < 2 {
        return Err(WinterError::Parse {
            path: p,
            line: 0,
            message: "no data rows (expected rows starting with a sample number)".into(),
        });
    }
    Ok(out)
}
