#!/usr/bin/env python3
"""Cross-check of daylight's metrics against honeybee-radiance-postprocess.

Runs `daylight run` on the two-group office (scenes/office/daylight-blinds.toml:
two window groups with open/closed blinds states, LM-83 operated blinds,
LEED and EN 17037, `output.layout = "honeybee"`) copied into a temporary
folder, then reads our honeybee-layout results folder with
honeybee-radiance-postprocess and compares:

- DA, cDA, UDI per sensor and sDA with our state schedule
  (dynamic_schedule.json): equal to the printed digits (the same numbers in);
- ASE with every group open: honeybee counts hours *above* 1000 lux for
  *at least* 250 hours (ase_array2d: `> 1000`, `>= 250`); LM-83 and we count
  hours *at or above* 1000 lux for *more than* 250 hours. Both are computed
  here; sensors that differ must sit on those ties, and are listed;
- LEED v4.1 Option 1 (leed_option_one with use_states): points, failing
  hours and the state schedule. For six groups or fewer honeybee searches
  every combination of states and keeps the passing one with the largest
  sunlit share, leaving every group open in an hour no combination passes;
  we close the largest contributor first (LM-83), and close all in a
  failing hour. Every hour where the schedules differ must be explained
  so: both pass the 2% rule, or the hour fails in both;
- EN 17037 (en17037_compute on our daylight hours, metrics/daylight_hours.csv):
  each level's target and minimum shares and the level met.

Usage: check.py DAYLIGHT_BINARY [REPO_ROOT]; exits 1 on a mismatch.
Needs: pip install honeybee-radiance honeybee-radiance-postprocess.
"""

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from honeybee_radiance_postprocess.dynamic import DynamicSchedule
from honeybee_radiance_postprocess.en17037 import en17037_compute
from honeybee_radiance_postprocess.leed.leed import leed_option_one
from honeybee_radiance_postprocess.metrics import ase_array2d
from honeybee_radiance_postprocess.results.annual_daylight import AnnualDaylight
from honeybee_radiance_postprocess.util import filter_array2d

FAIL = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAIL.append(what)


def office(repo: Path, tmp: Path) -> Path:
    """A copy of the two-group office in tmp; returns its config."""
    src = repo / "scenes" / "office"
    dst = tmp / "office"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("results*", "reference"))
    shutil.copy(repo / "scenes" / "weather" / "oakland.epw", dst / "oakland.epw")
    clear = "crates/bsdf/tests/fixtures/simple_klems_through_trans.xml"
    shutil.copy(repo / clear, dst / "clear.xml")
    cfg = (src / "daylight-blinds.toml").read_text()
    cfg = cfg.replace('"../weather/oakland.epw"', '"oakland.epw"')
    cfg = cfg.replace(f'"../../{clear}"', '"clear.xml"')
    cfg = cfg.replace('backend = "auto"', 'backend = "cpu"')
    (dst / "daylight.toml").write_text(cfg)
    return dst / "daylight.toml"


def ours_csv(path: Path):
    lines = path.read_text().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, l.split(","))) for l in lines[1:]]


def main():
    binary = Path(sys.argv[1]).resolve()
    repo = Path(sys.argv[2] if len(sys.argv) > 2 else Path(__file__).parents[2]).resolve()
    with tempfile.TemporaryDirectory() as t:
        cfg = office(repo, Path(t))
        subprocess.run([str(binary), "run", str(cfg)], check=True, stdout=subprocess.DEVNULL)
        folder = cfg.parent / "results-blinds"
        compare(folder)
    if FAIL:
        print(f"{len(FAIL)} mismatches")
        sys.exit(1)
    print("honeybee-radiance-postprocess agrees")


