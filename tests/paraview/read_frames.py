"""ParaView output read back with VTK's own readers (docs/paraview.md).

Runs `hopper run --vtk DIR` on a small wet hopper and checks, with vtkXMLPolyDataReader, every file
the two .pvd series name: the series' times against each frame's TimeValue, the particles' arrays
and their physics (a settled bed's contact count, its bridges' count against the run's summary),
the bridges' ends and forces against the liquid-bridge law's bounds, the walls and the outlet's
geometry against the scene, and the files' size as binary data.

Usage: read_frames.py HOPPER_BINARY
"""
import json
import math
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

DIAMETER_M = 2.24e-3
OUTLET_WIDTH_M = 0.012
THICKNESS_M = 5.6e-3
BIN_WIDTH_M = 0.03
SCENE = f"""name: tiny-wet
particles: {{count: 150, diameter_m: {DIAMETER_M}, density_kg_m3: 2500}}
material: {{youngs_modulus_pa: 5.0e7}}
hopper: {{bin_width_m: {BIN_WIDTH_M}, bin_height_m: 0.05, outlet_width_m: {OUTLET_WIDTH_M},
          half_angle_deg: 60, thickness_m: {THICKNESS_M}}}
liquid: {{surface_tension_n_m: 0.072, content: 0.01, viscosity_pa_s: 1.0e-3}}
discharge: {{end_mass_fraction: 0.6}}
output: {{sample_interval_s: 0.01, vtk_interval_s: 0.02}}
"""

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
    return condition


class ErrorObserver:
    def __init__(self):
        self.messages = []

    def __call__(self, caller, event):
        self.messages.append(event)


def read(path):
    reader = vtkXMLPolyDataReader()
    observer = ErrorObserver()
    reader.AddObserver(vtkCommand.ErrorEvent, observer)
    reader.AddObserver(vtkCommand.WarningEvent, observer)
    reader.SetFileName(str(path))
    reader.Update()
    check(not observer.messages, f"{path.name}: VTK's reader reported {observer.messages}")
    return reader.GetOutput()


def array(data, name, components):
    values = data.GetArray(name)
    if not check(values is not None, f"no array {name}"):
        return None
    check(values.GetNumberOfComponents() == components,
          f"{name} has {values.GetNumberOfComponents()} components, not {components}")
    return vtk_to_numpy(values)


def series(directory, phase):
    """The .pvd's frames: [(time, {part name: file})], in file order."""
    root = ElementTree.parse(directory / f"{phase}.pvd").getroot()
    check(root.get("type") == "Collection", f"{phase}.pvd is not a collection")
    frames = {}
    for dataset in root.iter("DataSet"):
        time = float(dataset.get("timestep"))
        frames.setdefault(time, {})[dataset.get("name")] = dataset.get("file")
    return sorted(frames.items())


def mikami_wall_contact_force_n(volume_ratio, surface_tension, radius_m):
    """The sphere-wall bridge at contact, pi gamma R (exp(B) + C) at beta = 0: the largest force
    any bridge of this scene holds (docs/physics.md, Wet cohesion)."""
    ln_v = math.log(volume_ratio)
    b = -0.012 * ln_v + 1.2
    c = 0.013 * ln_v + 0.18
    return math.pi * surface_tension * radius_m * (math.exp(b) + c)


def check_walls(walls, phase, name):
    kind = array(walls.GetCellData(), "kind", 1)
    points = vtk_to_numpy(walls.GetPoints().GetData())
    expected_slot = 1 if phase == "fill" else 2  # the gate while closed, then the outlet
    check(list(kind).count(3 - expected_slot) == 0, f"{name}: both gate and outlet")
    if not check(list(kind).count(expected_slot) == 1, f"{name}: slot kinds {list(kind)}"):
        return
    slot = [c for c in range(walls.GetNumberOfCells()) if kind[c] == expected_slot][0]
    ids = walls.GetCell(slot).GetPointIds()
    corners = [points[ids.GetId(k)] for k in range(ids.GetNumberOfIds())]
    xs = sorted({round(p[0], 12) for p in corners})
    check(xs == [round(-OUTLET_WIDTH_M / 2, 12), round(OUTLET_WIDTH_M / 2, 12)],
          f"{name}: slot spans x {xs}")
    check(all(p[2] == 0 for p in corners), f"{name}: slot not at z = 0")
    check(sorted({p[1] for p in corners}) == [0, THICKNESS_M], f"{name}: slot's y extent")
    check(abs(points[:, 0]).max() <= BIN_WIDTH_M / 2 * (1 + 1e-12), f"{name}: a wall outside the bin")


