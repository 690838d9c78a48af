//! `cargo xtask repro-counterexamples`: the research note's section 4.2 (figures 4–7),
//! measured on our own pipeline.
//!
//! Each construction is exact geometry (closed counter-clockwise polygons, material on the
//! left); each run goes soup → exact (or `--samples K`) volume fractions → persistence
//! (Betti numbers at threshold 1/2, retained iff fraction `>=` 1/2), with the component
//! count cross-checked against `quadout`'s labels. Every claim of the note is checked and
//! gets a row (claim, measured, pass/fail) in `REPORT.md`; what we measured beyond, or
//! against, a claim is a *finding*, reported with its numbers. The exit status reflects the
//! note's claims only.
//!
//! Outputs (in `target/repro/` or `--out DIR`): `REPORT.md` (verdict, findings, a claims
//! table and data tables per figure), `summary.json` (the same numbers, floats rounded so
//! they do not depend on last-bit numerics), and `fig4_phase.svg`, `fig4_gaps.svg`,
//! `fig5_tilt*.svg`, `fig6_wedges.svg`, `fig7_joint.svg`, `fig7_two_joints.svg`.
//!
//! Deep refinement levels (figure 6 past level 3, figure 7 past level 7) run on *windows*:
//! a few cells at the fine size around the feature. Exact fractions are per-cell integrals,
//! so a window's cells are the whole grid's; each figure checks its windows against whole
//! grids at the levels where both are affordable.
//!
//! [`summary`] is the whole computation; the snapshot test below runs it on the default
//! parameters, so `cargo test -p xtask` reproduces `summary.json`.

mod fig4;
mod fig5;
mod fig6;
mod fig7;
mod pipeline;

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::Serialize;
use vfgrid::Method;

const USAGE: &str = "\
cargo xtask repro-counterexamples [--out DIR] [--samples K] [--expect-fail IDS]

  --out DIR     where REPORT.md, summary.json and the SVGs go (default: target/repro)
  --samples K   volume fractions by the note's k x k point sampling instead of exactly
  --expect-fail IDS
                claims (e.g. 6.2) known to fail, reported as findings: the exit status is
                non-zero only for other failures, or when a listed claim passes
";

/// What to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Params {
    /// How volume fractions are computed.
    pub method: Method,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            method: Method::Exact,
        }
    }
}

/// One of the note's claims, checked.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    /// Figure and number, e.g. `4.1`.
    pub id: String,
    /// The claim, in the note's words where possible.
    pub claim: String,
    /// What the pipeline measured.
    pub measured: String,
    /// Whether the measurement supports the claim.
    pub pass: bool,
}

/// One figure's results.
#[derive(Clone, Debug, Serialize)]
pub struct Figure {
    /// The note's figure number.
    pub figure: u32,
    /// Short title.
    pub title: String,
    /// The exact construction.
    pub construction: String,
    /// The note's claims, checked.
    pub claims: Vec<Claim>,
    /// What we found beyond (or against) the claims, with numbers.
    pub findings: Vec<String>,
    /// The measured numbers.
    pub data: serde_json::Value,
    /// Extra markdown for the report (tables, phase pictures).
    #[serde(skip)]
    pub markdown: String,
    /// SVG pictures: file name and document.
    #[serde(skip)]
    pub pictures: Vec<(String, String)>,
}

/// Everything `repro-counterexamples` measured.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// `exact` or `sampled k x k`.
    pub method: String,
    /// Threshold: a cell is retained iff its fraction is `>=` this.
    pub threshold: f64,
    /// True when every claim passes.
    pub all_claims_pass: bool,
    /// Per figure.
    pub figures: Vec<Figure>,
}

fn method_name(m: Method) -> String {
    match m {
        Method::Exact => "exact".into(),
        Method::Sampled { k } => format!("sampled {k} x {k}"),
        Method::Given => "given".into(),
    }
}

/// Runs every figure's constructions through the pipeline and checks the claims.
pub fn summary(params: &Params) -> anyhow::Result<Summary> {
    let figures = vec![
        fig4::run(params).context("figure 4")?,
        fig5::run(params).context("figure 5")?,
        fig6::run(params).context("figure 6")?,
        fig7::run(params).context("figure 7")?,
    ];
    let all_claims_pass = figures.iter().all(|f| f.claims.iter().all(|c| c.pass));
    Ok(Summary {
        method: method_name(params.method),
        threshold: pipeline::THRESHOLD,
        all_claims_pass,
        figures,
    })
}