def compare(folder: Path, grid_name="desks", closed=None):
    """Compares our results in `folder` (one grid, `grid_name`) with
    honeybee-radiance-postprocess's; `closed` maps each window group to the
    name of its closed state (default: the office's west and east, "closed")."""
    closed = closed or {"west": "closed", "east": "closed"}
    groups = tuple(closed)
    m = folder / "metrics"
    summary = json.loads((m / "summary.json").read_text())
    grid = summary["grids"][0]
    sensors = ours_csv(m / f"{grid_name}.csv")
    states = DynamicSchedule.from_json(str(folder / "dynamic_schedule.json"))

    # DA, cDA, UDI and sDA with our schedule.
    res = AnnualDaylight(str(folder))
    da, cda, udi, udi_lo, udi_hi, _ = res.annual_metrics(states=states)
    for name, hb, key in [
        ("DA", da[0], "da_pct"),
        ("cDA", cda[0], "cda_pct"),
        ("UDI", udi[0], "udi_within_pct"),
        ("UDI below", udi_lo[0], "udi_below_pct"),
        ("UDI above", udi_hi[0], "udi_above_pct"),
    ]:
        ours = np.array([float(s[key]) for s in sensors])
        worst = float(np.abs(np.round(hb, 2) - ours).max())
        check(worst <= 0.0100001, f"{name} per sensor: worst difference {worst:.4f} points")
    sda, _ = res.spatial_daylight_autonomy(states=states)
    check(
        abs(100 * sda[0] - 100 * grid["sda"]) < 1e-9,
        f"sDA with our schedule: honeybee {100 * sda[0]:.2f}%, ours {100 * grid['sda']:.2f}%",
    )

    # ASE with every group open, under both definitions.
    info = res.grids_info[0]
    occ = res.occ_mask
    direct = sum(
        filter_array2d(res._get_array(info, lp, state=0, res_type="direct"), occ)
        for lp in groups
    )
    hb_ase, hb_hours = ase_array2d(direct, occ_hours=250, direct_threshold=1000)
    lm83_hours = (direct >= 1000).sum(axis=1)
    lm83_ase = 100 * (lm83_hours > 250).mean()
    check(
        abs(lm83_ase - 100 * grid["ase"]) < 1e-9,
        f"ASE (LM-83: >= 1000 lux, > 250 h) from honeybee's arrays {lm83_ase:.2f}%, ours {100 * grid['ase']:.2f}%",
    )
    differ = np.where((hb_hours >= 250) != (lm83_hours > 250))[0]
    ties = all(hb_hours[s] == 250 or lm83_hours[s] != hb_hours[s] for s in differ)
    check(
        ties,
        f"ASE honeybee (> 1000 lux, >= 250 h) {hb_ase:.2f}%: {len(differ)} sensors differ, all on the ties",
    )
    ours_hours = np.array([int(s["ase_hours"]) for s in sensors])
    check((ours_hours == lm83_hours).all(), "ASE hours per sensor equal ours")

    # LEED option 1, honeybee's own schedule.
    summ, summ_grid, _, _, hb_states, fail, _ = leed_option_one(str(folder), use_states=True)
    ours_leed = summary["leed_option1"]
    ours_fail = [
        l.split(",") for l in (m / "failing_hours.csv").read_text().splitlines()[1:]
    ]
    days = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334]
    ours_fail_h = sorted(
        int((days[int(r[1]) - 1] + int(r[2]) - 1) * 24 + float(r[3])) for r in ours_fail
    )
    hb_fail_h = sorted(fail.get(grid_name, []))
    check(
        hb_fail_h == ours_fail_h,
        f"LEED failing hours: honeybee {len(hb_fail_h)}, ours {len(ours_fail_h)}",
    )
    hb_points = summ["credits"] if isinstance(summ["credits"], int) else 3
    check(
        hb_points == ours_leed["points"],
        f"LEED points: honeybee {summ['credits']}, ours {ours_leed['points']}",
    )
    print(f"     LEED sDA with each's own schedule: honeybee {summ['sda']}%, ours {100 * ours_leed['sda']:.2f}%")
    # The schedules, hour by hour, and why they differ.
    ours_sched = {
        g: np.array([1 if l == closed[g] else 0 for l in (m / f"{g}.states.csv").read_text().split()])
        for g in groups
    }
    hb_sched = {g: np.array(hb_states[g]["values"]) for g in groups}
    hours = np.where(np.any([ours_sched[g] != hb_sched[g] for g in groups], axis=0))[0]
    suh = [int(h) for h in res.sun_up_hours]
    col = {h: j for j, h in enumerate(suh)}
    arrays = {
        (g, s): res._get_array(info, g, state=s, res_type="direct") for g in groups for s in (0, 1)
    }

    def share(h, sched):
        j = col[h]
        total = sum(arrays[(g, sched[g][h])][:, j] for g in groups)
        return (total >= 1000).sum() / total.size

    order, failing = 0, 0
    for h in hours:
        o = share(h, ours_sched)
        b = share(h, hb_sched)
        if h in hb_fail_h:
            failing += 1
        elif o <= 0.02 and b <= 0.02:
            order += 1
    check(
        order + failing == len(hours),
        f"state schedules differ in {len(hours)} hours of 8760: {failing} failing hours (honeybee "
        f"leaves the groups open, we close them), {order} where both pass the 2% rule (search order)",
    )

    # EN 17037 on our daylight hours and our schedule.
    dl = np.loadtxt(m / "daylight_hours.csv").astype(int)
    res_dl = AnnualDaylight(str(folder), schedule=dl.tolist())
    total = filter_array2d(res_dl._array_from_states(info, states=states, zero_array=True), res_dl.occ_mask)
    en = en17037_compute(total, info)
    for level in grid["en17037"]["levels"]:
        name = level["level"]
        t = en["target_types"]["Target Illuminance"]["levels"][name]["sda"]
        mi = en["target_types"]["Minimum Illuminance"]["levels"][name]["sda"]
        check(
            abs(t - 100 * level["target_share"]) < 1e-9 and abs(mi - 100 * level["minimum_share"]) < 1e-9,
            f"EN 17037 {name}: target {t:.2f}% / minimum {mi:.2f}% (ours {100 * level['target_share']:.2f}% / {100 * level['minimum_share']:.2f}%)",
        )
    lv = {0: None, 1: "minimum", 2: "medium", 3: "high"}
    hb_level = min(
        int(en["target_types"][k]["compliance_level"][0]) for k in ("Target Illuminance", "Minimum Illuminance")
    )
    check(lv[hb_level] == grid["en17037"]["level"], f"EN 17037 level: honeybee {lv[hb_level]}, ours {grid['en17037']['level']}")


if __name__ == "__main__":
    main()
