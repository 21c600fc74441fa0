//! What a project is graded on: IES LM-83 sDA with operated blinds and
//! ASE, LEED v4.1 Daylight Option 1 points, and EN 17037 daylight
//! provision levels.
//!
//! ## LM-83 operated blinds ([`lm83_blinds`])
//!
//! Each window group has an open state (its first) and a closed state
//! (its second). At every occupied step, with every group open, the area
//! share of the grid that receives at least 1000 lux of direct sun
//! (`BlindsRule::lux`, inclusive, as LM-83's "direct sunlight" of 1000
//! lux or more) is compared with 2% (`BlindsRule::area_share`, strict:
//! the blinds close when *more than* 2% of the analysis area is sunlit).
//! LM-83-22's text was not at hand when this was written; the
//! comparisons are those of honeybee-radiance-postprocess (`>= 1000`,
//! `> 0.02`), while LightStanza's summary of LM-83-12 reads "2% or more":
//! the choice is [`BlindsRule`]'s and stated in the README. If the hour
//! fails, the group that contributes most (the largest area share lit to
//! at least 1000 lux by that group alone, open) is closed first, then the
//! next, until the hour passes or every group is closed; an hour that
//! still fails is a failing hour. This is the order honeybee-radiance-
//! postprocess uses for more than six groups (`states_schedule_descending`);
//! for six or fewer it searches every combination of states and keeps the
//! passing one with the largest sunlit share (so it may close a different
//! group, and it leaves every group open in a failing hour, where this
//! closes them all): the cross-check (tests/honeybee/check.py) names the
//! hours where the two differ. ASE is computed with every group open.
//!
//! Per-step shares are sums over sensors, so they are accumulated a
//! block of sensors at a time ([`Lm83Blocks`]): a first pass gives each
//! step's share with every group open and each group's own, hence the
//! closing order; a second the shares as the groups close in that order.
//!
//! ## LEED v4.1 Daylight Option 1 ([`leed_option1`])
//!
//! sDA300/50% of the regularly occupied floor area (all grids together,
//! area-weighted) of at least 40%, 55% and 75% earns 1, 2 and 3 points;
//! one more point when every space (grid) reaches 55%, up to 3 (a fourth
//! is reported as exemplary performance). ASE1000,250 is reported (above
//! 10% the space must say how glare is addressed). As in
//! honeybee-radiance-postprocess, no point is awarded when some grid has
//! hours that fail the 2% rule with every group closed.
//!
//! ## EN 17037 daylight provision ([`en17037`])
//!
//! Per level (minimum, medium, high), the target illuminance (300, 500,
//! 750 lux) over 50% of the reference plane and the minimum illuminance
//! (100, 300, 500 lux) over 95% of it, each for at least half of the
//! daylight hours: a sensor passes a threshold when its illuminance is at
//! or above it for at least 50% of the daylight hours, and a criterion
//! passes when the passing sensors' area share reaches 50% (target) or
//! 95% (minimum). A level is met when both its criteria pass. The
//! daylight hours ([`daylight_hours`]) are the half of the year's steps
//! (4380 of 8760) with the highest diffuse horizontal irradiance in the
//! weather file (ClimateStudio ranks diffuse illuminance, the same order
//! where the luminous efficacy is constant), ties to the earlier step;
//! a file of 0/1 values can replace them.

use crate::error::{MetricsError, Result};
use crate::illuminance::{area_share, Annual};
use crate::schedule::Schedule;

/// The LM-83 rule that closes blinds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlindsRule {
    /// Direct-sun illuminance at or above which a sensor is sunlit (lux). Default 1000.
    pub lux: f64,
    /// Area share above which (strictly) a step fails. Default 0.02.
    pub area_share: f64,
}

impl Default for BlindsRule {
    fn default() -> Self {
        BlindsRule {
            lux: 1000.0,
            area_share: 0.02,
        }
    }
}

