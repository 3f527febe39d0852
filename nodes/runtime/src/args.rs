//! The command line every node process is started with.

use std::path::PathBuf;

use crate::RuntimeError;

/// `--plan PLAN.json --node NAME --session TOKEN`, as the launcher passes them.
#[derive(Debug, Clone)]
pub struct NodeArgs {
    /// The resolved run plan (JSON).
    pub plan: PathBuf,
    /// This node's name in the plan.
    pub node: String,
    /// The run's session token.
    pub session: String,
}

impl NodeArgs {
    /// Parses the arguments after the program name.
    pub fn parse(args: impl IntoIterator<Item = String>) -> Result<NodeArgs, RuntimeError> {
        let (mut plan, mut node, mut session) = (None, None, None);
        let mut it = args.into_iter();
        while let Some(flag) = it.next() {
            let slot = match flag.as_str() {
                "--plan" => &mut plan,
                "--node" => &mut node,
                "--session" => &mut session,
                other => {
                    return Err(RuntimeError::Usage(format!(
                        "unexpected argument '{other}'"
                    )));
                }
            };
            *slot = Some(
                it.next()
                    .ok_or_else(|| RuntimeError::Usage(format!("{flag} needs a value")))?,
            );
        }
        Ok(NodeArgs {
            plan: plan
                .ok_or_else(|| RuntimeError::Usage("missing --plan".into()))?
                .into(),
            node: node.ok_or_else(|| RuntimeError::Usage("missing --node".into()))?,
            session: session.ok_or_else(|| RuntimeError::Usage("missing --session".into()))?,
        })
    }

    /// The arguments as passed to a node process.
    pub fn to_args(&self) -> Vec<String> {
        vec![
            "--plan".into(),
            self.plan.display().to_string(),
            "--node".into(),
            self.node.clone(),
            "--session".into(),
            self.session.clone(),
        ]
    }
}
