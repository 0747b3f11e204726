"""A seeded model of an imperfect human demonstrator, and the same imperfections applied to
recorded demonstrations (the robustness experiment).

The scripted expert (:mod:`gco.expert`) plans the motion an installer intends; this module says
how a real person and a real tracker spoil it. Figures per preset (each demonstration draws its
own value uniformly in the range):

============================  ==========  ==============  ==============
imperfection                  ``ideal``   ``typical``     ``poor``
============================  ==========  ==============  ==============
hand tremor, 1-6 Hz band      (expert's   0.5-1.0 mm,     1.0-2.0 mm,
(rms, position / angle)       own, fades  0.2-0.5 deg     0.5-1.0 deg
                              at seating)
tracker noise, i.i.d.         0           0-1 mm,         1-3 mm,
(std per axis)                            0-0.3 deg       0.3-1.0 deg
pauses (count, seconds each)  expert's    1-3, 0.3-1.5 s  2-4, 0.5-2.0 s
hesitations (stop mid-move)   0           p = 0.15 / seg  p = 0.3 / seg
overshoot over the cell       0           2-6 mm          5-12 mm
speed (whole demo, per seg.)  0.8-1.25    0.8-1.25, 15 %  0.6-1.5, 30 %
============================  ==========  ==============  ==============

Tremor is physical (the tool really moves, so the expert verifies the trembling path), tracker
noise is not (it is added to the recording only, after verification). The tremor lasts through
the seating, where the webs guide the tile: while the tile is between the webs its horizontal
offset and yaw are limited to what the clearance allows, and it cannot sink into the flanges.
Where the worker lets go is where the (trembling) tool is then: physics decides the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._pose import quat_axis_angle, quat_mul

TREMOR_BAND = (1.0, 6.0)  # Hz: the hand's low-frequency tremor and drift, well below the 50 Hz rate


@dataclass(frozen=True)
class HumanModel:
    """Ranges of one preset (see the module table). Lengths in m, angles in rad."""

    name: str
    tremor: tuple[float, float] = (0.0, 0.0)
    tremor_angle: tuple[float, float] = (0.0, 0.0)
    tracker: tuple[float, float] = (0.0, 0.0)
    tracker_angle: tuple[float, float] = (0.0, 0.0)
    pauses: tuple[int, int] = (0, 0)
    pause_seconds: tuple[float, float] = (0.0, 0.0)
    hesitation: float = 0.0
    overshoot: tuple[float, float] = (0.0, 0.0)
    speed: tuple[float, float] = (0.8, 1.25)
    segment_speed: float = 0.0

    @property
    def ideal(self) -> bool:
        return self.name == "ideal"


HUMAN_MODELS = {
    "ideal": HumanModel("ideal"),
    "typical": HumanModel("typical", tremor=(0.5e-3, 1.0e-3),
                          tremor_angle=(math.radians(0.2), math.radians(0.5)),
                          tracker=(0.0, 1.0e-3), tracker_angle=(0.0, math.radians(0.3)),
                          pauses=(1, 3), pause_seconds=(0.3, 1.5), hesitation=0.15,
                          overshoot=(2e-3, 6e-3), speed=(0.8, 1.25), segment_speed=0.15),
    "poor": HumanModel("poor", tremor=(1.0e-3, 2.0e-3),
                       tremor_angle=(math.radians(0.5), math.radians(1.0)),
                       tracker=(1.0e-3, 3.0e-3), tracker_angle=(math.radians(0.3), math.radians(1.0)),
                       pauses=(2, 4), pause_seconds=(0.5, 2.0), hesitation=0.3,
                       overshoot=(5e-3, 12e-3), speed=(0.6, 1.5), segment_speed=0.30),
}


def human_model(name: str) -> HumanModel:
    """The preset called `name` (ideal, typical, poor); ValueError otherwise."""
    try:
        return HUMAN_MODELS[name]
    except KeyError:
        raise ValueError(f"unknown human model '{name}' (one of {', '.join(HUMAN_MODELS)})") from None


@dataclass
class HumanDraw:
    """One demonstration's values drawn from a HumanModel."""

    tremor: float
    tremor_angle: float
    tracker: float
    tracker_angle: float
    pauses: int
    overshoot: float