/// One window group's direct-sun illuminance on a grid, open and closed.
#[derive(Clone, Copy, Debug)]
pub struct GroupDirect<'a> {
    /// The direct sun through this group alone, its blinds open.
    pub open: &'a Annual,
    /// The same with its blinds closed.
    pub closed: &'a Annual,
}

/// The blinds of a grid's window groups, step by step.
#[derive(Clone, Debug, PartialEq)]
pub struct Blinds {
    /// `closed[group][step]`.
    pub closed: Vec<Vec<bool>>,
    /// The occupied steps that fail with every group closed.
    pub failing: Vec<usize>,
    /// Per step, the sunlit area share with every group open.
    pub share_open: Vec<f64>,
    /// Per step, the sunlit area share with the blinds as scheduled.
    pub share_operated: Vec<f64>,
}

impl Blinds {
    /// Merges the schedules of several grids into one per group: a group is
    /// closed at a step when any grid closed it (a blind is one object).
    pub fn merge_closed(schedules: &[&[Vec<bool>]]) -> Vec<Vec<bool>> {
        let mut out: Vec<Vec<bool>> = Vec::new();
        for s in schedules {
            if out.is_empty() {
                out = s.to_vec();
                continue;
            }
            for (o, g) in out.iter_mut().zip(s.iter()) {
                for (a, &b) in o.iter_mut().zip(g) {
                    *a |= b;
                }
            }
        }
        out
    }
}

/// LM-83's operated blinds for one grid (see the module doc): the closed
/// steps of each group, the failing steps, and the sunlit shares. The
/// grid is one block of [`Lm83Blocks`].
pub fn lm83_blinds(
    groups: &[GroupDirect],
    areas: Option<&[f64]>,
    schedule: &Schedule,
    rule: &BlindsRule,
) -> Result<Blinds> {
    let mut b = Lm83Blocks::new(groups.len(), schedule, *rule)?;
    let steps = groups[0].open.steps();
    if schedule.len() != steps {
        return Err(MetricsError::dimensions(format!(
            "the schedule has {} steps but the direct sun has {steps}",
            schedule.len()
        )));
    }
    b.first(groups, areas)?;
    let n = b.order();
    b.second(groups, areas)?;
    b.finish(n)
}

/// LM-83's operated blinds gathered a block of sensors at a time, for
/// grids too large to hold every group's direct sun whole: two passes
/// over the grid's blocks, in sensor order. The first
/// ([`Lm83Blocks::first`]) sums, per step, the sunlit area with every
/// group open and each group's own; the closing order of each failing
/// step follows ([`Lm83Blocks::order`]); the second
/// ([`Lm83Blocks::second`]) sums the sunlit area with the groups closed in
/// that order, one more at a time. [`Lm83Blocks::finish`] then gives what
/// [`lm83_blinds`] gives on the whole grid, bit for bit, whatever the
/// blocks: the sums run over the sensors in the same order.
#[derive(Clone, Debug)]
pub struct Lm83Blocks {
    groups: usize,
    steps: usize,
    rule: BlindsRule,
    occupied: Vec<bool>,
    /// The sensors seen by the pass under way.
    seen: usize,
    /// The area of every sensor (first pass).
    all: f64,
    /// Per step, the sunlit area with every group open.
    open: Vec<f64>,
    /// `own[group][step]`: the area lit by that group alone, open.
    own: Vec<Vec<f64>>,
    /// Per step that fails open, the closing order (empty: not operated).
    order: Vec<Vec<usize>>,
    /// `closing[step][p]`: the sunlit area with the first `p + 1` groups
    /// of the step's order closed.
    closing: Vec<Vec<f64>>,
}

impl Lm83Blocks {
    /// Starts gathering `groups` window groups over `schedule`'s steps.
    pub fn new(groups: usize, schedule: &Schedule, rule: BlindsRule) -> Result<Lm83Blocks> {
        if groups == 0 {
            return Err(MetricsError::parameter(
                "LM-83 blinds need at least one window group",
            ));
        }
        let steps = schedule.len();
        Ok(Lm83Blocks {
            groups,
            steps,
            rule,
            occupied: (0..steps).map(|h| schedule.is_occupied(h)).collect(),
            seen: 0,
            all: 0.0,
            open: vec![0.0; steps],
            own: vec![vec![0.0; steps]; groups],
            order: Vec::new(),
            closing: Vec::new(),
        })
    }

