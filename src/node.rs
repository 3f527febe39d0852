//! `brash node KIND …`: the process `main` of the built-in node kinds. The launcher starts every
//! built-in node as a separate process of this same executable.

use std::process::ExitCode;

use brash_runtime::run_node;

/// Git revision and crate versions of this build, for the recording's metadata.
pub fn provenance() -> brash_recorder::Provenance {
    brash_recorder::Provenance {
        git_revision: env!("BRASH_GIT_REVISION").to_string(),
        crate_versions: env!("BRASH_CRATE_VERSIONS").to_string(),
    }
}

/// Runs built-in node `kind` with the node arguments `args`.
pub fn run(kind: &str, args: Vec<String>) -> ExitCode {
    match kind {
        "recorder" => run_node(args, |ctx| brash_recorder::run(ctx, &provenance())),
        "player" => run_node(args, brash_player::run),
        "fatigue" => run_node(args, brash_fatigue::node::run),
        "dem" => run_node(args, brash_dem::node::run),
        "coupler" => run_node(args, brash_coupler::node::run),
        "fem" => run_node(args, brash_fem::node::run),
        "fluid" => run_node(args, brash_fluid::node::run),
        other => {
            let kinds: Vec<_> = brash_launch::BUILTIN_KINDS.iter().map(|k| k.name).collect();
            eprintln!(
                "brash node: unknown node kind '{other}' (kinds: recorder, {})",
                kinds.join(", ")
            );
            ExitCode::from(2)
        }
    }
}
