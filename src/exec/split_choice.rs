//! Whether a small scene's step splits its loops into rayon tasks: measured as the run goes,
//! not assumed.
//!
//! A scene of a few chunks (a 2D slice's thousand points) gains from a second thread when the
//! machine gives it one at once, and loses when waking it costs more than its half of a loop:
//! on this machine the 2D board scene's step ran 1.3-1.5x faster split while the host was quiet
//! and 1.4x slower under 20-30 % steal time, from one hour to the next. Split or inline, a
//! step runs the same chunks and adds their sums in the same order, so the choice changes no
//! result; it is remade every [`PERIOD`] steps from the step's own wall time, and less often
//! (up to every [`MAX_PERIOD`] steps) while the way it has keeps winning. Which scenes choose:
//! [`super::SMALL_CHUNKS`].

/// Steps per comparison: the current choice's last [`TRIAL`] steps against [`TRIAL`] steps
/// of the other way, which costs a few percent of the period when the other way loses.
pub const PERIOD: u32 = 256;
/// The longest period. Each comparison the current way wins doubles the period up to this; a
/// change of way sets it back to [`PERIOD`]. On a host where one way always wins, the trials
/// of the other cost a sixteenth of what they would every [`PERIOD`] steps (the 2D board
/// scene on 2 threads: the split trials made its step 2-4 % slower than on 1 thread).
pub const MAX_PERIOD: u32 = 16 * PERIOD;
/// Steps timed for each way per comparison.
pub const TRIAL: u32 = 16;
/// Steps after a change of way not timed (threads waking, caches refilling).
const SETTLE: u32 = 2;
/// The other way is taken when its median step is this much faster.
const MARGIN: f64 = 0.97;

/// How a small scene chooses between splitting and running inline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SplitPolicy {
    /// By timing both ways ([`SplitChoice`]).
    #[default]
    Measured,
    Always,
    Never,
}

/// The choice of a simulation, with the step times of the running comparison.
#[derive(Clone, Debug)]
pub struct SplitChoice {
    policy: SplitPolicy,
    /// The way that won the last comparison (inline before the first).
    split: bool,
    /// Steps into the period.
    step: u32,
    /// The period's length, [`PERIOD`] to [`MAX_PERIOD`].
    period: u32,
    /// Step times of the current way, then of the other one.
    times: [[f64; TRIAL as usize]; 2],
    timed: [usize; 2],
}

impl Default for SplitChoice {
    fn default() -> Self {
        Self {
            policy: SplitPolicy::Measured,
            split: false,
            // The first comparison within the run's first 2 x TRIAL steps.
            step: PERIOD - 2 * TRIAL,
            period: PERIOD,
            times: [[0.0; TRIAL as usize]; 2],
            timed: [0; 2],
        }
    }
}

impl SplitChoice {
    pub fn with_policy(policy: SplitPolicy) -> Self {
        Self {
            policy,
            ..Self::default()
        }
    }

    /// A measured choice between two ways of anything whose results do not depend on it,
    /// starting with `way` for a whole period: the first comparison is after [`PERIOD`] steps,
    /// not within the first 2 x [`TRIAL`], so that a short run keeps the way it starts with.
    pub fn starting_with(way: bool) -> Self {
        Self {
            split: way,
            step: 0,
            ..Self::default()
        }
    }

    /// Whether the next step splits.
    pub fn next(&self) -> bool {
        match self.policy {
            SplitPolicy::Always => true,
            SplitPolicy::Never => false,
            SplitPolicy::Measured => self.split != (self.step >= self.period - TRIAL),
        }
    }

    /// Records the wall time of the step [`Self::next`] chose for.
    pub fn record(&mut self, seconds: f64) {
        if self.policy != SplitPolicy::Measured {
            return;
        }
        let (k, other) = (self.step, self.period - TRIAL);
        let way = usize::from(k >= other);
        let start = if way == 0 { other - TRIAL } else { other };
        if k >= start + SETTLE {
            self.times[way][self.timed[way]] = seconds;
            self.timed[way] += 1;
        }
        self.step += 1;
        if self.step == self.period {
            let [current, challenger] = [0, 1].map(|w| median(&mut self.times[w][..self.timed[w]]));
            if challenger < MARGIN * current {
                self.split = !self.split;
                self.period = PERIOD;
            } else {
                self.period = (2 * self.period).min(MAX_PERIOD);
            }
            self.step = 0;
            self.timed = [0; 2];
        }
    }
}