    /// Checks a block's shapes: every group `sensors x steps`, one area
    /// per sensor.
    fn check(&self, groups: &[GroupDirect], areas: Option<&[f64]>) -> Result<usize> {
        if groups.len() != self.groups {
            return Err(MetricsError::dimensions(format!(
                "a block of {} window groups, {} expected",
                groups.len(),
                self.groups
            )));
        }
        let n = groups[0].open.sensors();
        for g in groups {
            for a in [g.open, g.closed] {
                if a.sensors() != n || a.steps() != self.steps {
                    return Err(MetricsError::dimensions(format!(
                        "a window group's direct sun is {} sensors x {} steps, {n} x {} expected",
                        a.sensors(),
                        a.steps(),
                        self.steps
                    )));
                }
            }
        }
        if areas.is_some_and(|a| a.len() != n) {
            return Err(MetricsError::dimensions(format!(
                "{} cell areas for a block of {n} sensors",
                areas.map_or(0, <[f64]>::len)
            )));
        }
        Ok(n)
    }

    /// The first pass, one block: its groups' direct sun (sensors x
    /// steps each; only the open light is read) and its sensors' cell
    /// areas.
    pub fn first(&mut self, groups: &[GroupDirect], areas: Option<&[f64]>) -> Result<()> {
        let n = self.check(groups, areas)?;
        let open = vec![false; self.groups];
        for s in 0..n {
            let a = areas.map_or(1.0, |a| a[s]);
            self.all += a;
            for h in 0..self.steps {
                if lit(groups, &open, s, h, &self.rule) {
                    self.open[h] += a;
                }
                for (k, g) in groups.iter().enumerate() {
                    if g.open.sensor(s)[h] as f64 >= self.rule.lux {
                        self.own[k][h] += a;
                    }
                }
            }
        }
        self.seen += n;
        Ok(())
    }

    /// A share of the grid's area.
    fn share(&self, yes: f64) -> f64 {
        if self.all > 0.0 {
            yes / self.all
        } else {
            0.0
        }
    }

    /// Ends the first pass: the closing order of every occupied step that
    /// fails with every group open. Returns the sensors the pass saw.
    pub fn order(&mut self) -> usize {
        self.order = (0..self.steps)
            .map(|h| {
                if !self.occupied[h] || self.share(self.open[h]) <= self.rule.area_share {
                    return Vec::new();
                }
                let own: Vec<f64> = (0..self.groups)
                    .map(|k| self.share(self.own[k][h]))
                    .collect();
                let mut order: Vec<usize> = (0..self.groups).collect();
                order.sort_by(|&a, &b| own[b].total_cmp(&own[a]));
                order
            })
            .collect();
        self.closing = self.order.iter().map(|o| vec![0.0; o.len()]).collect();
        std::mem::replace(&mut self.seen, 0)
    }

    /// The second pass, one block (the same blocks as the first).
    pub fn second(&mut self, groups: &[GroupDirect], areas: Option<&[f64]>) -> Result<()> {
        let n = self.check(groups, areas)?;
        if self.order.len() != self.steps {
            return Err(MetricsError::parameter(
                "the second pass of the LM-83 blinds began before the first ended",
            ));
        }
        let mut state = vec![false; self.groups];
        for (h, order) in self.order.iter().enumerate() {
            if order.is_empty() {
                continue;
            }
            for s in 0..n {
                let a = areas.map_or(1.0, |a| a[s]);
                state.iter_mut().for_each(|c| *c = false);
                for (p, &g) in order.iter().enumerate() {
                    state[g] = true;
                    if lit(groups, &state, s, h, &self.rule) {
                        self.closing[h][p] += a;
                    }
                }
            }
        }
        self.seen += n;
        Ok(())
    }

