"""CSV table and PNG figures of a learning run (seed 001 §9.1 Figs. 5-7, §9.2 Figs. 8-9).

A :class:`~dhm.sim.trials.LearningHistory` holds one summary per trial. This module writes

* a CSV table with one row per trial (:func:`write_learning_csv`), and
* four PNG figures against the trial number (:func:`learning_figures`): learned joint
  stiffness (Fig. 5), hand errors (Fig. 6), learned torque and damping (Fig. 7) and the
  interaction force (Figs. 8b, 9).

The figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never
through pyplot, under matplotlib's default style (so a user's matplotlibrc does not change
them), with a fixed size and resolution and no ``Software`` PNG text chunk: the same history
gives the same bytes on every call with the same matplotlib and fonts. Every file is written
whole or not at all.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.style
import numpy as np
import numpy.typing as npt
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dhm.errors import InputError, OutputError
from dhm.output import write_files

if TYPE_CHECKING:
    from dhm.sim.trials import LearningHistory

__all__ = [
    "FIGURE_DPI",
    "FIGURE_SIZE_IN",
    "LEARNING_CSV_COLUMNS",
    "SAMPLE_PERIOD_S",
    "learning_csv_header",
    "learning_figures",
    "learning_rows",
    "write_learning_csv",
]

FloatArray = npt.NDArray[np.float64]
Cell = str | int | float

#: The fixed CSV columns, in order: the seed's per-iteration quantities first, then the
#: extra checks. :func:`learning_csv_header` appends one ``stiffness_<joint>`` per rho joint.
LEARNING_CSV_COLUMNS: tuple[str, ...] = (
    "iteration",
    "phase",
    "stiffness_norm",
    "damping_norm",
    "torque_norm",
    "pos_error_m",
    "rot_error_rad",
    "vel_error_mps",
    "interaction_force_n",
    "ang_vel_error_rad_s",
    "final_pos_error_m",
    "final_interaction_force_n",
    "sole_motion_m",
    "max_friction_ratio",
)

#: Time between two samples of a force profile (the control period) [s].
SAMPLE_PERIOD_S = 0.01
#: Size of every figure [in]; with :data:`FIGURE_DPI` it fixes the pixel size (1000 x 700).
FIGURE_SIZE_IN = (10.0, 7.0)
#: Resolution of every figure [pixels per inch].
FIGURE_DPI = 100

_STIFFNESS_PREFIX = "stiffness_"
_PHASE_ALPHA = 0.13


# --------------------------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------------------------


def learning_csv_header(history: LearningHistory) -> tuple[str, ...]:
    """The full CSV header of a history.

    Args:
        history: The learning run.

    Returns:
        :data:`LEARNING_CSV_COLUMNS` followed by ``stiffness_<joint>`` for each rho joint.
    """
    return LEARNING_CSV_COLUMNS + tuple(_STIFFNESS_PREFIX + j for j in history.rho_joints)


def learning_rows(history: LearningHistory) -> list[dict[str, Cell]]:
    """One row per trial, keyed by :func:`learning_csv_header` (in that order).

    Args:
        history: The learning run.

    Returns:
        Rows with the iteration as int, the phase as str and every other value as float in
        the unit its column name states (stiffness columns: mean diagonal of K_rho^l
        [N m/rad]).

    Raises:
        InputError: A trial's ``stiffness_diag`` does not have one entry per rho joint.
    """
    n_rho = len(history.rho_joints)
    rows: list[dict[str, Cell]] = []
    for it in history.iterations:
        diag = np.asarray(it.stiffness_diag, dtype=float).reshape(-1)
        if diag.shape != (n_rho,):
            raise InputError(f"iteration {it.iteration}: stiffness_diag has {diag.size} "
                             f"entries, expected one per rho joint ({n_rho})")
        row: dict[str, Cell] = {"iteration": int(it.iteration), "phase": str(it.phase)}
        for column in LEARNING_CSV_COLUMNS[2:]:
            row[column] = float(getattr(it, column))
        for joint, value in zip(history.rho_joints, diag, strict=True):
            row[_STIFFNESS_PREFIX + joint] = float(value)
        rows.append(row)
    return rows


def _format_cell(value: Cell) -> str:
    """Text of one CSV cell: floats by ``repr`` (shortest exact round trip)."""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _csv_text(header: Sequence[str], rows: Sequence[dict[str, Cell]]) -> str:
    """The CSV table as text, one line per row ending in a bare newline."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_format_cell(row[c]) for c in header])
    return buf.getvalue()