/// `summary.json`: pretty JSON, floats already rounded by the figures.
pub fn summary_json(s: &Summary) -> String {
    let mut text = serde_json::to_string_pretty(s).expect("summary serialises");
    text.push('\n');
    text
}

/// `REPORT.md`.
pub fn report_markdown(s: &Summary, elapsed: Option<f64>) -> String {
    let mut md = String::from("# The note's section 4.2, measured\n\n");
    md.push_str(&format!(
        "Generated by `cargo xtask repro-counterexamples`. Volume fractions: **{}**; a cell is \
         retained iff its fraction is `>= {}`; components are those of the union of closed \
         retained squares (corner contact connects). Every count comes from \
         `dualcomplex::persistence` (Betti numbers at the threshold) and is cross-checked \
         against `quadout::defects::component_labels`.\n\n",
        s.method, s.threshold
    ));
    let total: usize = s.figures.iter().map(|f| f.claims.len()).sum();
    let passed: usize = s
        .figures
        .iter()
        .map(|f| f.claims.iter().filter(|c| c.pass).count())
        .sum();
    md.push_str(&format!(
        "**{passed} of {total} claims pass.** Claims are the note's; *findings* are what we \
         measured beyond or against them, and do not affect the exit status.\n\n"
    ));
    let failed: Vec<&Claim> = s
        .figures
        .iter()
        .flat_map(|f| &f.claims)
        .filter(|c| !c.pass)
        .collect();
    if failed.is_empty() {
        md.push_str(
            "**Verdict:** every claim of the note that we checked holds on our pipeline.\n\n",
        );
    } else {
        md.push_str("**Verdict:** our measurements contradict these claims of the note:\n\n");
        for c in &failed {
            md.push_str(&format!(
                "- **{}** {}: measured {}.\n",
                c.id, c.claim, c.measured
            ));
        }
        md.push_str("\nThe findings of each figure give the construction, the numbers and, where we have one, the reason.\n\n");
    }
    if s.method != "exact" {
        md.push_str(
            "**Sampled fractions.** Each cell's fraction is the mean winding number at k x k \
             points, so it differs from the exact one by up to about 1/k of a cell's share: \
             claims whose boundary is an exact fraction (4.1 and 4.2 at g = h/2 and g = h, the \
             exact 1/2, 5/9 and 7/18 of 7.3) can fail by sampling error alone, and ties at 1/2 \
             are broken by where the samples fall. Compare with the exact run (no `--samples`).\n\n",
        );
    }
    if let Some(t) = elapsed {
        md.push_str(&format!("Run time: {t:.1} s.\n\n"));
    }
    md.push_str("## Findings at a glance\n\n");
    for f in &s.figures {
        for x in &f.findings {
            md.push_str(&format!("- Figure {}: {x}\n", f.figure));
        }
    }
    md.push('\n');
    for f in &s.figures {
        md.push_str(&format!("## Figure {}: {}\n\n", f.figure, f.title));
        md.push_str(&format!("**Construction.** {}\n\n", f.construction));
        let rows: Vec<Vec<String>> = f
            .claims
            .iter()
            .map(|c| {
                vec![
                    c.id.clone(),
                    c.claim.clone(),
                    c.measured.clone(),
                    if c.pass { "pass" } else { "**FAIL**" }.into(),
                ]
            })
            .collect();
        md.push_str(&pipeline::table(
            &["#", "claim", "measured", "result"],
            &rows,
        ));
        md.push('\n');
        if !f.findings.is_empty() {
            md.push_str("**Findings.**\n\n");
            for x in &f.findings {
                md.push_str(&format!("- {x}\n"));
            }
            md.push('\n');
        }
        md.push_str(&f.markdown);
        if !f.pictures.is_empty() {
            md.push_str("Pictures: ");
            let names: Vec<String> = f
                .pictures
                .iter()
                .map(|(n, _)| format!("[`{n}`]({n})"))
                .collect();
            md.push_str(&names.join(", "));
            md.push_str("\n\n");
        }
    }
    md
}