def draw(model: HumanModel, rng: np.random.Generator) -> HumanDraw:
    u = rng.uniform
    return HumanDraw(tremor=u(*model.tremor), tremor_angle=u(*model.tremor_angle),
                     tracker=u(*model.tracker), tracker_angle=u(*model.tracker_angle),
                     pauses=int(rng.integers(model.pauses[0], model.pauses[1] + 1)),
                     overshoot=u(*model.overshoot))


# ------------------------------------------------------------------------------- signals
def band_limited(rng: np.random.Generator, n: int, rate: float, rms: float,
                 band: tuple[float, float] = TREMOR_BAND) -> np.ndarray:
    """(n, 3) Gaussian noise band-passed to `band` Hz (FFT mask), scaled so that the rms of
    the 3-vector per sample is `rms`."""
    if n == 0 or rms <= 0:
        return np.zeros((n, 3))
    white = rng.normal(size=(n, 3))
    spectrum = np.fft.rfft(white, axis=0)
    f = np.fft.rfftfreq(n, 1.0 / rate)
    spectrum[(f < band[0]) | (f > band[1])] = 0.0
    x = np.fft.irfft(spectrum, n=n, axis=0)
    scale = np.sqrt(np.mean(np.sum(x**2, axis=1)))
    return x * (rms / scale) if scale > 0 else np.zeros((n, 3))


