//! Which simulated lab an evaluation's runs are made in (`inhand eval --lab`): the lab as it is
//! (the scenarios' own `[camera]` and `[sim]` tables over the defaults: the arms in view, the
//! camera off its calibrated pose, the Kinect v2's artefacts, pushes that obey friction), or the
//! same lab with all of those turned off, so that a paired evaluation on the same tasks and seeds
//! says what they cost (issue 16).

use super::task_file::subtable;
use toml::{Table, Value};

/// The lab of every run of an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lab {
    /// The scenarios as they are, over the defaults of the lab as it is.
    #[default]
    Realistic,
    /// Only the grippers in view, a perfectly calibrated camera without time-of-flight
    /// artefacts (noise and grazing-angle dropouts stay), pushes that never slide.
    Ideal,
}

impl Lab {
    /// The name `--lab` takes.
    pub fn as_str(self) -> &'static str {
        match self {
            Lab::Realistic => "realistic",
            Lab::Ideal => "ideal",
        }
    }

    /// What `summary.md` says of it.
    pub fn label(self) -> &'static str {
        match self {
            Lab::Realistic => "the lab as it is (arms in view, calibration error, Kinect v2 artefacts, push friction)",
            Lab::Ideal => "the ideal lab (grippers only in view, exact calibration, no artefacts, no push friction)",
        }
    }

    /// Sets a task scenario's keys for this lab (`table` is the whole scenario): nothing for the
    /// realistic lab; for the ideal one, the keys that turn each realistic feature off, written
    /// out so that the task file says which lab it is. Refused when `[camera]`, its `artefacts`
    /// or `[sim]` is not a table.
    pub fn apply(self, table: &mut Table) -> Result<(), String> {
        if self == Lab::Realistic {
            return Ok(());
        }
        let camera = subtable(table, "camera")?;
        camera.insert("calibration_error_m".into(), Value::Float(0.0));
        camera.insert("calibration_error_deg".into(), Value::Float(0.0));
        camera.insert("render_arms".into(), Value::Boolean(false));
        let artefacts = subtable(camera, "artefacts")?;
        for key in ["flying_pixel_probability", "multipath_gain", "multipath_max_m", "temporal_jitter_m"] {
            artefacts.insert(key.into(), Value::Float(0.0));
        }
        subtable(table, "sim")?.insert("push_friction".into(), Value::Float(f64::INFINITY));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{CameraConfig, KinectArtefacts, SimConfig};

    #[test]
    fn the_ideal_lab_turns_every_realistic_feature_off_and_keeps_the_rest_of_the_scenario() {
        let text = "[camera]\neye_offset = [0.0, 0.0, 0.8]\n[camera.artefacts]\nmultipath_radius_px = 4\n[sim]\nslip = 0.2\n";
        let mut table: Table = toml::from_str(text).unwrap();
        Lab::Ideal.apply(&mut table).unwrap();
        let camera: CameraConfig = table["camera"].clone().try_into().unwrap();
        let sim: SimConfig = table["sim"].clone().try_into().unwrap();
        assert_eq!((camera.calibration_error_m, camera.calibration_error_deg, camera.render_arms), (0.0, 0.0, false));
        assert_eq!(camera.artefacts, KinectArtefacts { multipath_radius_px: 4, ..KinectArtefacts::none() });
        assert_eq!(camera.eye_offset, [0.0, 0.0, 0.8]);
        assert_eq!((sim.push_friction, sim.slip), (f64::INFINITY, 0.2));
        // The realistic lab leaves the scenario as it is.
        let mut realistic: Table = toml::from_str(text).unwrap();
        Lab::Realistic.apply(&mut realistic).unwrap();
        assert_eq!(realistic, toml::from_str::<Table>(text).unwrap());
    }
}