def main():
    hopper = sys.argv[1]
    with tempfile.TemporaryDirectory() as temporary:
        directory = Path(temporary)
        (directory / "scene.yaml").write_text(SCENE)
        frames_dir = directory / "frames"
        frames_dir.mkdir()
        run = subprocess.run([hopper, "run", "--json", "--quiet", "--vtk", str(frames_dir),
                              str(directory / "scene.yaml")], capture_output=True, text=True)
        if run.returncode != 0:
            print(f"hopper run failed ({run.returncode}): {run.stderr}")
            return 1
        summary = json.loads(run.stdout)
        particles = int(summary["particles"])  # int64: a string in the JSON mapping
        liquid = summary["liquid"]
        largest_force = mikami_wall_contact_force_n(liquid["volume_ratio"],
                                                    summary["surface_tension_n_m"], DIAMETER_M / 2)
        frames_read = 0
        for phase in ("fill", "discharge"):
            frames = series(frames_dir, phase)
            check(len(frames) >= 2, f"{phase}.pvd lists {len(frames)} frames")
            times = [time for time, _ in frames]
            check(times[0] == 0, f"{phase} series starts at {times[0]} s")
            live = particles
            for time, parts in frames:
                if not check(set(parts) == {"particles", "bridges", "walls"},
                             f"{phase} t={time}: parts {sorted(parts)}"):
                    continue
                frames_read += 1
                grains = read(frames_dir / parts["particles"])
                bridges = read(frames_dir / parts["bridges"])
                walls = read(frames_dir / parts["walls"])
                for name, data in (("particles", grains), ("bridges", bridges), ("walls", walls)):
                    stamp = data.GetFieldData().GetArray("TimeValue")
                    check(stamp is not None and stamp.GetValue(0) == time,
                          f"{parts[name]}: TimeValue differs from the series' {time}")
                n = grains.GetNumberOfPoints()
                check(grains.GetNumberOfVerts() == n, f"{parts['particles']}: not one vertex each")
                check(n <= live, f"{parts['particles']}: {n} particles after {live}")
                live = n
                ids = array(grains.GetPointData(), "id", 1)
                radius = array(grains.GetPointData(), "radius_m", 1)
                array(grains.GetPointData(), "velocity_m_s", 3)
                array(grains.GetPointData(), "angular_velocity_rad_s", 3)
                contacts = array(grains.GetPointData(), "contacts", 1)
                check(len(set(ids)) == n, f"{parts['particles']}: ids repeat")
                check(((radius > 0) & (radius <= DIAMETER_M)).all(), "a radius out of range")
                size = (frames_dir / parts["particles"]).stat().st_size
                check(size < 2000 + 80 * n, f"{parts['particles']}: {size} bytes for {n} particles")
                position = {int(i): p for i, p in zip(ids, vtk_to_numpy(grains.GetPoints().GetData()))}

                force = array(bridges.GetCellData(), "capillary_force_n", 1)
                owner = array(bridges.GetCellData(), "particle_id", 1)
                other = array(bridges.GetCellData(), "other_particle_id", 1)
                ends = vtk_to_numpy(bridges.GetPoints().GetData()) if bridges.GetNumberOfPoints() else []
                check(bridges.GetNumberOfLines() == len(force), "a bridge without its force")
                check(((force > 0) & (force <= largest_force * (1 + 1e-12))).all(),
                      f"{parts['bridges']}: a force outside (0, {largest_force}] N")
                for k in range(len(force)):
                    start, end = ends[2 * k], ends[2 * k + 1]
                    check((start == position[int(owner[k])]).all(), "a bridge not at its particle")
                    length = math.dist(start, end)
                    reach = (DIAMETER_M / 2) * (2 if other[k] >= 0 else 1) + liquid["rupture_distance_m"]
                    check(length <= reach * (1 + 1e-9) and (other[k] == -1 or int(other[k]) in position),
                          f"{parts['bridges']}: bridge {k} spans {length} m to {other[k]}")
                if phase == "discharge" and time == 0:
                    # The gate has just opened on the settled bed: its own bridges went with
                    # it (the summary counts them before), the bed's are there. One layer on the
                    # gate holds at most (W_o/d + 1)(T/d + 1) particles, each with one bridge to
                    # it. (That the frames show exactly the system's bridges is
                    # Frames.ShowEveryLiveBridgeAndLeaveTheResultAsItWas.)
                    at_opening = int(liquid["bridges_at_gate_opening"])
                    on_gate = (OUTLET_WIDTH_M / DIAMETER_M + 1) * (THICKNESS_M / DIAMETER_M + 1)
                    check(at_opening - on_gate <= len(force) < at_opening,
                          f"{len(force)} bridges once the gate opened, {at_opening} before, "
                          f"at most {on_gate:.0f} of them to the gate")
                    mean_contacts = contacts.mean()
                    check(2 < mean_contacts < 8,
                          f"a settled bed's mean contact count {mean_contacts} is outside (2, 8)")
                check_walls(walls, phase, parts["walls"])
        check(frames_read >= 4, f"only {frames_read} frames read")
    for failure in failures:
        print("FAILED:", failure)
    print(f"{frames_read} frames read back; {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
