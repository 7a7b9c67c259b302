"""What `simulate` writes: the run as CSV, a plot of it, an animation of the motion.

matplotlib draws without a display (its Agg backend); an animation is a GIF (Pillow, which
matplotlib brings) or an MP4 (ffmpeg, where installed).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from lagrangegen.errors import SpecError
from lagrangegen.simulate import Run

PLOT_FORMATS = (".png", ".svg", ".pdf")
ANIMATION_FORMATS = (".gif", ".mp4")
FRAMES_PER_SECOND = 25


def csv_text(run: Run) -> str:
    """A header row naming the columns (t, each q, each q' as `q1'`, each u, T, V), then one row
    per sample at full double precision (repr: the shortest text that reads back exactly)."""
    lines = [",".join(run.names)]
    lines.extend(",".join(repr(float(x)) for x in row) for row in run.table)
    return "\n".join(lines) + "\n"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot(run: Run, path: Path) -> None:
    """q(t), q'(t), and the energy: its relative drift for a conservative system, else the
    energy beside its start plus the work of inputs and dissipation (the power balance); a
    constrained system's multipliers (its constraint forces) below. Titled with the system,
    labelled with the description's units (t in s unless it says), legends beside the axes."""
    plt = _pyplot()
    t = run.column("t")
    rows = 4 if run.multipliers else 3
    figure, axes_list = plt.subplots(rows, 1, figsize=(9.5, 3 * rows), sharex=True)
    positions, rates, energy = axes_list[:3]
    units = dict(run.units)
    time_unit = units.get("t", "s")
    unit_of = {name: units.get(name) for name in run.coordinates}
    unit_of.update({rate: f"{units[q]}/{time_unit}" for q, rate in zip(run.coordinates, run.rates) if q in units})
    labelled = lambda name: f"{name} [{unit_of[name]}]" if unit_of.get(name) else name
    for name in run.multipliers:
        axes_list[3].plot(t, run.column(name), label=name)
    if run.multipliers:
        axes_list[3].set_ylabel("multipliers")
    for name in run.coordinates:
        positions.plot(t, run.column(name), label=labelled(name))
    for name in run.rates:
        rates.plot(t, run.column(name), label=labelled(name))
    shared = {unit_of.get(name) for name in run.coordinates}
    positions.set_ylabel("q" + (f" [{shared.pop()}]" if len(shared) == 1 and None not in shared else ""))
    shared_rate = {unit_of.get(name) for name in run.rates}
    rates.set_ylabel(("q'" if all(name.endswith("'") for name in run.rates) else "v")  # (a free-flyer's)
                     + (f" [{shared_rate.pop()}]" if len(shared_rate) == 1 and None not in shared_rate else ""))
    if run.title:
        figure.suptitle(run.title)
    total = run.column("T") + run.column("V")
    if run.conservative:
        scale = max(abs(total[0]), np.abs(run.column("T")).max(), np.abs(run.column("V")).max(), 1e-300)
        energy.plot(t, (total - total[0]) / scale, label="(E - E(0)) / max |E|")
        energy.set_ylabel("relative energy drift")
    else:
        energy.plot(t, total, label="E = T + V")
        energy.plot(t, total[0] + run.work, "--", label="E(0) + work of inputs and dissipation")
        energy.set_ylabel("energy")
    axes_list[-1].set_xlabel(f"t [{time_unit}]")
    for axes in axes_list:
        axes.grid(True, alpha=0.3)
        axes.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")  # beside the axes, off the data
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def _plane(points: np.ndarray) -> tuple[int, int]:
    """The two world axes the points move in most (a planar system: x and y)."""
    spread = points.reshape(-1, 3).max(axis=0) - points.reshape(-1, 3).min(axis=0)
    first, second = sorted(np.argsort(spread)[-2:])
    return int(first), int(second)


def animate(run: Run, path: Path, step=lambda *args: None) -> None:
    """The links drawn from the base through each body's point in turn, the last point's trace;
    a planar body with an angle as a bar through its point (the ball-and-beam's beam). Where every
    drawn body is such a body and none moves (a drive train: motor, gears, load), each is a disk
    of its own in a row, its spoke turning with its angle."""
    if run.points.shape[1] == 0:
        raise SpecError(None, "--animate: the system has no bodies to draw")
    if path.suffix.lower() == ".mp4" and shutil.which("ffmpeg") is None:
        raise SpecError(None, "--animate: an MP4 needs ffmpeg, which is not installed (a .gif needs nothing)")
    plt = _pyplot()
    from matplotlib import animation

    t = run.column("t")
    frames = np.unique(np.searchsorted(t, np.arange(0.0, t[-1] + 1e-12, 1.0 / FRAMES_PER_SECOND)).clip(0, len(t) - 1))
    angles = run.angles if run.angles is not None else np.full(run.points.shape[:2], np.nan)
    turning = [j for j in range(angles.shape[1]) if not np.isnan(angles[0, j])]
    resting = np.ptp(run.points, axis=0).max(initial=0.0) == 0.0
    figure, axes = plt.subplots(figsize=(6, 6))
    axes.set_aspect("equal")
    axes.grid(True, alpha=0.3)
    clock = axes.text(0.02, 0.95, "", transform=axes.transAxes)
    if resting and len(turning) == angles.shape[1]:
        draw = _rotors(axes, run, angles, clock, step, frames)
    else:
        draw = _links(axes, run, angles, turning, clock, step, frames)
    movie = animation.FuncAnimation(figure, draw, frames=frames, blit=True)
    writer = animation.PillowWriter(fps=FRAMES_PER_SECOND) if path.suffix.lower() == ".gif" else \
        animation.FFMpegWriter(fps=FRAMES_PER_SECOND)
    movie.save(str(path), writer=writer)
    plt.close(figure)


def _links(axes, run, angles, turning, clock, step, frames):
    """The drawing of a mechanism: its points joined from the base, bodies with an angle as bars."""
    t = run.column("t")
    a, b = _plane(run.points)
    chain = np.concatenate([np.zeros((len(t), 1, 3)), run.points], axis=1)  # from the base (the origin)
    x, y = chain[:, :, a], chain[:, :, b]
    reach = max(np.abs(x).max(), np.abs(y).max(), 1e-9) * 1.1
    axes.set_xlim(-reach, reach)
    axes.set_ylim(-reach, reach)
    axes.set_xlabel("xyz"[a])
    axes.set_ylabel("xyz"[b])
    links, = axes.plot([], [], "o-", lw=2, color="tab:blue")
    trace, = axes.plot([], [], "-", lw=1, color="tab:orange", alpha=0.7)
    bars = [axes.plot([], [], "-", lw=4, color="tab:green", alpha=0.8)[0] for _ in turning]
    half = 0.5 * reach

    def draw(k):
        step("drawing the animation", int(np.searchsorted(frames, k)), len(frames))
        links.set_data(x[k], y[k])
        trace.set_data(x[: k + 1, -1], y[: k + 1, -1])
        clock.set_text(f"t = {t[k]:.2f}")
        for bar, j in zip(bars, turning):
            c, s = half * np.cos(angles[k, j]), half * np.sin(angles[k, j])
            bar.set_data([x[k, j + 1] - c, x[k, j + 1] + c], [y[k, j + 1] - s, y[k, j + 1] + s])
        return (links, trace, clock, *bars)

    return draw


def _rotors(axes, run, angles, clock, step, frames):
    """The drawing of a drive train: a disk per body in a row, named, its spoke at its angle."""
    from matplotlib.patches import Circle

    t = run.column("t")
    centres = 2.5 * np.arange(angles.shape[1])
    axes.set_xlim(-1.5, centres[-1] + 1.5)
    axes.set_ylim(-1.5 - 0.5 * centres[-1], 1.5 + 0.5 * centres[-1])
    axes.set_xticks([])
    axes.set_yticks([])
    for centre, name in zip(centres, run.bodies or [""] * len(centres)):
        axes.add_patch(Circle((centre, 0.0), 1.0, color="tab:blue", alpha=0.25))
        axes.text(centre, -1.3, name, ha="center", va="top")
    spokes = [axes.plot([], [], "-", lw=3, color="tab:blue")[0] for _ in centres]

    def draw(k):
        step("drawing the animation", int(np.searchsorted(frames, k)), len(frames))
        clock.set_text(f"t = {t[k]:.2f}")
        for spoke, centre, angle in zip(spokes, centres, angles[k]):
            spoke.set_data([centre, centre + np.cos(angle)], [0.0, np.sin(angle)])
        return (clock, *spokes)

    return draw
