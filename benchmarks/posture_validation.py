"""Issue 14's figures for every shipped workstation scenario, and pictures of the body at each clip.

For each shipped scenario and the instrument panel raised 0.3 m (one learning trial, as in
docs/validation/postures.md), printed as Markdown tables:

- the thorax inclination range (sagittal, forward positive) over the cycle and outside the
  returns to rest (and 0.5 s after them);
- per working arm: the share of the cycle each joint spends within 1 deg of a range limit,
  over the whole cycle and while the hand holds a part; the share of the grasp-to-release time
  with the wrist beyond OCRA's deviation criteria (radial > 15, ulnar > 20 deg) and with the
  forearm rotated beyond 60 deg;
- per reach: the largest distance of the palm from the straight start-end segment, the path
  length over that chord, the tangential speed's peaks (local maxima above 20 % of the
  largest), peak over mean speed and the time of the peak (minimum jerk: 1.875 at 0.5, Flash
  and Hogan 1985), and the elbow's and shoulder's flexion ranges;
- the OCRA index, its posture multiplier and what governs it; the mean and largest hand
  tracking error;
- the share of the cycle beyond each of OCRA's posture criteria (``ocra_posture.csv``);
- the working arm's angles at each action's end.

With ``--pictures DIR``: the body at the end of each clip's push and the first reach at its
largest shoulder extension, seen from the front and the working hand's side (links coloured by
their region's traffic light, as in the PDF), as ``postures_<scenario>_<what>.png``.

    .venv/bin/python benchmarks/posture_validation.py [--pictures docs/img]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

from dhm.assess import assess_scenario
from dhm.assessment_data import Assessment
from dhm.body.engines import load_pinocchio
from dhm.control.comfort import ARM_DOFS
from dhm.report.pdf_pictures import clip_samples, scene
from dhm.report.render import png_bytes, render, side_by_side

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("instrument_panel_clip", "overhead_panel_clip", "low_bin_clip", "two_hand_clip")
RAISED = "instrument_panel_clip+0.3"
ARM = ARM_DOFS  # the working arm's seven dofs, as the comfort search reads them
ON_LIMIT_DEG = 1.0
AFTER_RETURN_S = 0.5


def _mask(a: Assessment, kinds: tuple[str, ...], after_s: float = 0.0,
          hand: str | None = None) -> np.ndarray:
    t = a.time_s
    out = np.zeros(t.shape, dtype=bool)
    for x in a.actions:
        if x.action in kinds and (hand is None or x.hand == hand):
            out |= (t >= x.start_s) & (t <= x.start_s + x.duration_s + after_s)
    return out


def _held(a: Assessment, side: str) -> np.ndarray:
    """From each grasp's start to its release's end."""
    out, grasp = np.zeros(a.time_s.shape, dtype=bool), None
    for x in a.actions:
        if x.hand == side and x.action == "grasp":
            grasp = x.start_s
        elif x.hand == side and x.action == "release" and grasp is not None:
            out |= (a.time_s >= grasp) & (a.time_s <= x.start_s + x.duration_s)
            grasp = None
    return out


def _trunk_deg(a: Assessment, model: pin.Model) -> np.ndarray:
    data, frame = model.createData(), model.getFrameId("thorax")
    out = np.empty(len(a.time_s))
    for k, q in enumerate(np.hstack([a.base_q, a.q_rad])):
        pin.framesForwardKinematics(model, data, q)
        up = data.oMf[frame].rotation[:, 2]
        out[k] = np.degrees(np.arctan2(up[0], up[2]))
    return out


def _arm_rows(a: Assessment, model: pin.Model, side: str) -> dict[str, object]:
    dt = float(a.time_s[1] - a.time_s[0])
    held = _held(a, side)
    col = {n: i for i, n in enumerate(a.joint_names)}
    on_limit: dict[str, tuple[float, float]] = {}
    for dof in ARM:
        name = f"{side[0]}_{dof}"
        i = model.joints[model.getJointId(name)].idx_q
        lo, hi = np.degrees(model.lowerPositionLimit[i]), np.degrees(model.upperPositionLimit[i])
        x = np.degrees(a.q_rad[:, col[name]])
        on = (x <= lo + ON_LIMIT_DEG) | (x >= hi - ON_LIMIT_DEG)
        if on.any():
            on_limit[dof] = (100.0 * on.sum() * dt / a.cycle_time_s,
                             100.0 * (on & held).sum() * dt / a.cycle_time_s)
    dev = np.degrees(a.q_rad[held, col[f"{side[0]}_wrist_deviation"]])
    pro = np.degrees(a.q_rad[held, col[f"{side[0]}_forearm_pronation"]])
    return {"on_limit": on_limit,
            "deviation": 100.0 * float(np.mean((dev > 15.0) | (dev < -20.0))),
            "rotation": 100.0 * float(np.mean(np.abs(pro) > 60.0))}


def _reach_rows(a: Assessment, name: str) -> list[str]:
    """Per reach: chord, largest distance from it, path / chord, speed profile, arm ranges."""
    out = []
    col = {n: i for i, n in enumerate(a.joint_names)}
    dt = float(a.time_s[1] - a.time_s[0])
    for x in a.actions:
        if x.action != "reach":
            continue
        m = (a.time_s >= x.start_s) & (a.time_s <= x.start_s + x.duration_s)
        palm = (a.hand_m if x.hand == a.working_hand else a.other_hand_m)[m]
        d = palm[-1] - palm[0]
        u = np.clip((palm - palm[0]) @ d / float(d @ d), 0.0, 1.0)
        off = np.linalg.norm(palm - (palm[0] + u[:, None] * d), axis=1)
        speed = np.linalg.norm(np.diff(palm, axis=0), axis=1) / dt
        inner = speed[1:-1]
        peaks = int(np.sum((inner > speed[:-2]) & (inner >= speed[2:])
                           & (inner > 0.2 * speed.max())))
        length = float(np.sum(np.linalg.norm(np.diff(palm, axis=0), axis=1)))
        chord = float(np.linalg.norm(d))
        ranges = []
        for dof in ("elbow_flexion", "shoulder_flexion"):
            deg = np.degrees(a.q_rad[m, col[f"{x.hand[0]}_{dof}"]])
            ranges.append(f"{deg.min():.0f}..{deg.max():.0f}")
        out.append(f"| {name} | {x.hand} | {x.insert or ''} | {chord:.3f} | {off.max():.3f} | "
                   f"{length / chord:.2f} | {peaks} | {speed.max() / speed.mean():.2f} | "
                   f"{(np.argmax(speed) + 0.5) / len(speed):.2f} | {ranges[0]} | "
                   f"{ranges[1]} |")
    return out


def _criteria(a: Assessment, name: str, side: str) -> str:
    inputs = a.ocra[side].multipliers["posture"].inputs
    cells = [f"{k} {100.0 * float(v):.1f}" for k, v in sorted(inputs.items())
             if ":" in k and float(v) > 0.0]
    return f"| {name} | {side} | {'; '.join(cells) or 'none'} |"


def _action_ends(a: Assessment, name: str) -> list[str]:
    col = {n: i for i, n in enumerate(a.joint_names)}
    out = []
    for x in a.actions:
        k = int(np.clip(np.searchsorted(a.time_s, x.start_s + x.duration_s) - 1, 0,
                        len(a.time_s) - 1))
        deg = [np.degrees(a.q_rad[k, col[f"{x.hand[0]}_{dof}"]]) for dof in ARM]
        out.append(f"| {name} | {x.hand} | {x.action} | {x.insert or ''} | "
                   + " | ".join(f"{d:.0f}" for d in deg) + " |")
    return out


def _pictures(a: Assessment, name: str, folder: Path) -> None:
    shots = {label.replace(" hand, clip ", "_") + "_clip": k for label, k in clip_samples(a)}
    first = next(x for x in a.actions if x.action == "reach")
    m = (a.time_s >= first.start_s) & (a.time_s <= first.start_s + first.duration_s)
    k = np.flatnonzero(m)
    col = a.joint_names.index(f"{first.hand[0]}_shoulder_flexion")
    shots[f"{first.hand}_first_reach"] = int(k[np.argmin(a.q_rad[k, col])])
    for label, sample in shots.items():
        s = scene(a, sample)
        pixels = side_by_side([render(a, s, view, 360, 360) for view in ("front", "side")])
        (folder / f"postures_{name}_{label}.png").write_bytes(png_bytes(pixels))
        print(f"<!-- postures_{name}_{label}.png: t = {a.time_s[sample]:.2f} s -->")


def main() -> None:
    """Assess every shipped scenario once and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pictures", type=Path, default=None, help="render into this folder")
    args = parser.parse_args()
    rows, limits, reaches, criteria, ends = [], [], [], [], []
    with tempfile.TemporaryDirectory(prefix="dhm-postures-") as tmp:
        for name in (*SHIPPED, RAISED):
            stem, _, offset = name.partition("+")
            a = assess_scenario(ROOT / "scenarios" / f"{stem}.yaml", Path(tmp) / name,
                                iterations=1, overrides={"panel_height_offset_m": float(offset)}
                                if offset else None)
            model = load_pinocchio(a.urdf)
            trunk = _trunk_deg(a, model)
            away = ~_mask(a, ("return",), AFTER_RETURN_S)
            err = np.linalg.norm(a.hand_m - a.hand_ref_m, axis=1) * 1000.0
            hands = tuple(dict.fromkeys(x.hand for x in a.actions))
            for side in hands:
                arm = _arm_rows(a, model, side)
                ocra = a.ocra[side]
                pom = ocra.multipliers["posture"]
                rows.append(f"| {name} | {side} | {trunk.min():.1f}..{trunk.max():.1f} | "
                            f"{trunk[away].min():.1f}..{trunk[away].max():.1f} | "
                            f"{arm['deviation']:.1f} | {arm['rotation']:.1f} | "
                            f"{ocra.index:.3f} ({ocra.band}) | {pom.value:.3f} "
                            f"({pom.governing}) | {err.mean():.2f} / {err.max():.1f} |")
                cells = ", ".join(f"{dof} {x[0]:.1f} ({x[1]:.1f})"
                                  for dof, x in arm["on_limit"].items()) or "none"
                limits.append(f"| {name} | {side} | {cells} |")
                criteria.append(_criteria(a, name, side))
            if not offset:
                ends += _action_ends(a, name)
            reaches += _reach_rows(a, name)
            if args.pictures is not None and not offset:
                args.pictures.mkdir(parents=True, exist_ok=True)
                _pictures(a, name, args.pictures)
    _print_table(["scenario", "hand", "trunk [deg]", "trunk outside returns [deg]",
                  "wrist deviation beyond OCRA, % of grasp-to-release", "forearm > 60 deg, %",
                  "OCRA index", "PoM (governing)", "hand error mean / max [mm]"], rows,
                 first=True)
    _print_table(["scenario", "hand", "on a range limit, % of the cycle (while holding a part)"],
                 limits)
    _print_table(["scenario", "hand", "insert", "chord [m]", "largest distance from the chord [m]",
                  "path / chord", "speed peaks", "peak / mean speed", "time of peak [-]",
                  "elbow flexion [deg]", "shoulder flexion [deg]"], reaches)
    _print_table(["scenario", "hand", "beyond OCRA's posture criteria, % of the cycle"], criteria)
    _print_table(["scenario", "hand", "action", "insert", *ARM], ends)


def _print_table(header: list[str], rows: list[str], first: bool = False) -> None:
    """A Markdown table: the header, its rule and the rows (after a blank line unless first)."""
    print(("" if first else "\n") + "| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    print("\n".join(rows))


if __name__ == "__main__":
    main()