    /// The blinds, once both passes have seen every sensor (`sensors`).
    pub fn finish(self, sensors: usize) -> Result<Blinds> {
        if self.order.len() != self.steps || self.seen != sensors {
            return Err(MetricsError::dimensions(format!(
                "the LM-83 blinds' second pass saw {} of {sensors} sensors",
                self.seen
            )));
        }
        let mut closed = vec![vec![false; self.steps]; self.groups];
        let mut failing = Vec::new();
        let share_open: Vec<f64> = self.open.iter().map(|&y| self.share(y)).collect();
        let mut share_operated = share_open.clone();
        for (h, order) in self.order.iter().enumerate() {
            if order.is_empty() {
                continue;
            }
            let mut share = share_open[h];
            for (p, &g) in order.iter().enumerate() {
                closed[g][h] = true;
                share = self.share(self.closing[h][p]);
                if share <= self.rule.area_share {
                    break;
                }
            }
            share_operated[h] = share;
            if share > self.rule.area_share {
                failing.push(h);
            }
        }
        Ok(Blinds {
            closed,
            failing,
            share_open,
            share_operated,
        })
    }
}

/// Whether sensor `s` of a block is sunlit at step `h` with the groups
/// `closed` (the groups' direct sun summed in their order).
fn lit(groups: &[GroupDirect], closed: &[bool], s: usize, h: usize, rule: &BlindsRule) -> bool {
    let e: f64 = groups
        .iter()
        .zip(closed)
        .map(|(g, &c)| {
            let a = if c { g.closed } else { g.open };
            a.sensor(s)[h] as f64
        })
        .sum();
    e >= rule.lux
}

/// One grid's part in LEED v4.1 Daylight Option 1.
#[derive(Clone, Debug, PartialEq)]
pub struct LeedGrid {
    /// The grid's name.
    pub name: String,
    /// Its floor area (the sum of its cells), m2.
    pub area: f64,
    /// Its sDA300/50% with operated blinds, as a fraction of its area.
    pub sda: f64,
    /// Its ASE1000,250 with every group open, as a fraction of its area.
    pub ase: Option<f64>,
    /// Occupied steps failing the 2% rule with every group closed.
    pub failing_hours: usize,
}

/// LEED v4.1 Daylight Option 1.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Leed {
    /// sDA of all grids together (area-weighted), fraction.
    pub sda: f64,
    /// ASE of all grids together (area-weighted), fraction, where known.
    pub ase: Option<f64>,
    /// Points, 0 to 3.
    pub points: u32,
    /// The extra point for every space at 55% when 3 were already earned.
    pub exemplary: bool,
    /// Whether every grid reaches sDA 55%.
    pub every_space_55: bool,
    /// The grids whose blinds cannot pass the 2% rule in some hour.
    pub failing_grids: Vec<String>,
    /// The grids whose ASE exceeds 10% (glare to be addressed in writing).
    pub ase_over_10: Vec<String>,
}

/// LEED v4.1 Daylight Option 1 points from the grids (see the module doc).
pub fn leed_option1(grids: &[LeedGrid]) -> Leed {
    let total: f64 = grids.iter().map(|g| g.area).sum();
    let weighted = |f: &dyn Fn(&LeedGrid) -> f64| {
        if total > 0.0 {
            grids.iter().map(|g| f(g) * g.area).sum::<f64>() / total
        } else {
            0.0
        }
    };
    let sda = weighted(&|g| g.sda);
    let ase = grids
        .iter()
        .all(|g| g.ase.is_some())
        .then(|| weighted(&|g| g.ase.unwrap_or(0.0)));
    let failing_grids: Vec<String> = grids
        .iter()
        .filter(|g| g.failing_hours > 0)
        .map(|g| g.name.clone())
        .collect();
    let every_space_55 = !grids.is_empty() && grids.iter().all(|g| g.sda >= 0.55);
    // Percent, rounded to 2 decimals as the points table is read (and as
    // honeybee rounds before comparing).
    let pct = (sda * 10000.0).round() / 100.0;
    let mut points = if pct >= 75.0 {
        3
    } else if pct >= 55.0 {
        2
    } else if pct >= 40.0 {
        1
    } else {
        0
    };
    let mut exemplary = false;
    if every_space_55 {
        if points <= 2 {
            points += 1;
        } else {
            exemplary = true;
        }
    }
    if !failing_grids.is_empty() {
        points = 0;
        exemplary = false;
    }
    Leed {
        sda,
        ase,
        points,
        exemplary,
        every_space_55,
        failing_grids,
        ase_over_10: grids
            .iter()
            .filter(|g| g.ase.is_some_and(|a| a > 0.10))
            .map(|g| g.name.clone())
            .collect(),
    }
}

