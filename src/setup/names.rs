//! One spelling per setup choice: `Display` prints what `FromStr` (and the setup reader)
//! accepts. Parameters use the setup's key names (`butterworth lowpass_hz=6 filter_order=4`).

use super::{FilterChoice, StrengthChoice};
use crate::muscle::opensim::OpensimConvention;
use crate::recruit::names::{NameError, split_spec, take_params};
use std::fmt;
use std::str::FromStr;

impl fmt::Display for StrengthChoice {
    /// `constant`, `virtual-muscle`, `hill`, `opensim` or `opensim-as-released`, as
    /// `[recruitment] strength`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            StrengthChoice::Constant => "constant",
            StrengthChoice::VirtualMuscle => "virtual-muscle",
            StrengthChoice::Hill => "hill",
            StrengthChoice::OpenSim(OpensimConvention::Corrected) => "opensim",
            StrengthChoice::OpenSim(OpensimConvention::AsReleased) => "opensim-as-released",
        })
    }
}

impl FromStr for StrengthChoice {
    type Err = NameError;
    fn from_str(s: &str) -> Result<Self, NameError> {
        match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "constant" => Ok(StrengthChoice::Constant),
            "virtual-muscle" => Ok(StrengthChoice::VirtualMuscle),
            "hill" => Ok(StrengthChoice::Hill),
            "opensim" => Ok(StrengthChoice::OpenSim(OpensimConvention::Corrected)),
            "opensim-as-released" => Ok(StrengthChoice::OpenSim(OpensimConvention::AsReleased)),
            _ => Err(NameError(format!(
                "strength '{s}' is not one of constant, virtual-muscle, hill, opensim, opensim-as-released"
            ))),
        }
    }
}

impl fmt::Display for FilterChoice {
    /// `none`, `butterworth lowpass_hz=F filter_order=N` or `opensim lowpass_hz=F`, as
    /// `[motion] filter`, `lowpass_hz`, `filter_order`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FilterChoice::None => f.write_str("none"),
            FilterChoice::Butterworth { cutoff_hz, order } => {
                write!(f, "butterworth lowpass_hz={cutoff_hz} filter_order={order}")
            }
            FilterChoice::OpenSim { cutoff_hz } => write!(f, "opensim lowpass_hz={cutoff_hz}"),
        }
    }
}

impl FromStr for FilterChoice {
    type Err = NameError;
    /// Parses what `Display` prints; `lowpass_hz` is required with `butterworth` (as in a
    /// setup), `filter_order` defaults to 4 and the OpenSim cut-off to 6 Hz.
    fn from_str(s: &str) -> Result<Self, NameError> {
        let what = "filter";
        let (name, params) = split_spec(what, s)?;
        match name.as_str() {
            "none" => {
                take_params(what, s, &params, [])?;
                Ok(FilterChoice::None)
            }
            "butterworth" => {
                let [hz, order] = take_params(
                    what,
                    s,
                    &params,
                    [("lowpass_hz", f64::NAN), ("filter_order", 4.0)],
                )?;
                if !(hz.is_finite() && hz > 0.0) {
                    return Err(NameError(format!(
                        "filter '{s}': butterworth needs lowpass_hz=F with F > 0 Hz"
                    )));
                }
                if !(order >= 2.0 && order.fract() == 0.0 && order % 2.0 == 0.0) {
                    return Err(NameError(format!(
                        "filter '{s}': filter_order must be an even number ≥ 2"
                    )));
                }
                Ok(FilterChoice::Butterworth {
                    cutoff_hz: hz,
                    order: order as usize,
                })
            }
            "opensim" => {
                let [hz] = take_params(what, s, &params, [("lowpass_hz", 6.0)])?;
                if !(hz.is_finite() && hz > 0.0) {
                    return Err(NameError(format!(
                        "filter '{s}': lowpass_hz must be > 0 Hz"
                    )));
                }
                Ok(FilterChoice::OpenSim { cutoff_hz: hz })
            }
            _ => Err(NameError(format!(
                "filter '{s}' is not one of none, butterworth, opensim"
            ))),
        }
    }
}
