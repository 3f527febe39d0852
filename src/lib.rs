//! # brash — the command-line application as a library
//!
//! The `brash` binary (`src/main.rs`) only parses and maps errors to exit codes; what each command
//! does lives here, so that benchmarks and tests can drive it too:
//!
//! * [`launcher`] — `brash run`: start, watch and stop the node processes of a plan;
//! * [`launch_edit`] — a launch file's keys set before it is resolved (derived runs);
//! * [`study`] — `brash study`: Table 1's sub-conditions of a scene, run and totalled;
//! * [`report`] — `brash report`: a study's HTML and Markdown report with its figures;
//! * [`replay`] — `brash replay`: feed a recording into one node and check its outputs;
//! * [`inspect`] — `brash inspect`: what a recording holds, CSV export;
//! * [`import`] — `brash import`: a measured series into a recording;
//! * [`check`] — the built-in nodes' parameters checked before any process starts;
//! * [`scene`] — the scene the nodes share, resolved from the DEM node's parameters;
//! * [`converge`] — `brash converge`: the damage against the load interval and another knob;
//! * [`assess`] — the FEM and fatigue stages in memory on a recording's panel loads;
//! * [`plots`] — the plots brash draws (SVG);
//! * [`fatigue_cli`] — `brash fatigue count|damage`: the fatigue stage on a CSV series;
//! * [`series`] — reading a CSV time series;
//! * [`node`] — `brash node KIND`: the process `main` of the built-in node kinds.

#![warn(missing_docs)]

pub mod assess;
pub mod check;
pub mod cli;
pub mod converge;
pub mod error;
pub mod fatigue_cli;
pub mod frame;
pub mod import;
pub mod inspect;
pub mod launch_edit;
pub mod launcher;
pub mod node;
pub mod plots;
pub mod replay;
pub mod report;
pub mod scene;
pub mod study;
