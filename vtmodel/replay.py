"""Offline replay of a run with Exudyn: the solution viewer on a desktop, or raytraced frames headless.

A run writes Exudyn's solution file with ``simulate(..., solution_file=path)``; its
:class:`~vtmodel.results.Results` carry, in ``metadata``, the path of that file, the
chain (bodies and their scale to physical motion) and the geometry (cam profile
table, base radius, rocker arms).  The replay builds a *display-only* Exudyn
system from those: one ``Node1D`` per body and an ``ObjectGround`` whose
graphics user function draws, at the state of Exudyn's Visualization
configuration, the cam as its real profile rotated to the current cam angle
and the tappet, pushrod, rocker, valve and spring to scale (side view, metres).
No engine parameters and no contact law are needed.

Desktop::

    python -m vtmodel.replay run.h5            # opens exudyn.interactive.SolutionViewer

Headless (no display: ``SC.renderer.Start()`` would abort the process, so the
software raytracer ``SC.renderer.RedrawAndGetImage(useRaytracer=True)`` is used)::

    python -m vtmodel.replay run.h5 --frames out/ --gif out/replay.gif
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from contact.errors import ParameterError

# drawing dimensions [m] of the parts whose size the parameters do not give (representative, GX160 class)
TAPPET_SIZE = (0.020, 0.030)
PUSHROD_LENGTH = 0.110
PUSHROD_DIAMETER = 0.005
ROCKER_THICKNESS = 0.006
VALVE_STEM_LENGTH = 0.080
VALVE_HEAD = (0.026, 0.003)
SPRING_LENGTH = 0.035
SPRING_COILS = 7
DEPTH = 0.008

COLORS = {"cam": [0.45, 0.55, 0.75, 1.0], "tappet": [0.9, 0.55, 0.15, 1.0], "pushrod": [0.6, 0.6, 0.6, 1.0],
          "rocker": [0.3, 0.6, 0.35, 1.0], "valve": [0.75, 0.2, 0.2, 1.0], "spring": [0.2, 0.2, 0.2, 1.0],
          "ground": [0.55, 0.5, 0.45, 1.0]}


def cam_outline(profile_angle, profile_lift, profile_slope, base_radius, cam_angle, points=240):
    """Outline of a flat-follower cam rotated to ``cam_angle`` (2-D vertices [m]).

    For the flat-faced follower the contact point at cam angle theta sits at
    (e, rb + s) = (s', rb + s) in the fixed frame (SPEC section 3).  Seen from the
    cam it is that point rotated back by theta, so the outline drawn at the current
    angle phi is R(phi - theta) (s'(theta), rb + s(theta)) over theta; at theta = phi
    it touches the follower face at its contact offset.
    """
    angle = np.asarray(profile_angle, dtype=float)  # one period, without its end point
    theta = np.linspace(-math.pi, math.pi, points, endpoint=False)
    s = np.interp(theta, angle, np.asarray(profile_lift, dtype=float), period=2 * math.pi)
    ds = np.interp(theta, angle, np.asarray(profile_slope, dtype=float), period=2 * math.pi)
    x, y = ds, base_radius + s
    rotation = cam_angle - theta
    return np.column_stack([x * np.cos(rotation) - y * np.sin(rotation), x * np.sin(rotation) + y * np.cos(rotation)])


def _quad(graphics, corners, color):
    corners = np.asarray(corners, dtype=float)
    x, y = corners[:, 0], corners[:, 1]
    if np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)) < 0.0:  # clockwise: extrusion wants counter-clockwise
        corners = corners[::-1]
    vertices = [list(map(float, c)) for c in corners]
    segments = [[i, (i + 1) % len(vertices)] for i in range(len(vertices))]
    return graphics.SolidExtrusion(vertices, segments, DEPTH, pOff=[0.0, 0.0, -0.5 * DEPTH], color=color)


def _box(graphics, x0, y0, x1, y1, color):
    return graphics.Brick([0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0], [abs(x1 - x0), abs(y1 - y0), DEPTH], color=color)


def scene(metadata, time, coordinates, graphics):
    """Graphics data of the train at ``time`` [s] with Exudyn coordinates ``coordinates`` [referred m]."""
    geometry, chain = metadata["geometry"], metadata["chain"]
    names = [body["name"] for body in chain["bodies"]]
    scales = [body["scale"] for body in chain["bodies"]]
    z = {name: float(coordinates[i]) * scales[i] for i, name in enumerate(names)}
    tappet = z.get("tappet", 0.0)
    valve = z.get("valve", 0.0)
    pushrod = z.get("pushrod", tappet)
    rocker = z.get("rocker", tappet)
    rb = geometry["base_radius"]
    cam_angle = metadata["start_angle"] + metadata["cam_speed"] * time
    items = []
    outline = cam_outline(geometry["profile_angle"], geometry["profile_lift"], geometry["profile_slope"], rb,
                          cam_angle)
    items.append(_quad(graphics, outline, COLORS["cam"]))
    items.append(graphics.Cylinder([0.0, 0.0, -DEPTH], [0.0, 0.0, 2.2 * DEPTH], 0.15 * rb, color=COLORS["ground"]))
    width, height = TAPPET_SIZE
    layout = geometry["layout"]
    cam_lash = geometry["lash"] if geometry["lash_location"] == "cam" else 0.0
    tip_lash = geometry["lash"] - cam_lash
    face = rb + cam_lash + tappet
    items.append(_box(graphics, -0.5 * width, face, 0.5 * width, face + height, COLORS["tappet"]))
    if layout == "bucket":
        # the valve stands on the bucket (drawn with the cam below, the valve opening upwards)
        x0 = 0.0
        direction = 1.0
        stem_top = rb + cam_lash + height + tip_lash
    else:
        bottom = face + height
        top = rb + height + PUSHROD_LENGTH + pushrod
        items.append(_box(graphics, -0.5 * PUSHROD_DIAMETER, bottom, 0.5 * PUSHROD_DIAMETER, top, COLORS["pushrod"]))
        a = geometry["pushrod_arm"] or 0.018
        b = geometry["valve_arm"] or 0.020
        pivot_x = a
        pivot_y = rb + height + PUSHROD_LENGTH + 0.5 * ROCKER_THICKNESS
        angle = rocker / a  # the cup rises by the rocker coordinate, the valve end falls by r times it
        cup = np.array([pivot_x - a * math.cos(angle), pivot_y + a * math.sin(angle)])
        end = np.array([pivot_x + b * math.cos(angle), pivot_y - b * math.sin(angle)])
        normal = np.array([math.sin(angle), math.cos(angle)]) * 0.5 * ROCKER_THICKNESS
        items.append(_quad(graphics, [cup - normal, end - normal, end + normal, cup + normal], COLORS["rocker"]))
        items.append(graphics.Cylinder([pivot_x, pivot_y, -DEPTH], [0.0, 0.0, 2.2 * DEPTH], 0.003,
                                       color=COLORS["ground"]))
        x0 = pivot_x + b
        direction = -1.0
        stem_top = pivot_y - 0.5 * ROCKER_THICKNESS - tip_lash
    # valve: tip at stem_top moved by the valve lift in the opening direction
    tip_y = stem_top + direction * valve
    head_y = tip_y + direction * VALVE_STEM_LENGTH
    low, high = sorted((tip_y, head_y))
    items.append(_box(graphics, x0 - 0.0035, low, x0 + 0.0035, high, COLORS["valve"]))
    head_w, head_h = VALVE_HEAD
    h0, h1 = sorted((head_y, head_y + direction * head_h))
    items.append(_box(graphics, x0 - 0.5 * head_w, h0, x0 + 0.5 * head_w, h1, COLORS["valve"]))
    # seat: fixed, where the head rests at zero lift
    seat_y = stem_top + direction * (VALVE_STEM_LENGTH + head_h)
    for side in (-1.0, 1.0):
        xs = x0 + side * (0.5 * head_w + 0.004)
        items.append(_box(graphics, xs - 0.004, seat_y, xs + 0.004, seat_y + direction * 0.006, COLORS["ground"]))
    # spring between the retainer (moves with the valve) and the fixed spring seat
    retainer = tip_y + direction * 0.006
    spring_seat = stem_top + direction * (0.006 + SPRING_LENGTH)
    coils = np.linspace(retainer, spring_seat, SPRING_COILS)
    for y in coils:
        items.append(_box(graphics, x0 - 0.011, y - 0.0008, x0 + 0.011, y + 0.0008, COLORS["spring"]))
    items.append(_box(graphics, x0 - 0.014, min(retainer, retainer + direction * 0.002),
                      x0 + 0.014, max(retainer, retainer + direction * 0.002), COLORS["spring"]))
    return items


def build_replay_system(results):
    """A display-only Exudyn system for ``results`` (needs ``metadata['chain']`` and ``['geometry']``).

    Returns
    -------
    (SystemContainer, MainSystem)
    """
    import exudyn as exu
    import exudyn.graphics as graphics
    import exudyn.itemInterface as items

    metadata = results.metadata if hasattr(results, "metadata") else results
    for key in ("chain", "geometry", "cam_speed", "start_angle"):
        if key not in metadata:
            raise ParameterError(f"results.metadata[{key!r}]", None, "", "present (a file written by simulate)")
    system_container = exu.SystemContainer()
    mbs = system_container.AddSystem()
    for body in metadata["chain"]["bodies"]:
        node = mbs.AddNode(items.Node1D(name=body["name"], referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                        initialVelocities=[0.0]))
        mbs.AddObject(items.ObjectMass1D(nodeNumber=node, mass=max(body["mass_referred"], 1e-6),
                                         visualization={"show": False, "graphicsData": []}))
    if metadata["chain"].get("cam_coordinate") is not None:  # the driven cam coordinate comes last
        node = mbs.AddNode(items.Node1D(name="cam", referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                        initialVelocities=[0.0]))
        mbs.AddObject(items.ObjectMass1D(nodeNumber=node, mass=1.0, visualization={"show": False, "graphicsData": []}))

    def draw(mbs_, item_number):
        data = mbs_.systemData
        time = data.GetTime(exu.ConfigurationType.Visualization)
        coordinates = data.GetODE2Coordinates(exu.ConfigurationType.Visualization)
        return scene(metadata, time, coordinates, graphics)

    mbs.AddObject(items.ObjectGround(visualization={"show": True, "graphicsDataUserFunction": draw,
                                                    "graphicsData": []}))
    mbs.Assemble()
    settings = system_container.visualizationSettings
    settings.view0.scene.drawCoordinateSystem = False
    settings.view0.scene.drawWorldBasis = False
    settings.general.showSolverInformation = False
    settings.general.showSolutionInformation = False
    settings.view0.window.showComputationInfo = False
    settings.general.autoFitScene = False
    settings.openGL.advanced.initialCenterPoint = [0.02, 0.07, 0.0]
    settings.openGL.advanced.initialMaxSceneSize = 0.25
    settings.openGL.advanced.initialZoom = 0.105
    return system_container, mbs


def load_solution(results):
    """Exudyn's solution dictionary of a run (``exudyn.utilities.LoadSolutionFile``)."""
    from exudyn.utilities import LoadSolutionFile

    path = results.metadata.get("solution_file")
    if not path or not Path(path).exists():
        raise ParameterError("results.metadata['solution_file']", path, "",
                             "an existing Exudyn solution file (run simulate(..., solution_file=...))")
    return LoadSolutionFile(path, safeMode=True, verbose=False)


def _set_row(mbs, solution, row):
    import exudyn as exu
    from exudyn.utilities import SetSolutionState

    for configuration in (exu.ConfigurationType.Current, exu.ConfigurationType.Visualization):
        SetSolutionState(mbs, solution, row, configuration, sendRedrawSignal=False)
        mbs.systemData.SetTime(float(solution["data"][row][0]), configuration)


def render_frames(results, directory, *, frames=24, size=(480, 360), gif=None, mp4=None, fps=12):
    """Render ``frames`` evenly spaced solution rows headless (software raytracer) to PNG files.

    Parameters
    ----------
    results : Results  (with a solution file, see :func:`load_solution`)
    directory : str or Path  Where ``frame_0000.png`` ... are written.
    frames : int  Number of frames (>= 1).
    size : (int, int)  Width, height [pixel].
    gif : str or Path, optional  Also write an animated GIF (Pillow).
    mp4 : str or Path, optional  Also write an MP4 (needs ffmpeg through matplotlib; ParameterError otherwise).
    fps : float  Frame rate of the GIF/MP4 [1/s].

    Returns
    -------
    list of Path  The PNG files.
    """
    from PIL import Image

    frames = int(frames)
    if frames < 1:
        raise ParameterError("frames", frames, "-", ">= 1")
    solution = load_solution(results)
    system_container, mbs = build_replay_system(results)
    system_container.visualizationSettings.view0.window.renderWindowSize = [int(size[0]), int(size[1])]
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    rows = np.unique(np.linspace(0, solution["nRows"] - 1, frames).round().astype(int))
    paths, images = [], []
    for index, row in enumerate(rows):
        _set_row(mbs, solution, int(row))
        image = system_container.renderer.RedrawAndGetImage(useRaytracer=True)
        path = directory / f"frame_{index:04d}.png"
        Image.fromarray(np.ascontiguousarray(image)).save(path)
        paths.append(path)
        images.append(Image.fromarray(np.ascontiguousarray(image)))
    if gif is not None:
        images[0].save(gif, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    if mp4 is not None:
        _write_mp4(paths, mp4, fps)
    return paths


def _write_mp4(paths, target, fps):
    import shutil
    import subprocess

    if shutil.which("ffmpeg") is None:
        raise ParameterError("mp4", str(target), "", "a system with ffmpeg on PATH (or use gif=)")
    pattern = str(Path(paths[0]).parent / "frame_%04d.png")
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", str(fps), "-i", pattern,
                    "-pix_fmt", "yuv420p", str(target)], check=True)


def view(results):
    """Open Exudyn's ``SolutionViewer`` on the run (needs a display and tkinter)."""
    import os

    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and os.name != "nt":
        raise ParameterError("DISPLAY", None, "", "a desktop display (use render_frames headless)")
    from exudyn.interactive import SolutionViewer

    solution = load_solution(results)
    system_container, mbs = build_replay_system(results)
    SolutionViewer(mbs, solution, title=f"{results.metadata.get('engine', '')} valve train")


def main(argv=None):
    """Command line: ``python -m vtmodel.replay results.h5 [--frames DIR [--gif F] [--mp4 F] [-n N]]``."""
    from .cli_errors import OneLineParser
    from .results import load_results

    parser = OneLineParser(prog="valvetrain replay", description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results file (HDF5) of a run with solution_file=")
    parser.add_argument("--frames", help="render headless PNG frames into this directory")
    parser.add_argument("--gif", help="also write an animated GIF")
    parser.add_argument("--mp4", help="also write an MP4 (ffmpeg)")
    parser.add_argument("-n", "--count", type=int, default=48, help="number of frames")
    args = parser.parse_args(argv)
    results = load_results(args.results)
    if args.frames:
        paths = render_frames(results, args.frames, frames=args.count, gif=args.gif, mp4=args.mp4)
        print(f"{len(paths)} frames in {args.frames}")
    else:
        view(results)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
