//! The `vfmesh mesh …` command the page prints for the chosen threshold.

/// The pieces of the command line that remake the report's grid, for the page to print
/// `PROGRAM mesh INPUT ARGS… --threshold T -o OUTPUT`.
///
/// Give `input` and `args` as the user gave them to `vfmesh report` (the grid and input
/// options: `--cells 256`, `--cell-size`, `--bbox`, `--offset`, `--flip`, `--samples`, …),
/// so that the printed command computes the same fractions. Each piece is quoted for a POSIX
/// shell when needed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshCommand {
    /// The program, `vfmesh` by default.
    pub program: String,
    /// The input path.
    pub input: String,
    /// Options that define the grid and the fractions, in order.
    pub args: Vec<String>,
    /// The mesh file, `mesh.vtu` by default.
    pub output: String,
}

impl MeshCommand {
    /// `vfmesh mesh INPUT ARGS… --threshold T -o mesh.vtu`.
    pub fn new(
        input: impl Into<String>,
        args: impl IntoIterator<Item = impl Into<String>>,
    ) -> Self {
        MeshCommand {
            program: "vfmesh".into(),
            input: input.into(),
            args: args.into_iter().map(Into::into).collect(),
            output: "mesh.vtu".into(),
        }
    }

    /// The same command writing `output`.
    pub fn output(mut self, output: impl Into<String>) -> Self {
        self.output = output.into();
        self
    }

    /// The part before the threshold: `PROGRAM mesh INPUT ARGS… --threshold `.
    pub fn prefix(&self) -> String {
        let mut s = format!(
            "{} mesh {}",
            shell_quote(&self.program),
            shell_quote(&self.input)
        );
        for a in &self.args {
            s.push(' ');
            s.push_str(&shell_quote(a));
        }
        s.push_str(" --threshold ");
        s
    }

    /// The part after the threshold: ` -o OUTPUT`.
    pub fn suffix(&self) -> String {
        format!(" -o {}", shell_quote(&self.output))
    }

    /// The whole command for threshold `t`, printed as the page prints it: the shortest
    /// decimal that parses back to exactly `t` (so the CLI retains exactly the same cells).
    pub fn render(&self, t: f64) -> String {
        format!("{}{}{}", self.prefix(), format_threshold(t), self.suffix())
    }
}

/// The shortest decimal that reads back as exactly `t`, written as the page writes it
/// (JavaScript's `String(t)`): plain digits, or `1.5e-7` style below `1e-6`.
pub fn format_threshold(t: f64) -> String {
    if t != 0.0 && t.abs() < 1e-6 {
        format!("{t:e}")
    } else {
        format!("{t}")
    }
}

/// `s` quoted for a POSIX shell when it holds anything but `[A-Za-z0-9_./,:=+@%^-]`.
pub fn shell_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars().all(|c| {
            c.is_ascii_alphanumeric()
                || matches!(
                    c,
                    '_' | '.' | '/' | ',' | ':' | '=' | '+' | '@' | '%' | '^' | '-'
                )
        });
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_only_what_needs_it() {
        let c = MeshCommand::new(
            "fixtures/real/my bay.txt",
            ["--cells", "256x128", "--bbox", "-1,-1,2,2"],
        );
        assert_eq!(
            c.render(0.5),
            "vfmesh mesh 'fixtures/real/my bay.txt' --cells 256x128 --bbox -1,-1,2,2 --threshold 0.5 -o mesh.vtu"
        );
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn thresholds_read_back_exactly() {
        assert_eq!(format_threshold(1.5e-7), "1.5e-7");
        assert_eq!(format_threshold(1e-6), "0.000001");
        assert_eq!(format_threshold(0.5), "0.5");
        for t in [
            0.1 + 0.2,
            1.0 / 3.0,
            5e-324,
            0.999_999_999_999_999_9,
            1e-7,
            9.99e-7,
        ] {
            let s = format_threshold(t);
            assert_eq!(s.parse::<f64>().map(f64::to_bits), Ok(t.to_bits()), "{s}");
        }
    }
}