def write_learning_csv(history: LearningHistory, path: Path) -> Path:
    """Write the per-trial table of a learning run as CSV.

    Args:
        history: The learning run.
        path: Destination file; its folder is created if missing.

    Returns:
        ``path``.

    Raises:
        InputError: See :func:`learning_rows`.
        OutputError: The file cannot be written (nothing is left half-written).
    """
    path = Path(path)
    text = _csv_text(learning_csv_header(history), learning_rows(history))
    write_files(path.parent, {path.name: text})
    return path


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------


def _phase_blocks(history: LearningHistory) -> list[tuple[str, int, int]]:
    """Consecutive runs of trials with the same phase: (phase, first, last iteration)."""
    blocks: list[tuple[str, int, int]] = []
    for it in history.iterations:
        if blocks and blocks[-1][0] == it.phase:
            blocks[-1] = (it.phase, blocks[-1][1], it.iteration)
        else:
            blocks.append((it.phase, it.iteration, it.iteration))
    return blocks


def _phase_colors(blocks: Sequence[tuple[str, int, int]]) -> dict[str, tuple[float, ...]]:
    """One colour per phase name, in order of first appearance."""
    palette = colormaps["tab10"]
    names = list(dict.fromkeys(b[0] for b in blocks))
    return {name: tuple(palette(i % palette.N)) for i, name in enumerate(names)}


def _iteration_axes(ax: Axes, history: LearningHistory, ylabel: str,
                    label_phases: bool = False) -> None:
    """Style an axes with the trial number on x and shade the phases when there are several.

    Args:
        ax: The axes.
        history: The learning run (for its phases).
        ylabel: Label of the y axis, with its unit.
        label_phases: Write the phase names just above the axes.
    """
    blocks = _phase_blocks(history)
    if len(blocks) > 1:
        colors = _phase_colors(blocks)
        for phase, first, last in blocks:
            ax.axvspan(first - 0.5, last + 0.5, color=colors[phase], alpha=_PHASE_ALPHA,
                       linewidth=0, zorder=0)
            if label_phases:
                ax.text(0.5 * (first + last), 1.01, f"{phase} ({first}-{last})",
                        transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=8, color=colors[phase])
    ax.set_xlim(blocks[0][1] - 0.5, blocks[-1][2] + 0.5)
    ax.set_xlabel("iteration")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def _new_figure(title: str, rows: int, cols: int = 1,
                height_ratios: Sequence[float] | None = None) -> tuple[Figure, np.ndarray]:
    """A figure of fixed size with a grid of axes and a title."""
    fig = Figure(figsize=FIGURE_SIZE_IN, dpi=FIGURE_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False,
                        gridspec_kw=None if height_ratios is None
                        else {"height_ratios": list(height_ratios)})
    fig.suptitle(title)
    return fig, axes