/// The three EN 17037 levels: name, target and minimum illuminance (lux).
pub const EN17037_LEVELS: [(&str, f64, f64); 3] = [
    ("minimum", 300.0, 100.0),
    ("medium", 500.0, 300.0),
    ("high", 750.0, 500.0),
];

/// One EN 17037 level of a grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct En17037Level {
    /// minimum, medium or high.
    pub level: &'static str,
    /// Target illuminance, lux.
    pub target_lux: f64,
    /// Minimum illuminance, lux.
    pub minimum_lux: f64,
    /// Area share whose illuminance reaches the target for half of the daylight hours.
    pub target_share: f64,
    /// Area share whose illuminance reaches the minimum for half of the daylight hours.
    pub minimum_share: f64,
    /// The target share reaches 50%.
    pub target_passes: bool,
    /// The minimum share reaches 95%.
    pub minimum_passes: bool,
}

/// EN 17037 daylight provision of a grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct En17037 {
    /// Daylight hours counted.
    pub daylight_hours: usize,
    /// Each level.
    pub levels: Vec<En17037Level>,
    /// The highest level whose target and minimum both pass, if any.
    pub level: Option<&'static str>,
}

/// The fraction of the daylight steps `hours` at which `e` is at or above `lux`.
fn time_share(e: &[f32], hours: &[usize], lux: f64) -> f64 {
    hours.iter().filter(|&&i| e[i] as f64 >= lux).count() as f64 / hours.len().max(1) as f64
}

/// One sensor's part in EN 17037: for each level, whether its illuminance
/// reaches the target and the minimum for at least half of the daylight
/// steps `hours` (independent of other sensors, so a grid can be taken a
/// block of sensors at a time and summed with [`En17037::from_sensors`]).
pub fn en17037_sensor(e: &[f32], hours: &[usize]) -> [(bool, bool); 3] {
    EN17037_LEVELS.map(|(_, target, minimum)| {
        (
            time_share(e, hours, target) >= 0.5,
            time_share(e, hours, minimum) >= 0.5,
        )
    })
}

impl En17037 {
    /// The levels from each sensor's [`en17037_sensor`], `areas` weighting
    /// the shares, over `daylight_hours` daylight steps.
    pub fn from_sensors(
        sensors: &[[(bool, bool); 3]],
        areas: Option<&[f64]>,
        daylight_hours: usize,
    ) -> En17037 {
        let n = sensors.len();
        let mut levels = Vec::new();
        let mut level = None;
        for (k, (name, target, minimum)) in EN17037_LEVELS.into_iter().enumerate() {
            let target_share = area_share(areas, n, |s| sensors[s][k].0);
            let minimum_share = area_share(areas, n, |s| sensors[s][k].1);
            let l = En17037Level {
                level: name,
                target_lux: target,
                minimum_lux: minimum,
                target_share,
                minimum_share,
                target_passes: target_share >= 0.5,
                minimum_passes: minimum_share >= 0.95,
            };
            if l.target_passes && l.minimum_passes {
                level = Some(name);
            }
            levels.push(l);
        }
        En17037 {
            daylight_hours,
            levels,
            level,
        }
    }
}