/// The median of `v` (sorted in place); infinite for an empty slice.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::INFINITY;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `steps` steps whose time is `inline` or `split` seconds by the way chosen; returns
    /// the ways taken.
    fn run(choice: &mut SplitChoice, steps: u32, inline: f64, split: f64) -> Vec<bool> {
        (0..steps)
            .map(|_| {
                let way = choice.next();
                choice.record(if way { split } else { inline });
                way
            })
            .collect()
    }

    #[test]
    fn the_faster_way_wins_within_the_first_comparison_and_the_other_is_retried() {
        let mut c = SplitChoice::default();
        let ways = run(&mut c, 2 * TRIAL, 1.0, 0.7);
        // Inline first, then TRIAL steps split; split won.
        assert!(ways[..TRIAL as usize].iter().all(|&w| !w));
        assert!(ways[TRIAL as usize..].iter().all(|&w| w));
        assert!(c.next(), "splitting was 30 % faster");
        let ways = run(&mut c, PERIOD, 1.0, 0.7);
        let inline_steps = ways.iter().filter(|&&w| !w).count();
        assert_eq!(
            inline_steps as u32, TRIAL,
            "inline is retried once a period"
        );
        assert!(c.next());
        // The machine changes: splitting becomes slower, and the next comparison (after a
        // period twice as long: split won the last one) goes back.
        run(&mut c, 2 * PERIOD - TRIAL - 1, 1.0, 1.4);
        assert!(c.next(), "the trial is at the end of the doubled period");
        run(&mut c, TRIAL + 1, 1.0, 1.4);
        assert!(!c.next(), "inline was faster in the last comparison");
    }

    #[test]
    fn the_period_grows_while_the_way_keeps_winning_and_resets_when_it_changes() {
        let mut c = SplitChoice::default();
        // Splitting always 40 % slower: the trials of it thin out.
        let ways = run(&mut c, 64 * PERIOD, 1.0, 1.4);
        let trials = ways.iter().filter(|&&w| w).count() as u32;
        // Periods after the first comparison: 2, 4, 8, 16, 16, 16 x PERIOD (62 in all), one
        // trial each; every PERIOD steps it would have been 63.
        assert_eq!(trials, 7 * TRIAL, "{trials} split steps");
        assert_eq!(c.period, MAX_PERIOD);
        // Splitting becomes faster: the next comparison switches, and the period starts over.
        let mut steps = 0;
        while !c.split {
            run(&mut c, 1, 1.0, 0.5);
            steps += 1;
            assert!(steps <= MAX_PERIOD, "no switch within a period");
        }
        assert_eq!((c.period, c.step), (PERIOD, 0));
        assert!(c.next(), "split won");
    }

    #[test]
    fn a_choice_started_with_a_way_keeps_it_for_a_period() {
        let mut c = SplitChoice::starting_with(true);
        let ways = run(&mut c, PERIOD, 0.5, 1.0);
        assert!(ways[..(PERIOD - TRIAL) as usize].iter().all(|&w| w));
        assert!(ways[(PERIOD - TRIAL) as usize..].iter().all(|&w| !w));
        assert!(!c.next(), "the other way was twice as fast");
    }

    #[test]
    fn a_difference_under_the_margin_or_a_fixed_policy_keeps_the_way() {
        let mut c = SplitChoice::default();
        run(&mut c, 2 * TRIAL, 1.0, 0.99);
        assert!(!c.next(), "1 % is under the 3 % margin");
        for (policy, way) in [(SplitPolicy::Always, true), (SplitPolicy::Never, false)] {
            let mut c = SplitChoice::with_policy(policy);
            let ways = run(&mut c, 3 * PERIOD, 1.0, if way { 2.0 } else { 0.5 });
            assert!(ways.iter().all(|&w| w == way), "{policy:?}");
        }
    }

    #[test]
    fn one_slow_step_does_not_decide() {
        let mut c = SplitChoice::default();
        let mut k = 0;
        for _ in 0..2 * TRIAL {
            let way = c.next();
            k += 1;
            // Split is faster but for one step that the host stole.
            let t = if way {
                if k == 2 * TRIAL - 3 {
                    50.0
                } else {
                    0.7
                }
            } else {
                1.0
            };
            c.record(t);
        }
        assert!(c.next(), "the median ignores one outlier");
    }
}
