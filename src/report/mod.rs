//! `brash report STUDY_DIR`: a study's report — one HTML page and a Markdown file beside it,
//! with SVG figures drawn by the project's own code, in the paper's order (Figs. 5–7, 9–12 and
//! Table 2), the paper's printed Table 2 beside brash's and its trends checked with numbers.
//!
//! Written at the end of every `brash study`, and again from the study's directory by
//! `brash report` (it reads `study.json` and the runs' recordings; nothing is run).

pub mod data;
pub mod figures;
pub mod paper;
mod sections;

use std::path::Path;
use std::process::ExitCode;

use crate::error::CliError;
use crate::study::StudyResult;

/// The report's figure files, in the order they appear.
pub const FIGURES: [&str; 8] = [
    "fig05-ice-load.svg",
    "fig06-mean-load.svg",
    "fig07-amplitude-pdf.svg",
    "fig09-stress.svg",
    "fig10-mean-stress.svg",
    "table2-damage.svg",
    "fig11-error-rate.svg",
    "fig12-rule.svg",
];

/// `brash report DIR`.
pub fn report(dir: &Path) -> Result<ExitCode, CliError> {
    let json = dir.join("study.json");
    let text = std::fs::read_to_string(&json).map_err(|e| {
        CliError::Input(format!(
            "{}: cannot read it ({e}); give a study's directory (brash study writes study.json there)",
            json.display()
        ))
    })?;
    let result: StudyResult = serde_json::from_str(&text)
        .map_err(|e| CliError::Input(format!("{}: {e}", json.display())))?;
    write(dir, &result)?;
    eprintln!("brash report: {}", dir.join("report.html").display());
    Ok(ExitCode::SUCCESS)
}

/// Writes `report.html`, `report.md` and the figures into `dir`.
pub fn write(dir: &Path, result: &StudyResult) -> Result<(), CliError> {
    let mut runs = Vec::new();
    for r in &result.runs {
        runs.push(data::read(&r.recording)?);
    }
    let doc = sections::build(dir, result, &runs)?;
    crate::study::runner::write_atomically(&dir.join("report.md"), &doc.markdown())?;
    crate::study::runner::write_atomically(&dir.join("report.html"), &doc.html())?;
    Ok(())
}

/// A report as blocks, written out as Markdown and as HTML.
#[derive(Debug, Default)]
pub struct Document {
    /// The blocks, in order.
    pub blocks: Vec<Block>,
}

/// One block of the report.
#[derive(Debug, Clone)]
pub enum Block {
    /// A heading (level 1–3).
    Heading(u8, String),
    /// A paragraph of plain text.
    Text(String),
    /// A table: header and rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure file in the report's directory, with its caption.
    Figure(String, String),
    /// A list of items.
    List(Vec<String>),
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Document {
    /// Adds a block.
    pub fn push(&mut self, b: Block) {
        self.blocks.push(b);
    }

    /// The report as Markdown.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(level, t) => {
                    out.push_str(&format!("{} {t}\n\n", "#".repeat(*level as usize)))
                }
                Block::Text(t) => out.push_str(&format!("{t}\n\n")),
                Block::Table(header, rows) => {
                    // A cell's own '|' would end the cell.
                    let row = |cells: &[String]| {
                        let cells: Vec<String> =
                            cells.iter().map(|c| c.replace('|', "\\|")).collect();
                        format!("| {} |\n", cells.join(" | "))
                    };
                    out.push_str(&row(header));
                    out.push_str(&format!("|{}\n", "---|".repeat(header.len())));
                    for r in rows {
                        out.push_str(&row(r));
                    }
                    out.push('\n');
                }
                Block::Figure(file, caption) => {
                    out.push_str(&format!("![{caption}]({file})\n\n*{caption}*\n\n"))
                }
                Block::List(items) => {
                    for i in items {
                        out.push_str(&format!("- {i}\n"));
                    }
                    out.push('\n');
                }
            }
        }
        out
    }

    /// The report as one HTML page (the figures as images beside it).
    pub fn html(&self) -> String {
        let title = self
            .blocks
            .iter()
            .find_map(|b| match b {
                Block::Heading(1, t) => Some(t.clone()),
                _ => None,
            })
            .unwrap_or_else(|| "brash report".into());
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\nbody {{ font-family: sans-serif; max-width: 980px; margin: 2em auto; color: #222; line-height: 1.45; }}\ntable {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}\nth, td {{ border: 1px solid #bbb; padding: 3px 8px; text-align: right; }}\nth {{ background: #eee; }}\ntd:first-child, th:first-child {{ text-align: left; }}\nfigure {{ margin: 1.5em 0; }}\nfigure img {{ width: 100%; border: 1px solid #ddd; }}\nfigcaption {{ font-style: italic; font-size: 0.9em; }}\n.bad {{ color: #b00; font-weight: bold; }}\n</style>\n</head>\n<body>\n",
            escape(&title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(level, t) => {
                    out.push_str(&format!("<h{level}>{}</h{level}>\n", escape(t)))
                }
                Block::Text(t) => out.push_str(&format!("<p>{}</p>\n", escape(t))),
                Block::Table(header, rows) => {
                    out.push_str("<table>\n<tr>");
                    for h in header {
                        out.push_str(&format!("<th>{}</th>", escape(h)));
                    }
                    out.push_str("</tr>\n");
                    for r in rows {
                        out.push_str("<tr>");
                        for c in r {
                            let class = if c.contains("NOT met") || c.contains("INVALID") {
                                " class=\"bad\""
                            } else {
                                ""
                            };
                            out.push_str(&format!("<td{class}>{}</td>", escape(c)));
                        }
                        out.push_str("</tr>\n");
                    }
                    out.push_str("</table>\n");
                }
                Block::Figure(file, caption) => out.push_str(&format!(
                    "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                    escape(file),
                    escape(caption),
                    escape(caption)
                )),
                Block::List(items) => {
                    out.push_str("<ul>\n");
                    for i in items {
                        out.push_str(&format!("<li>{}</li>\n", escape(i)));
                    }
                    out.push_str("</ul>\n");
                }
            }
        }
        out.push_str("</body>\n</html>\n");
        out
    }
}
