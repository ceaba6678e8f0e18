//! `--spec PROP=v1,v2,…`: mapping specifications typed on the command line.

use anyhow::Result;
use siams_env::TaskEnv;
use siams_spec::SymbolSpec;

use crate::output::bad_input;

/// Reads every `PROP=v1,v2,…` argument into a spec for `env`'s proposition `PROP`: the values
/// in the field order of the proposition's spec kind, checked against `env`'s ranges. A bad
/// argument is an error naming it; nothing is applied here.
pub fn parse_specs(args: &[String], env: &TaskEnv) -> Result<Vec<(String, SymbolSpec)>> {
    let mut specs: Vec<(String, SymbolSpec)> = Vec::with_capacity(args.len());
    for arg in args {
        let bad = |why: String| bad_input(format!("--spec {arg}: {why}"));
        let Some((prop, values)) = arg.split_once('=') else {
            return Err(bad(
                "expected PROP=v1,v2,… (e.g. check_letter_left=2.5,30,1)".into(),
            ));
        };
        let prop = prop.trim();
        let kind = env.spec(prop).map_err(|e| bad(e.to_string()))?.kind();
        let values: Vec<f32> = values
            .split(',')
            .map(|v| {
                v.trim()
                    .parse::<f32>()
                    .map_err(|_| bad(format!("`{}` is not a number", v.trim())))
            })
            .collect::<Result<_>>()?;
        let spec = SymbolSpec::from_values(kind, &values).map_err(|e| bad(e.to_string()))?;
        spec.validate(env.ranges())
            .map_err(|e| bad(e.to_string()))?;
        if specs.iter().any(|(p, _)| p == prop) {
            return Err(bad(format!("`{prop}` is given twice")));
        }
        specs.push((prop.to_owned(), spec));
    }
    Ok(specs)
}

#[cfg(test)]
mod tests {
    use siams_env::{ObsMode, Scenario};

    use super::*;

    #[test]
    fn specs_parse_in_field_order_and_bad_ones_name_themselves() {
        let env = TaskEnv::new(Scenario::Nav1, ObsMode::State).unwrap();
        let specs = parse_specs(&["check_letter_left=2.5, 30,1".into()], &env).unwrap();
        assert!(matches!(specs[0].1, SymbolSpec::Area(a) if a.theta_deg == 30.0 && a.d == 2.5));
        let err = |arg: &str| parse_specs(&[arg.into()], &env).unwrap_err().to_string();
        assert!(err("check_letter_left").contains("PROP=v1"));
        assert!(err("read_meter=0.4,0,0,0.15").contains("read_meter"));
        assert!(err("check_letter_left=2.5,x,1").contains("`x` is not a number"));
        assert!(err("check_letter_left=2.5,30").contains("3 values"));
        assert!(err("check_letter_left=9,30,1").contains("outside"));
        let twice = parse_specs(
            &[
                "check_letter_left=2,0,1".into(),
                "check_letter_left=3,0,1".into(),
            ],
            &env,
        );
        assert!(twice.unwrap_err().to_string().contains("twice"));
    }
}