/// Writes REPORT.md, summary.json and the pictures into `out`.
pub fn write_outputs(s: &Summary, out: &Path, elapsed: Option<f64>) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let put = |name: &str, text: &str| -> anyhow::Result<()> {
        let path = out.join(name);
        quadout::write_atomically(&path, |w| {
            w.write_all(text.as_bytes())?;
            Ok(())
        })
        .with_context(|| format!("writing {}", path.display()))
    };
    put("REPORT.md", &report_markdown(s, elapsed))?;
    put("summary.json", &summary_json(s))?;
    for f in &s.figures {
        for (name, svg) in &f.pictures {
            put(name, svg)?;
        }
    }
    Ok(())
}

/// The task: parse arguments, run, write, and fail when a claim fails.
pub fn run(args: &[String], root: &Path) -> anyhow::Result<()> {
    let mut out: PathBuf = root.join("target").join("repro");
    let mut params = Params::default();
    let mut expected_failures: Vec<String> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => {
                let dir = it.next().context("--out needs a directory")?;
                out = PathBuf::from(dir);
            }
            "--samples" => {
                let k = it.next().context("--samples needs a number")?;
                let k: usize = k
                    .parse()
                    .ok()
                    .filter(|&k| k >= 1)
                    .with_context(|| format!("--samples: `{k}` is not a positive integer"))?;
                params.method = Method::Sampled { k };
            }
            "--expect-fail" => {
                let ids = it
                    .next()
                    .context("--expect-fail needs claim ids, e.g. 6.2")?;
                expected_failures.extend(ids.split(',').map(|id| id.trim().to_string()));
            }
            "-h" | "--help" => {
                print!("{USAGE}");
                return Ok(());
            }
            other => bail!("repro-counterexamples: unknown argument `{other}`\n\n{USAGE}"),
        }
    }
    let start = std::time::Instant::now();
    let s = summary(&params)?;
    let elapsed = start.elapsed().as_secs_f64();
    write_outputs(&s, &out, Some(elapsed))?;
    for f in &s.figures {
        for c in &f.claims {
            println!(
                "{} {:>5}  {}",
                if c.pass { "pass" } else { "FAIL" },
                c.id,
                c.claim
            );
        }
        for x in &f.findings {
            println!("finding (figure {}): {x}", f.figure);
        }
    }
    println!(
        "wrote {} ({elapsed:.1} s, {})",
        out.join("REPORT.md").display(),
        s.method
    );
    let failed: Vec<&str> = s
        .figures
        .iter()
        .flat_map(|f| f.claims.iter())
        .filter(|c| !c.pass)
        .map(|c| c.id.as_str())
        .collect();
    let unexpected: Vec<&str> = failed
        .iter()
        .copied()
        .filter(|id| !expected_failures.iter().any(|e| e == id))
        .collect();
    let stale: Vec<&str> = expected_failures
        .iter()
        .map(String::as_str)
        .filter(|e| !failed.contains(e))
        .collect();
    if !stale.is_empty() {
        bail!(
            "claims {stale:?} were expected to fail (--expect-fail) but pass; see {}",
            out.join("REPORT.md").display()
        );
    }
    if !unexpected.is_empty() {
        bail!(
            "claims {unexpected:?} of the note failed; see {}",
            out.join("REPORT.md").display()
        );
    }
    if !failed.is_empty() {
        println!("claims {failed:?} fail as expected (--expect-fail): findings, see REPORT.md");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    // See: issue 6. The same function and parameters as `cargo xtask repro-counterexamples`,
    // so this snapshot is target/repro/summary.json.
    #[test]
    fn repro_counterexamples_summary() {
        let s = summary(&Params::default()).expect("the repro runs");
        insta::assert_snapshot!("summary.json", summary_json(&s));
        // Claim 6.2 (the band [1/2, 1] cot alpha) is contradicted at its lower end by a few
        // per cent; see REPORT.md. Any other change of verdict must be looked at.
        let failed: Vec<&str> = s
            .figures
            .iter()
            .flat_map(|f| &f.claims)
            .filter(|c| !c.pass)
            .map(|c| c.id.as_str())
            .collect();
        assert_eq!(failed, ["6.2"]);
    }
}