/// EN 17037's levels for a grid's total illuminance over the daylight
/// hours `daylight` (see the module doc), `areas` weighting the shares.
pub fn en17037(total: &Annual, areas: Option<&[f64]>, daylight: &Schedule) -> Result<En17037> {
    if daylight.len() != total.steps() {
        return Err(MetricsError::dimensions(format!(
            "the daylight hours cover {} steps but the illuminance has {}",
            daylight.len(),
            total.steps()
        )));
    }
    if areas.is_some_and(|a| a.len() != total.sensors()) {
        return Err(MetricsError::dimensions(format!(
            "{} cell areas for {} sensors",
            areas.map_or(0, <[f64]>::len),
            total.sensors()
        )));
    }
    let hours = daylight.occupied_steps();
    if hours.is_empty() {
        return Err(MetricsError::parameter("no daylight hour"));
    }
    let sensors: Vec<[(bool, bool); 3]> = (0..total.sensors())
        .map(|s| en17037_sensor(total.sensor(s), &hours))
        .collect();
    Ok(En17037::from_sensors(&sensors, areas, hours.len()))
}

/// EN 17037's daylight hours: the half of the steps with the highest
/// diffuse horizontal irradiance `diffuse` (W/m2, one per step), ties to
/// the earlier step.
pub fn daylight_hours(diffuse: &[f64]) -> Schedule {
    let mut order: Vec<usize> = (0..diffuse.len()).collect();
    order.sort_by(|&a, &b| diffuse[b].total_cmp(&diffuse[a]).then(a.cmp(&b)));
    let mut flags = vec![false; diffuse.len()];
    for &i in order.iter().take(diffuse.len() / 2) {
        flags[i] = true;
    }
    Schedule::from_flags(flags)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn annual(sensors: usize, steps: usize, f: impl Fn(usize, usize) -> f32) -> Annual {
        let mut d = Vec::new();
        for s in 0..sensors {
            for t in 0..steps {
                d.push(f(s, t));
            }
        }
        Annual::from_sensor_major(sensors, steps, d).unwrap()
    }

    /// 100 sensors, 4 steps, two groups. Step 0: nobody sunlit. Step 1: 2
    /// sensors at 1000 lux from group A (2%: not more than 2%, stays open).
    /// Step 2: A lights 10 sensors, B 3: A closes first, then 3% > 2%, B
    /// closes too. Step 3: B lights 5, A 3 (and the closed A still 3):
    /// B closes, 3% left, A closes, A's closed light still fails.
    #[test]
    fn blinds_close_the_largest_contributor_first_until_the_hour_passes() {
        let a_open = annual(100, 4, |s, t| match t {
            1 if s < 2 => 1000.0,
            2 if s < 10 => 5000.0,
            3 if (50..53).contains(&s) => 3000.0,
            _ => 0.0,
        });
        let a_closed = annual(100, 4, |s, t| match t {
            3 if (50..53).contains(&s) => 1500.0,
            _ => 0.0,
        });
        let b_open = annual(100, 4, |s, t| match t {
            2 if (20..23).contains(&s) => 2000.0,
            3 if (30..35).contains(&s) => 4000.0,
            _ => 0.0,
        });
        let b_closed = annual(100, 4, |_, _| 10.0);
        let groups = [
            GroupDirect {
                open: &a_open,
                closed: &a_closed,
            },
            GroupDirect {
                open: &b_open,
                closed: &b_closed,
            },
        ];
        let occ = Schedule::from_flags(vec![true; 4]);
        let b = lm83_blinds(&groups, None, &occ, &BlindsRule::default()).unwrap();
        assert_eq!(b.closed[0], vec![false, false, true, true]);
        assert_eq!(b.closed[1], vec![false, false, true, true]);
        assert_eq!(b.failing, vec![3]);
        assert_eq!(b.share_open, vec![0.0, 0.02, 0.13, 0.08]);
        assert_eq!(b.share_operated[2], 0.0);
        assert_eq!(b.share_operated[3], 0.03);
        // With B barely lit at step 2 (its 3 sensors at 999 lux), closing A
        // passes and B stays open.
        let b_dim = annual(100, 4, |s, t| {
            if t == 2 && (20..23).contains(&s) {
                999.0
            } else {
                0.0
            }
        });
        let g2 = [
            groups[0],
            GroupDirect {
                open: &b_dim,
                closed: &b_closed,
            },
        ];
        let b2 = lm83_blinds(&g2, None, &occ, &BlindsRule::default()).unwrap();
        assert_eq!((b2.closed[0][2], b2.closed[1][2]), (true, false));
        // Unoccupied steps are never operated.
        let occ = Schedule::from_flags(vec![true, true, false, true]);
        let b3 = lm83_blinds(&groups, None, &occ, &BlindsRule::default()).unwrap();
        assert!(!b3.closed[0][2]);
        // Areas weigh the share: step 1's two sensors cover 3% of the area.
        let mut areas = vec![1.0; 100];
        areas[0] = 2.03;
        let b4 = lm83_blinds(&groups, Some(&areas), &occ, &BlindsRule::default()).unwrap();
        assert!(b4.closed[0][1]);
        let merged = Blinds::merge_closed(&[&b.closed, &b4.closed]);
        assert_eq!(merged[0], vec![false, true, true, true]);
    }

    /// The whole grid at once and the same grid in blocks of 1, 7 and 64
    /// sensors: the same blinds, bit for bit, on random direct sun that
    /// fails, passes and closes in every order (three groups, cell areas).
    #[test]
    fn blinds_gathered_in_blocks_are_the_blinds_of_the_whole_grid() {
        let (n, steps) = (150, 40);
        let mut seed = 0x2545F4914F6CDD1Du64;
        let mut u = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut groups_data = Vec::new();
        for _ in 0..3 {
            let mut lit = |scale: f64| {
                // Steps lit from none to 5% of the sensors: some pass
                // open, some pass once closed, some fail closed.
                let v: Vec<f64> = (0..n * steps)
                    .map(|i| {
                        let p = 0.0125 * (i % steps % 5) as f64;
                        if u() < p {
                            scale * 3000.0 * u()
                        } else {
                            0.0
                        }
                    })
                    .collect();
                annual(n, steps, |s, t| v[s * steps + t] as f32)
            };
            groups_data.push((lit(1.0), lit(0.6)));
        }
        let areas: Vec<f64> = (0..n).map(|_| 0.5 + u()).collect();
        let occ = Schedule::from_flags((0..steps).map(|t| t % 9 != 4).collect());
        let groups: Vec<GroupDirect> = groups_data
            .iter()
            .map(|(o, c)| GroupDirect { open: o, closed: c })
            .collect();
        let rule = BlindsRule::default();
        let whole = lm83_blinds(&groups, Some(&areas), &occ, &rule).unwrap();
        assert!(!whole.failing.is_empty() && whole.closed.iter().flatten().any(|&c| c));
        assert!(whole
            .share_operated
            .iter()
            .zip(&whole.share_open)
            .any(|(o, a)| o < a));
        let part = |a: &Annual, r: std::ops::Range<usize>| {
            Annual::from_sensor_major(
                r.len(),
                steps,
                r.clone().flat_map(|s| a.sensor(s).to_vec()).collect(),
            )
            .unwrap()
        };
        for size in [1, 7, 64] {
            let mut b = Lm83Blocks::new(3, &occ, rule).unwrap();
            for pass in 0..2 {
                for first in (0..n).step_by(size) {
                    let r = first..(first + size).min(n);
                    let data: Vec<(Annual, Annual)> = groups_data
                        .iter()
                        .map(|(o, c)| (part(o, r.clone()), part(c, r.clone())))
                        .collect();
                    let g: Vec<GroupDirect> = data
                        .iter()
                        .map(|(o, c)| GroupDirect { open: o, closed: c })
                        .collect();
                    if pass == 0 {
                        b.first(&g, Some(&areas[r])).unwrap();
                    } else {
                        b.second(&g, Some(&areas[r])).unwrap();
                    }
                }
                if pass == 0 {
                    assert_eq!(b.order(), n);
                }
            }
            assert_eq!(b.finish(n).unwrap(), whole, "blocks of {size}");
        }
        // A second pass that missed a block is an error, not blinds.
        let mut b = Lm83Blocks::new(3, &occ, rule).unwrap();
        b.first(&groups, Some(&areas)).unwrap();
        b.order();
        assert!(b.finish(n).is_err());
    }

    #[test]
    fn leed_points_follow_the_table_and_the_extra_point() {
        let g = |name: &str, area, sda, failing| LeedGrid {
            name: name.into(),
            area,
            sda,
            ase: Some(0.05),
            failing_hours: failing,
        };
        // 0.5 * 60% + 0.5 * 30% = 45%: 1 point, not every space at 55%.
        let l = leed_option1(&[g("a", 1.0, 0.6, 0), g("b", 1.0, 0.3, 0)]);
        assert_eq!((l.points, l.every_space_55), (1, false));
        assert!((l.sda - 0.45).abs() < 1e-12);
        // Area-weighted: 3 m2 at 60%, 1 m2 at 56%: 59%, every space 55%: 2 + 1.
        let l = leed_option1(&[g("a", 3.0, 0.6, 0), g("b", 1.0, 0.56, 0)]);
        assert_eq!((l.points, l.exemplary), (3, false));
        // 80% everywhere: 3 points, exemplary.
        let l = leed_option1(&[g("a", 1.0, 0.8, 0)]);
        assert_eq!((l.points, l.exemplary), (3, true));
        // Exactly 40% and 55% earn the point (at least).
        assert_eq!(leed_option1(&[g("a", 1.0, 0.40, 0)]).points, 1);
        assert_eq!(leed_option1(&[g("a", 1.0, 0.3999, 0)]).points, 0);
        // A failing hour: no point.
        let l = leed_option1(&[g("a", 1.0, 0.8, 2)]);
        assert_eq!(
            (l.points, l.failing_grids.clone()),
            (0, vec!["a".to_string()])
        );
        let mut hot = g("a", 1.0, 0.8, 0);
        hot.ase = Some(0.2);
        assert_eq!(leed_option1(&[hot]).ase_over_10, vec!["a".to_string()]);
    }

    #[test]
    fn en17037_levels_by_hand() {
        // 20 sensors, 4 daylight steps of 6 (steps 0 and 5 are not).
        // Sensors 0..19 get 600 lux for 2 of the 4 daylight steps (half:
        // passes), and 350 lux otherwise; sensor 19 gets 50 lux always.
        let total = annual(20, 6, |s, t| {
            if s == 19 {
                50.0
            } else if t == 1 || t == 2 {
                600.0
            } else if t == 0 || t == 5 {
                10000.0
            } else {
                350.0
            }
        });
        let dl = Schedule::from_flags(vec![false, true, true, true, true, false]);
        let e = en17037(&total, None, &dl).unwrap();
        assert_eq!(e.daylight_hours, 4);
        // minimum: 300 target 19/20 = 95%, 100 minimum 95% -> passes.
        let m = &e.levels[0];
        assert_eq!((m.target_share, m.minimum_share), (0.95, 0.95));
        assert!(m.target_passes && m.minimum_passes);
        // medium: 500 lux for half the hours: 95% pass target; minimum 300: 95%.
        assert!(e.levels[1].target_passes && e.levels[1].minimum_passes);
        // high: 750 target: nobody.
        assert_eq!(e.levels[2].target_share, 0.0);
        assert_eq!(e.level, Some("medium"));
        // Sensor 19 weighing more than 5% of the area fails the minimums.
        let mut areas = vec![1.0; 20];
        areas[19] = 1.5;
        let e = en17037(&total, Some(&areas), &dl).unwrap();
        assert!(!e.levels[0].minimum_passes && e.level.is_none());
    }

    #[test]
    fn daylight_hours_are_the_brighter_half() {
        let d = [0.0, 5.0, 3.0, 5.0, 1.0, 0.0];
        let s = daylight_hours(&d);
        assert_eq!(s.occupied_steps(), vec![1, 2, 3]);
    }
}