def rotate_by(P: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """Orientations of poses P (N, 7) turned by the world-frame rotation vectors (N, 3)."""
    out = P.copy()
    for i, r in enumerate(rotvec):
        a = float(np.linalg.norm(r))
        if a > 0:
            out[i, 3:] = quat_mul(quat_axis_angle(r, a), P[i, 3:])
    return out


def tracker_noise(P: np.ndarray, sigma: float, sigma_angle: float,
                  rng: np.random.Generator) -> np.ndarray:
    """I.i.d. recording noise: sigma (m) per axis on positions, sigma_angle (rad) per axis of a
    rotation vector on orientations."""
    out = P.copy()
    if sigma > 0:
        out[:, :3] += rng.normal(0.0, sigma, (len(P), 3))
    if sigma_angle > 0:
        out = rotate_by(out, rng.normal(0.0, sigma_angle, (len(P), 3)))
    return _unit(out)


def insert_pauses(T: np.ndarray, P: np.ndarray, count: int, seconds: tuple[float, float],
                  rng: np.random.Generator, rate: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """`count` holds of `seconds` (range) at random samples (not in the last tenth, where the
    tile is seated), the recording going on at the demo's rate."""
    T, P = np.asarray(T, float), np.asarray(P, float)
    if count <= 0 or len(T) < 10:
        return T, P
    dt = float(np.median(np.diff(T))) if rate is None else 1.0 / rate
    where = np.sort(rng.integers(1, int(0.9 * len(T)), count))
    holds = [max(1, int(rng.uniform(*seconds) / dt)) for _ in where]
    Ts, Ps, last = [], [], 0
    shift = 0.0
    for w, h in zip(where, holds):
        Ts.append(T[last:w] + shift)
        Ps.append(P[last:w])
        Ts.append(T[w - 1] + shift + dt * np.arange(1, h + 1))
        Ps.append(np.repeat(P[w - 1:w], h, axis=0))
        shift += h * dt
        last = w
    Ts.append(T[last:] + shift)
    Ps.append(P[last:])
    return np.concatenate(Ts), np.concatenate(Ps)


def _unit(P: np.ndarray) -> np.ndarray:
    P = P.copy()
    P[:, 3:] /= np.linalg.norm(P[:, 3:], axis=1, keepdims=True)
    for i in range(1, len(P)):
        if np.dot(P[i, 3:], P[i - 1, 3:]) < 0:
            P[i, 3:] *= -1
    return P


# ------------------------------------------------------------------------- the expert's hand
def human_frames(frames: list, model: HumanModel, hd: HumanDraw,
                 rng: np.random.Generator) -> list:
    """The expert's keyframes as this person moves: per-segment speed, hesitations (a segment
    split where the hand stops), and an overshoot past the cell centre, then back, while the
    levelled tile moves over the cell above the webs (keyframe -4, see Expert.keyframes)."""
    out = [frames[0]]
    last = len(frames) - 1
    for i in range(1, len(frames)):
        (a, _), (b, dur) = frames[i - 1], frames[i]
        dur = dur * float(np.exp(rng.normal(0.0, model.segment_speed))) if model.segment_speed else dur
        if i == last - 3 and hd.overshoot > 0:  # moving over the cell, above the webs
            step = b[:3] - a[:3]
            step[2] = 0.0
            norm = float(np.linalg.norm(step))
            if norm > 1e-6:
                over = b.copy()
                over[:3] = b[:3] + hd.overshoot * step / norm
                out.append((over, dur))
                out.append((b, 0.6))
                continue
        if i < last - 3 and rng.random() < model.hesitation:  # not while seating
            f = rng.uniform(0.3, 0.7)
            from ._pose import pose, slerp

            mid = pose(a[:3] + f * (b[:3] - a[:3]), slerp(a[3:], b[3:], f))
            out.append((mid, f * dur * 1.2))
            out.append((b, (1 - f) * dur * 1.2))
            continue
        out.append((b, dur))
    return out


def pause_schedule(model: HumanModel, hd: HumanDraw, keyframes: int,
                   rng: np.random.Generator) -> np.ndarray:
    """Idle seconds after each keyframe: hd.pauses of them (at random keyframes) held."""
    p = np.zeros(max(keyframes, 1))
    if hd.pauses > 0 and keyframes > 3:
        at = rng.choice(keyframes - 3, size=min(hd.pauses, keyframes - 3), replace=False)
        p[at] = rng.uniform(*model.pause_seconds, size=len(at))
    return p


def tremble(T: np.ndarray, P: np.ndarray, hd: HumanDraw, rng: np.random.Generator, ws,
            target_tool: np.ndarray, rate: float) -> np.ndarray:
    """Band-limited tremor on the whole path, limited by the webs while the tile is between them
    (horizontal offset and yaw within the clearance) and by the flanges (never below the seat)."""
    n = len(P)
    dp = band_limited(rng, n, rate, hd.tremor)
    dr = band_limited(rng, n, rate, hd.tremor_angle)
    size = np.asarray(ws.tile_size, float)
    half = float(np.linalg.norm(size[:2])) / 2.0
    clearance = (ws.module - ws.web_thickness - size[:2]) / 2.0 - 0.5e-3  # per axis, a margin kept
    depth = ws.web_top - ws.seated_height
    rel = P[:, :3] - target_tool[:3]
    zone = ((rel[:, 2] > -1e-3) & (rel[:, 2] < depth + 1e-3)
            & (np.linalg.norm(rel[:, :2], axis=1) < 0.02))
    if zone.any():
        dp[zone, :2] = np.clip(dp[zone, :2], -clearance / 2, clearance / 2)
        yaw_max = float(np.min(clearance)) / 2 / half
        dr[zone, 2] = np.clip(dr[zone, 2], -yaw_max, yaw_max)
        tilt = np.linalg.norm(dr[:, :2], axis=1)
        lift = half * tilt + 0.2e-3 - rel[:, 2]  # the lowest corner stays above the flange top
        dp[zone, 2] = np.maximum(dp[zone, 2], lift[zone])
    out = P.copy()
    out[:, :3] += dp
    return _unit(rotate_by(out, dr))
