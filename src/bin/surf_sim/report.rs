//! The baseline's report (`surf-sim baseline`): one row per target Z~ with its positional error
//! (4.1), the table printed and written as `results.md` with the mean over the targets (4.2),
//! `results.csv`, and the per-target board CSV.

use surf_env::board::{mean_over_targets, EpisodeResult, Outcome};

/// What the whole baseline ran: the table's heading and the CSV's first two columns.
#[derive(Clone, Debug, PartialEq)]
pub struct BaselineRun {
    pub scene: String,
    pub dimension: usize,
    /// The numerics in words: the profile, and the artificial viscosity where it is on.
    pub numerics: String,
    /// The control mode as the command line spells it (`ode`, `none`, `constant`).
    pub mode: String,
    /// Seconds of control after the release.
    pub duration: f64,
    /// The board's release time: the length of the relaxation.
    pub release_time: f64,
    /// Whether the relaxed flow was read from the cache instead of computed.
    pub cached: bool,
    pub relax_wall_seconds: f64,
}

/// One target's controlled run.
#[derive(Clone, Debug, PartialEq)]
pub struct BaselineRow {
    pub target_z: f64,
    /// (4.1) over the run; NaN where the run has no target.
    pub positional_error: f64,
    pub outcome: Outcome,
    /// Controlled time reached: `steps` SPH steps of dt.
    pub end_time: f64,
    pub steps: usize,
    pub wall_seconds: f64,
}

impl BaselineRow {
    /// The row of `result`, the run at `target_z` with SPH step `dt`.
    pub fn new(target_z: f64, result: &EpisodeResult, dt: f64) -> Self {
        // z holds the release sample and one per step.
        let steps = result.z.len().saturating_sub(1);
        Self {
            target_z,
            positional_error: result.positional_error.unwrap_or(f64::NAN),
            outcome: result.outcome.clone(),
            end_time: steps as f64 * dt,
            steps,
            wall_seconds: result.wall_seconds,
        }
    }

    pub fn completed(&self) -> bool {
        self.outcome == Outcome::Completed
    }

    /// How the run ended, in the words of the table and the CSV.
    pub fn outcome_text(&self) -> String {
        match &self.outcome {
            Outcome::Completed => "completed".to_string(),
            Outcome::LeftDomain { time } => format!("board left the domain at {time:.3} s"),
            Outcome::Capsized { time } => format!("capsized at {time:.3} s"),
            Outcome::BlowUp { step, time, cause } => format!(
                "blow-up at step {step} (t = {time:.3} s): {}",
                cause.split(" has ").last().unwrap_or(cause)
            ),
        }
    }
}

/// (4.2): the mean of the rows' errors (4.1), NaN for no rows.
pub fn mean_error(rows: &[BaselineRow]) -> f64 {
    let errors: Vec<f64> = rows.iter().map(|r| r.positional_error).collect();
    mean_over_targets(&errors).unwrap_or(f64::NAN)
}

/// The table `surf-sim baseline` prints and writes as `results.md`. A run that ended early is
/// starred: its error covers only the part before the end.
pub fn results_markdown(run: &BaselineRun, rows: &[BaselineRow]) -> String {
    let mut table = format!(
        "{} ({}D, {}), mode {}, {} s of control after a {} s relaxation ({}{:.1} s wall)\n\n",
        run.scene,
        run.dimension,
        run.numerics,
        run.mode,
        run.duration,
        run.release_time,
        if run.cached { "cached snapshot, " } else { "" },
        run.relax_wall_seconds
    );
    table +=
        "| Z~ | eps_Z (4.1) | outcome | controlled time (s) | wall (s) |\n|---|---|---|---|---|\n";
    for r in rows {
        table += &format!(
            "| {:+.2} | {:.3e}{} | {} | {:.3} | {:.1} |\n",
            r.target_z,
            r.positional_error,
            if r.completed() { "" } else { " *" },
            r.outcome_text(),
            r.end_time,
            r.wall_seconds
        );
    }
    let complete = rows.iter().all(BaselineRow::completed);
    table += &format!(
        "\nmean over Z~ (4.2): {:.3e}{}   (paper, 3D, mu = 5, theta~ = -0.07: 4.62e-2)\n",
        mean_error(rows),
        if complete { "" } else { " *" }
    );
    if !complete {
        table += "* over the part of the run before it ended early: not comparable with the paper's 10 s runs\n";
    }
    table
}

/// `results.csv`: one line per row, full precision.
pub fn results_csv(run: &BaselineRun, rows: &[BaselineRow]) -> String {
    let mut csv =
        String::from("scene,mode,target_z,positional_error,outcome,end_time,steps,wall_seconds\n");
    for r in rows {
        csv += &format!(
            "{},{},{},{},\"{}\",{},{},{}\n",
            run.scene,
            run.mode,
            r.target_z,
            r.positional_error,
            r.outcome_text(),
            r.end_time,
            r.steps,
            r.wall_seconds
        );
    }
    csv
}

/// The name of the board CSV of the run at `target_z`, e.g. `board_-0.40.csv`.
pub fn board_file_name(target_z: f64) -> String {
    format!("board_{target_z:+.2}.csv")
}

/// Whether `name` is a file a baseline run writes (`board_<Z~>.csv`, `results.csv`,
/// `results.md`). A run removes the ones an earlier run left in its folder before it writes its
/// own, so that the folder holds one run: a second run with other targets would otherwise leave
/// the first run's board CSVs beside a table that does not list them.
pub fn is_baseline_output(name: &str) -> bool {
    let board_target = name
        .strip_prefix("board_")
        .and_then(|rest| rest.strip_suffix(".csv"))
        .is_some_and(|z| z.parse::<f64>().is_ok());
    board_target || name == "results.csv" || name == "results.md"
}

