//! Discrete actions on the command line: `--actions -10,0,10` for a system with one input,
//! `--actions -1.5:-1,0:0,1.5:1` (the inputs of one action joined by `:`) for several.

use rlcontrol::mdp::ActionList;

/// One action as given: its values, one per input of the system.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionArg(pub Vec<f64>);

impl std::str::FromStr for ActionArg {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        text.split(':')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()
            .map(ActionArg)
            .map_err(|_| {
                format!(
                    "'{text}' is not an action: a number, or one number per input joined by ':'"
                )
            })
    }
}

/// The list of the actions given.
pub fn action_list(actions: &[ActionArg]) -> rlcontrol::Result<ActionList> {
    let rows: Vec<Vec<f64>> = actions.iter().map(|a| a.0.clone()).collect();
    ActionList::vectors(&rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_scalars_and_pairs() {
        let pairs: Vec<ActionArg> = ["-1.5:-1", "0:0"]
            .iter()
            .map(|t| t.parse().unwrap())
            .collect();
        let list = action_list(&pairs).unwrap();
        assert_eq!(
            (list.len(), list.dimension(), list.get(0)),
            (2, 2, &[-1.5, -1.0][..])
        );
        let scalar: ActionArg = "-10".parse().unwrap();
        assert_eq!(
            action_list(&[scalar]).unwrap().as_scalars(),
            Some(&[-10.0][..])
        );
        assert!(
            "1:x"
                .parse::<ActionArg>()
                .unwrap_err()
                .contains("'1:x' is not an action")
        );
        let mixed = vec![ActionArg(vec![1.0]), ActionArg(vec![1.0, 2.0])];
        assert!(action_list(&mixed).is_err());
    }
}
