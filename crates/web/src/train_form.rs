//! The training panel's form as the page builds it ([`train_form_fields`]): each control, the
//! `TrainConfig` field it sets, what it takes — a whole or a real number, or one of a select's
//! options, whose values are the config's own (serde's names of the Rust variants) — and
//! whether it may stay empty or applies to one scenario only. The page fills its selects and
//! reads and writes a config by this list (web/train-form.js), so no field path, option value
//! or label of the form is written in the page. The defaults are [`crate::train::form_defaults`].

use serde::Serialize;
use siams_env::{ObsMode, Scenario};
use siams_policy::{GaussianStd, Method};
use siams_train::CurriculumKind;

/// One control of the form.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormField {
    /// The control's element id in the page (`train-envs`).
    pub control: &'static str,
    /// Where its value goes in the TrainConfig (`["ppo", "envs"]`).
    pub path: &'static [&'static str],
    /// What it takes.
    pub value: FieldValue,
    /// Whether it may stay empty: the config then gets the scenario's default.
    pub optional: bool,
    /// The one scenario it applies to (`None`: every one); elsewhere it is not sent.
    pub scenario: Option<Scenario>,
}

/// What a [`FormField`] takes.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FieldValue {
    /// A whole number, at least 0.
    Whole,
    /// A real number, at least 0.
    Real,
    /// One of these options.
    Choice {
        /// The select's options, in order.
        options: Vec<FormOption>,
    },
}

/// An option of a select: the config's value and what the select shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormOption {
    /// The value as the config holds it (`soft_module`).
    pub value: String,
    /// What the select shows.
    pub label: &'static str,
}

/// What the method select shows for `method`.
fn method_label(method: Method) -> &'static str {
    match method {
        Method::Siams => "SIAMS (FiLM)",
        Method::Naive => "Naive",
        Method::Care => "CARE",
        Method::SoftModule => "Soft-Module",
    }
}

/// What the curriculum select shows for `kind`.
fn curriculum_label(kind: CurriculumKind) -> &'static str {
    match kind {
        CurriculumKind::Symbol => "Symbol number",
        CurriculumKind::Anti => "Anti (most symbols first)",
        CurriculumKind::None => "None (all levels)",
    }
}

/// What the observation select shows for `obs`.
fn obs_label(obs: ObsMode) -> &'static str {
    match obs {
        ObsMode::State => "State (fast: the world as numbers)",
        ObsMode::Pixels => "Pixels (80×60 camera, slow on a CPU)",
    }
}

/// What the arm's σ select shows for `std`.
fn gaussian_std_label(std: GaussianStd) -> &'static str {
    match std {
        GaussianStd::StateIndependent => "learned, the same in every state",
        GaussianStd::Bounded => "bounded (LTL2Action)",
    }
}

/// The options of a select over `values`, each value as serde writes it in a config.
fn options<T: Serialize + Copy>(values: &[T], label: fn(T) -> &'static str) -> FieldValue {
    let options = values
        .iter()
        .map(|&v| FormOption {
            value: serde_json::to_value(v)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default(),
            label: label(v),
        })
        .collect();
    FieldValue::Choice { options }
}

/// A field of every scenario that must be filled.
fn field(control: &'static str, path: &'static [&'static str], value: FieldValue) -> FormField {
    FormField {
        control,
        path,
        value,
        optional: false,
        scenario: None,
    }
}

/// Every control of the form that sets a TrainConfig field, in the form's order (the scenario
/// select is filled from [`crate::presentation::scenario_choices`]).
pub fn train_form_fields() -> Vec<FormField> {
    use FieldValue::{Real, Whole};
    vec![
        field(
            "train-method",
            &["method"],
            options(&Method::ALL, method_label),
        ),
        field(
            "train-curriculum",
            &["curriculum"],
            options(&CurriculumKind::ALL, curriculum_label),
        ),
        field("train-obs", &["obs"], options(&ObsMode::ALL, obs_label)),
        field("train-seed", &["seed"], Whole),
        field("train-envs", &["ppo", "envs"], Whole),
        field("train-steps", &["ppo", "steps"], Whole),
        field("train-lr", &["ppo", "lr"], Real),
        field("train-epochs", &["ppo", "epochs"], Whole),
        field("train-minibatch", &["ppo", "minibatch_size"], Whole),
        field("train-workers", &["ppo", "shards"], Whole),
        FormField {
            optional: true,
            ..field("train-entropy", &["ppo", "entropy_coef"], Real)
        },
        FormField {
            scenario: Some(Scenario::Arm),
            ..field(
                "train-gaussian-std",
                &["gaussian_std"],
                options(&GaussianStd::ALL, gaussian_std_label),
            )
        },
        field("train-test-every", &["test", "every_updates"], Whole),
        field("train-test-episodes", &["test", "episodes_per_task"], Whole),
        field("train-total", &["total_steps"], Whole),
    ]
}

#[cfg(test)]
mod tests {
    use serde_json::Value;
    use siams_train::TrainConfig;

    use super::*;

    /// `config`'s value at `path`.
    fn at<'a>(config: &'a Value, path: &[&str]) -> Option<&'a Value> {
        path.iter().try_fold(config, |v, key| v.get(key))
    }

    #[test]
    fn every_field_is_a_config_field_of_its_kind_and_every_option_reads_back() {
        let fields = train_form_fields();
        for scenario in Scenario::ALL {
            let defaults = crate::train::form_defaults(scenario.name()).unwrap();
            let json = serde_json::to_value(&defaults).unwrap();
            for field in fields
                .iter()
                .filter(|f| f.scenario.is_none_or(|s| s == scenario))
            {
                let value = at(&json, field.path).unwrap_or_else(|| {
                    panic!("{}: no {:?} in the config", field.control, field.path)
                });
                match &field.value {
                    FieldValue::Whole => assert!(value.is_u64(), "{}: {value}", field.control),
                    FieldValue::Real => assert!(value.is_number(), "{}: {value}", field.control),
                    FieldValue::Choice { options } => {
                        assert!(!options.is_empty());
                        assert!(
                            options
                                .iter()
                                .any(|o| value.as_str() == Some(o.value.as_str())),
                            "{}: the default {value} is an option",
                            field.control
                        );
                        for option in options {
                            let mut changed = json.clone();
                            let mut slot = &mut changed;
                            for key in field.path {
                                slot = slot.get_mut(*key).unwrap();
                            }
                            *slot = Value::from(option.value.clone());
                            let read: TrainConfig = serde_json::from_value(changed)
                                .unwrap_or_else(|e| panic!("{}: {e}", option.value));
                            let back = serde_json::to_value(&read).unwrap();
                            assert_eq!(
                                at(&back, field.path),
                                Some(&Value::from(option.value.clone()))
                            );
                        }
                    }
                }
            }
        }
        let controls: std::collections::BTreeSet<_> = fields.iter().map(|f| f.control).collect();
        assert_eq!(controls.len(), fields.len(), "one field a control");
    }
}