/// A board CSV: `header` (`Board::csv_header()`) and the run's rows, one per line.
pub fn board_csv(header: &str, rows: &[String]) -> String {
    let mut text = String::from(header);
    text.push('\n');
    for row in rows {
        text += row;
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run() -> BaselineRun {
        BaselineRun {
            scene: "surf_board_2d".into(),
            dimension: 2,
            numerics: "robust profile".into(),
            mode: "ode".into(),
            duration: 10.0,
            release_time: 1.5,
            cached: false,
            relax_wall_seconds: 1.31,
        }
    }

    fn row(target_z: f64, positional_error: f64, outcome: Outcome, steps: usize) -> BaselineRow {
        BaselineRow {
            target_z,
            positional_error,
            outcome,
            end_time: steps as f64 * 5e-4,
            steps,
            wall_seconds: 2.04,
        }
    }

    #[test]
    fn row_of_an_episode_counts_steps_after_the_release_sample() {
        let result = EpisodeResult {
            target_z: Some(-0.4),
            z: vec![-0.3; 5],
            positional_error: Some(0.1),
            outcome: Outcome::Completed,
            wall_seconds: 0.5,
            rows: Vec::new(),
        };
        let r = BaselineRow::new(-0.4, &result, 0.25);
        assert_eq!((r.steps, r.end_time, r.positional_error), (4, 1.0, 0.1));
        assert!(r.completed());
        let untargeted = EpisodeResult {
            positional_error: None,
            ..result
        };
        assert!(BaselineRow::new(-0.4, &untargeted, 0.25)
            .positional_error
            .is_nan());
    }

    #[test]
    fn outcome_text_keeps_the_blow_up_cause_after_has() {
        let blow_up = Outcome::BlowUp {
            step: 12,
            time: 0.0061,
            cause: "fluid point 3 has a non-finite velocity".into(),
        };
        assert_eq!(
            row(-0.2, 0.1, blow_up, 12).outcome_text(),
            "blow-up at step 12 (t = 0.006 s): a non-finite velocity"
        );
        let capsized = row(-0.2, 0.1, Outcome::Capsized { time: 1.23456 }, 2469);
        assert_eq!(capsized.outcome_text(), "capsized at 1.235 s");
    }

    #[test]
    fn markdown_stars_runs_that_ended_early() {
        let rows = [
            row(
                -0.6,
                0.1312197383959173,
                Outcome::LeftDomain { time: 1.793 },
                3586,
            ),
            row(-0.2, 0.22575236918011776, Outcome::Completed, 20000),
        ];
        let expected = "\
surf_board_2d (2D, robust profile), mode ode, 10 s of control after a 1.5 s relaxation (1.3 s wall)

| Z~ | eps_Z (4.1) | outcome | controlled time (s) | wall (s) |
|---|---|---|---|---|
| -0.60 | 1.312e-1 * | board left the domain at 1.793 s | 1.793 | 2.0 |
| -0.20 | 2.258e-1 | completed | 10.000 | 2.0 |

mean over Z~ (4.2): 1.785e-1 *   (paper, 3D, mu = 5, theta~ = -0.07: 4.62e-2)
* over the part of the run before it ended early: not comparable with the paper's 10 s runs
";
        assert_eq!(results_markdown(&run(), &rows), expected);
    }

    #[test]
    fn markdown_of_complete_runs_has_no_footnote() {
        let cached = BaselineRun {
            cached: true,
            ..run()
        };
        let text = results_markdown(&cached, &[row(-0.4, 0.05, Outcome::Completed, 20000)]);
        assert!(text.contains("(cached snapshot, 1.3 s wall)"));
        assert!(text.ends_with(
            "mean over Z~ (4.2): 5.000e-2   (paper, 3D, mu = 5, theta~ = -0.07: 4.62e-2)\n"
        ));
    }

    #[test]
    fn csv_has_full_precision_and_quoted_outcomes() {
        let rows = [row(
            -0.5,
            0.1200532668461519,
            Outcome::LeftDomain { time: 2.256 },
            4513,
        )];
        assert_eq!(
            results_csv(&run(), &rows),
            "scene,mode,target_z,positional_error,outcome,end_time,steps,wall_seconds\n\
             surf_board_2d,ode,-0.5,0.1200532668461519,\"board left the domain at 2.256 s\",2.2565,4513,2.04\n"
        );
        assert!(mean_error(&[]).is_nan());
    }

    #[test]
    fn a_run_owns_its_board_files_and_tables_only() {
        for target in [-0.4, 0.0, 0.3, -0.25] {
            assert!(is_baseline_output(&board_file_name(target)), "{target}");
        }
        assert!(is_baseline_output("results.csv") && is_baseline_output("results.md"));
        for other in [
            "board_notes.csv",
            "board_-0.40.txt",
            "results.png",
            "notes.md",
            "run.json",
        ] {
            assert!(!is_baseline_output(other), "{other}");
        }
    }

    #[test]
    fn board_csv_is_the_header_and_one_line_per_row() {
        assert_eq!(board_file_name(-0.4), "board_-0.40.csv");
        assert_eq!(board_file_name(0.1), "board_+0.10.csv");
        assert_eq!(
            board_csv("t,z", &["0,1".into(), "1,2".into()]),
            "t,z\n0,1\n1,2\n"
        );
    }
}