def _png_bytes(fig: Figure) -> bytes:
    """Render a figure to PNG bytes without any time- or version-dependent metadata."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIGURE_DPI, metadata={"Software": None})
    return buf.getvalue()


def _line(ax: Axes, x: FloatArray, y: FloatArray, **kwargs: object) -> None:
    """Plot a series, with point markers when there are few points."""
    marker = "o" if x.size <= 60 else None
    ax.plot(x, y, marker=marker, markersize=3, **kwargs)


def _stiffness_figure(history: LearningHistory, name: str) -> Figure:
    """Fig. 5: mean diagonal of K_rho^l per rho joint and its norm vs iteration."""
    fig, axes = _new_figure(f"{name}: learned joint stiffness (mean over one movement)", 2,
                            height_ratios=(2.0, 1.0))
    it = history.series("iteration").astype(float)
    diag = np.vstack([np.asarray(s.stiffness_diag, dtype=float).reshape(-1)
                      for s in history.iterations])
    cmap = colormaps["tab20"]
    top, bottom = axes[0, 0], axes[1, 0]
    for j, joint in enumerate(history.rho_joints):
        _line(top, it, diag[:, j], color=cmap(j % cmap.N), label=joint, linewidth=1.0)
    _iteration_axes(top, history, r"joint stiffness $K_{\rho,jj}$ [N m/rad]", label_phases=True)
    top.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, title="rho joint",
               title_fontsize=8)
    _line(bottom, it, history.series("stiffness_norm"), color="k", linewidth=1.2)
    _iteration_axes(bottom, history, r"$\|K_\rho\|_F$ [N m/rad]")
    return fig


def _errors_figure(history: LearningHistory, name: str) -> Figure:
    """Fig. 6: hand position, orientation, linear and angular velocity errors vs iteration."""
    fig, axes = _new_figure(f"{name}: hand tracking error (mean over one movement)", 2, 2)
    it = history.series("iteration").astype(float)
    panels = (
        (axes[0, 0], "pos_error_m", 1e3, "position error [mm]", "C0"),
        (axes[0, 1], "rot_error_rad", 1e3, "orientation error [mrad]", "C1"),
        (axes[1, 0], "vel_error_mps", 1e3, "linear velocity error [mm/s]", "C2"),
        (axes[1, 1], "ang_vel_error_rad_s", 1e3, "angular velocity error [mrad/s]", "C3"),
    )
    for ax, field, scale, ylabel, color in panels:
        _line(ax, it, scale * history.series(field), color=color, linewidth=1.2, label="mean")
        _iteration_axes(ax, history, ylabel, label_phases=ax is axes[0, 0])
    _line(axes[0, 0], it, 1e3 * history.series("final_pos_error_m"), color="C0",
          linestyle="--", linewidth=1.0, label="at the end")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    return fig


def _torque_figure(history: LearningHistory, name: str) -> Figure:
    """Fig. 7: learned feedforward torque norm, damping norm and stiffness norm vs iteration."""
    fig, axes = _new_figure(f"{name}: learned torque and impedance (mean over one movement)", 2)
    it = history.series("iteration").astype(float)
    top, bottom = axes[0, 0], axes[1, 0]
    _line(top, it, history.series("torque_norm"), color="C3", linewidth=1.2)
    _iteration_axes(top, history, r"feedforward torque $\|\tau_\rho\|$ [N m]",
                    label_phases=True)
    _line(bottom, it, history.series("damping_norm"), color="C0", linewidth=1.2,
          label=r"damping $\|B_\rho\|_F$")
    _iteration_axes(bottom, history, r"$\|B_\rho\|_F$ [N m s/rad]")
    twin = bottom.twinx()
    _line(twin, it, history.series("stiffness_norm"), color="k", linewidth=1.0,
          linestyle="--", label=r"stiffness $\|K_\rho\|_F$")
    twin.set_ylabel(r"$\|K_\rho\|_F$ [N m/rad]")
    handles = bottom.get_legend_handles_labels()[0] + twin.get_legend_handles_labels()[0]
    bottom.legend(handles=handles, loc="upper right", fontsize=8)
    return fig


def _profile_iterations(history: LearningHistory) -> list[int]:
    """Iterations whose force profile is drawn: the first and last of each phase."""
    picked: list[int] = []
    for _, first, last in _phase_blocks(history):
        for k in (first, last):
            if k not in picked:
                picked.append(k)
    return picked


def _force_figure(history: LearningHistory, name: str) -> Figure:
    """Figs. 8b-9: interaction force per iteration and its profile over the movement."""
    fig, axes = _new_figure(f"{name}: interaction force on the hand", 2)
    it = history.series("iteration").astype(float)
    top, bottom = axes[0, 0], axes[1, 0]
    _line(top, it, history.series("interaction_force_n"), color="C0", linewidth=1.2,
          label="mean over the movement")
    _line(top, it, history.series("final_interaction_force_n"), color="C1", linewidth=1.0,
          linestyle="--", label="at the end of the movement")
    _iteration_axes(top, history, "force magnitude [N]", label_phases=True)
    top.legend(loc="upper right", fontsize=8)
    phase_of = {s.iteration: s.phase for s in history.iterations}
    colors = _phase_colors(_phase_blocks(history))
    drawn = 0
    for k in _profile_iterations(history):
        if not 1 <= k <= len(history.force_profiles_n):
            continue
        profile = np.asarray(history.force_profiles_n[k - 1], dtype=float)
        force = profile.reshape(len(profile), -1).sum(axis=1)  # summed over the hands
        t = SAMPLE_PERIOD_S * np.arange(force.size)
        style = "-" if drawn % 2 == 0 else "--"
        bottom.plot(t, force, color=colors[phase_of[k]], linestyle=style, linewidth=1.2,
                    label=f"iteration {k} ({phase_of[k]})")
        drawn += 1
    if drawn:
        bottom.legend(loc="upper right", fontsize=8)
    else:
        bottom.text(0.5, 0.5, "no force profiles recorded", transform=bottom.transAxes,
                    ha="center", va="center")
    if history.duration_s > 0.0:
        bottom.set_xlim(0.0, history.duration_s)
    bottom.set_xlabel("time in the movement [s]")
    bottom.set_ylabel("force magnitude [N]")
    bottom.grid(True, alpha=0.3)
    return fig


_FIGURES = (
    ("stiffness", _stiffness_figure),
    ("errors", _errors_figure),
    ("torque", _torque_figure),
    ("force", _force_figure),
)


def _write_bytes(out_dir: Path, files: dict[str, bytes]) -> None:
    """Write binary files into ``out_dir``, each through a temporary name and a rename.

    Raises:
        OutputError: The folder or a file cannot be written (no temporary file is left).
    """
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out_dir}: cannot create output folder ({exc.strerror})") from None
    for rel, data in files.items():
        tmp: str | None = None
        try:
            fd, tmp = tempfile.mkstemp(prefix=".dhm-tmp-", suffix=".png", dir=out_dir)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, out_dir / rel)
        except OSError as exc:
            if tmp is not None:
                Path(tmp).unlink(missing_ok=True)
            raise OutputError(f"{out_dir / rel}: cannot write output ({exc.strerror})") from None


def learning_figures(history: LearningHistory, out_dir: Path, name: str) -> tuple[Path, ...]:
    """Draw the figures of a learning run as PNG files.

    Writes, in ``out_dir``:

    * ``<name>_stiffness.png`` (seed Fig. 5, 9a): mean diagonal of the learned stiffness per
      rho joint [N m/rad] and its Frobenius norm, vs iteration.
    * ``<name>_errors.png`` (Fig. 6, 9b): mean hand position [mm], orientation [mrad], linear
      velocity [mm/s] and angular velocity [mrad/s] errors, vs iteration.
    * ``<name>_torque.png`` (Fig. 7): learned feedforward torque norm [N m], with the damping
      norm [N m s/rad] and, on a second axis, the stiffness norm [N m/rad], vs iteration.
    * ``<name>_force.png`` (Fig. 8b): mean and final interaction force [N] vs iteration, and
      the force profile over the movement time [s] of the first and last trial of each phase.

    When the run has several phases they are shaded on every iteration axis and named above the
    top one. Each figure is FIGURE_SIZE_IN at FIGURE_DPI (1000 x 700 pixels).

    Args:
        history: The learning run, at least one trial.
        out_dir: Destination folder, created if missing.
        name: Experiment name, used in the file names and the titles.

    Returns:
        The written paths, in the order above.

    Raises:
        InputError: No trials, a bad name, or see :func:`learning_rows`.
        OutputError: A file cannot be written.
    """
    if not history.iterations:
        raise InputError("learning history has no iterations to plot")
    if not name or name in (".", "..") or "/" in name or os.sep in name:
        raise InputError(f"figure name {name!r}: must be a non-empty file name part")
    learning_rows(history)  # validates the stiffness diagonals
    out_dir = Path(out_dir)
    files: dict[str, bytes] = {}
    with matplotlib.style.context("default"):
        for suffix, draw in _FIGURES:
            files[f"{name}_{suffix}.png"] = _png_bytes(draw(history, name))
    _write_bytes(out_dir, files)
    return tuple(out_dir / rel for rel in files)
