#!/usr/bin/env python3
"""Cross-check of `daylight import honeybee` on a model built with honeybee's API.

Builds a model with honeybee-core and honeybee-radiance 1.66.299: a 6 x 8 x 3 m
room (Room.from_box), two apertures on its south face, each its own aperture
group with two states, a clear one (the straight-through Klems BSDF of
crates/bsdf/tests/fixtures, Ignis, MIT) and blinds (scenes/office/blinds30.xml,
genBSDF via LBNL-ETA/frads, see scenes/office/LICENSE-frads.txt), and a sensor
grid from the floor (1 m, 0.8 m up). Writes it with honeybee-radiance's
model_to_rad_folder, runs `daylight import honeybee` on the folder, then
`daylight run` with `output.layout = "honeybee"`, LM-83 operated blinds, LEED
and EN 17037 on the Oakland weather, and compares our results with
honeybee-radiance-postprocess exactly as check.py does (its compare(), with
the same named definition differences).

Usage: model_check.py DAYLIGHT_BINARY [REPO_ROOT]; exits 1 on a mismatch.
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from honeybee.aperture import Aperture
from honeybee.model import Model
from honeybee.room import Room
from honeybee_radiance.dynamic import RadianceSubFaceState
from honeybee_radiance.modifier.material import BSDF
from honeybee_radiance.writer import model_to_rad_folder
from ladybug_geometry.geometry3d import Face3D, Point3D

import check

CLEAR = "crates/bsdf/tests/fixtures/simple_klems_through_trans.xml"
BLINDS = "scenes/office/blinds30.xml"


def model(repo: Path, tmp: Path) -> Model:
    """The room with two aperture groups, each clear or with blinds."""
    clear_xml = tmp / "clear.xml"
    blinds_xml = tmp / "blinds30.xml"
    shutil.copy(repo / CLEAR, clear_xml)
    shutil.copy(repo / BLINDS, blinds_xml)
    room = Room.from_box("office", 6, 8, 3)
    south = [f for f in room.faces if abs(f.normal.y + 1) < 1e-9][0]
    for k, (x0, x1) in enumerate([(0.5, 2.7), (3.3, 5.5)]):
        geo = Face3D([Point3D(x0, 0, 0.8), Point3D(x1, 0, 0.8), Point3D(x1, 0, 2.4), Point3D(x0, 0, 2.4)])
        ap = Aperture(f"win_{k}", geo)
        south.add_aperture(ap)
        ap.properties.radiance.dynamic_group_identifier = f"group_{k}"
        # BSDF materials face +Z into the room as Radiance's BSDF expects;
        # honeybee writes the up vector it is given
        clear = RadianceSubFaceState(BSDF(str(clear_xml), identifier=f"clear_{k}", up_orientation=(0, 0, 1)))
        blinds = RadianceSubFaceState(BSDF(str(blinds_xml), identifier=f"blinds_{k}", up_orientation=(0, 0, 1)))
        ap.properties.radiance.states = [clear, blinds]
    m = Model("hb_office", [room], units="Meters", tolerance=0.01)
    grid = room.properties.radiance.generate_sensor_grid(1.0, offset=0.8)
    grid.identifier = "office_grid"
    m.properties.radiance.add_sensor_grid(grid)
    return m


def main():
    binary = Path(sys.argv[1]).resolve()
    repo = Path(sys.argv[2] if len(sys.argv) > 2 else Path(__file__).parents[2]).resolve()
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        folder = tmp / "hb_office"
        model_to_rad_folder(model(repo, tmp), str(folder))
        shutil.copy(repo / "scenes" / "weather" / "oakland.epw", folder / "oakland.epw")
        subprocess.run(
            [str(binary), "import", "honeybee", str(folder), "--weather", "oakland.epw"],
            check=True,
        )
        cfg = folder / "daylight.toml"
        text = cfg.read_text()
        check.check("[[windows]]" in text and "office_grid" in text, "import wrote the groups and the grid")
        text = text.replace("[output]\n", '[output]\nlayout = "honeybee"\n')
        text = text.replace("[metrics]\n", "[metrics]\nleed = true\nen17037 = true\n")
        text += '\n[simulation]\npreset = "draft"\nbackend = "cpu"\n'
        cfg.write_text(text)
        subprocess.run([str(binary), "run", str(cfg)], check=True, stdout=subprocess.DEVNULL)
        check.compare(
            folder / "results",
            grid_name="office_grid",
            closed={"group_0": "1_group_0", "group_1": "1_group_1"},
        )
    if check.FAIL:
        print(f"{len(check.FAIL)} mismatches")
        sys.exit(1)
    print("honeybee-radiance-postprocess agrees on the honeybee model")


if __name__ == "__main__":
    main()
