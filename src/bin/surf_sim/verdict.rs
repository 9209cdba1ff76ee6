//! `validate`'s verdicts: each case's checks against the limits its tests assert
//! (`surf_env::tools::validation::limits`), and the closing summary.

/// A case's verdict: the checks of its tolerance, each with what it measured against what
/// its test asserts. No checks: the case has no tolerance and is reported only.
pub struct Verdict {
    case: String,
    checks: Vec<(bool, String)>,
}

impl Verdict {
    pub fn new(case: &str) -> Self {
        Self {
            case: case.to_string(),
            checks: vec![],
        }
    }

    /// Records one check: `pass`, and what was measured against which limit.
    pub fn check(&mut self, pass: bool, what: String) {
        self.checks.push((pass, what));
    }

    fn failed(&self) -> bool {
        self.checks.iter().any(|(pass, _)| !pass)
    }

    /// `PASS`, `FAIL` or `REPORTED` (no tolerance).
    fn word(&self) -> &'static str {
        match (self.checks.is_empty(), self.failed()) {
            (true, _) => "REPORTED",
            (false, true) => "FAIL",
            (false, false) => "PASS",
        }
    }

    /// The verdict line and one line per check (failed ones marked).
    fn text(&self) -> String {
        let mut text = format!("  verdict: {} {}", self.case, self.word());
        if self.checks.is_empty() {
            text += " (no tolerance: reported only)";
        }
        for (pass, what) in &self.checks {
            text += &format!("\n    {} {what}", if *pass { "ok  " } else { "FAIL" });
        }
        text
    }

    /// Prints the verdict and returns it.
    pub fn printed(self) -> Self {
        println!("{}", self.text());
        self
    }
}

/// The closing summary, and whether any case failed.
pub fn summary(verdicts: &[Verdict]) -> (String, bool) {
    let of = |word: &str| -> Vec<&str> {
        verdicts
            .iter()
            .filter(|v| v.word() == word)
            .map(|v| v.case.as_str())
            .collect()
    };
    let (pass, fail, reported) = (of("PASS"), of("FAIL"), of("REPORTED"));
    let list = |cases: &[&str]| {
        if cases.is_empty() {
            String::new()
        } else {
            format!(" ({})", cases.join(", "))
        }
    };
    let text = format!(
        "validate: {} cases: {} PASS{}, {} FAIL{}, {} reported only{}",
        verdicts.len(),
        pass.len(),
        list(&pass),
        fail.len(),
        list(&fail),
        reported.len(),
        list(&reported)
    );
    (text, !fail.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_check_fails_the_case_and_the_summary_lists_it() {
        let mut pass = Verdict::new("hydrostatic_2d");
        pass.check(true, "interior max error 1.2 % (limit < 5 %)".into());
        let mut fail = Verdict::new("dam_break_2d");
        fail.check(true, "front RMS 14.5 % (limit < 15 %)".into());
        fail.check(false, "column height RMS 4.0 % (limit < 3.5 %)".into());
        let reported = Verdict::new("buchner_dam_break_2d");
        assert_eq!(
            (pass.word(), fail.word(), reported.word()),
            ("PASS", "FAIL", "REPORTED")
        );
        assert!(fail.text().contains("    FAIL column height RMS"));
        let (text, failed) = summary(&[pass, fail, reported]);
        assert!(failed);
        assert_eq!(
            text,
            "validate: 3 cases: 1 PASS (hydrostatic_2d), 1 FAIL (dam_break_2d), 1 reported only (buchner_dam_break_2d)"
        );
        let (_, failed) = summary(&[Verdict::new("buchner_dam_break_2d")]);
        assert!(!failed);
    }
}
