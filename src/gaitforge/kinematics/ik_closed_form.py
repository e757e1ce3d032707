"""The closed-form inverse kinematics of Nao-structure legs, vectorised over samples.

Exact, no iteration, no loop over samples. The leg's structure (joints 1–6,
origins *h*, *k*, *n*, *r*, HipYawPitch axis *a*) is the table of
:mod:`gaitforge.kinematics.leg_model`; the target is the ankle point and the
foot's rotation (:mod:`gaitforge.kinematics.ik`).

The solution
------------
With R the foot rotation and p the vector from the hip point to the foot
frame's origin (the ankle roll point), both in the root frame, and
Ry, Rx rotations about y and x::

    R = Rot(a, q1) Rx(q2) Ry(q3) Ry(q4) Ry(q5) Rx(q6)
    p = Rot(a, q1) Rx(q2) Ry(q3) [k + Ry(q4) n + Ry(q4) Ry(q5) r]

1. In the foot frame the hip-to-foot vector is h = Rᵀp and
   ``Rx(q6) h − r = Ry(−q5) [Ry(−q4) k + n]``. The right side has the y
   component k_y + n_y (rotations about y keep it), which fixes the ankle
   roll: q6 = −γ ± acos(d/ρ) with h_y + i h_z = ρ e^{iγ}, d = k_y + n_y + r_y;
   the root nearest 0 is taken (the other turns the leg plane over, |q6| > π/2).
2. Write the x–z parts as complex numbers z + i x (then Ry(φ) is a
   multiplication by e^{iφ}): U = Rx(q6) h − r, K = k, N = n. Then
   |U|² = |K|² + |N|² + 2 |K| |N| cos(q4 − δ), δ = arg(K N̄): the law of
   cosines gives the knee, q4 = δ + acos(·) (the knee forward; straight at
   q4 = δ, which is 0 when the knee sits on the hip–ankle line).
3. U = e^{−i q5} (e^{−i q4} K + N) gives the ankle pitch q5.
4. The hip rotation Q = Rot(a, q1) Rx(q2) Ry(q3) = R Rx(q6)ᵀ Ry(q4 + q5)ᵀ.
   Rx(q2) Ry(q3) maps y to a vector with no x component, so
   e_xᵀ Rot(a, −q1) Q e_y = 0: A cos q1 + B sin q1 = −C, one equation in q1
   (Rodrigues), of which the root nearest 0 is taken (for the Nao's axis,
   a_x = 0, so C = 0 and the other root is q1 + π). Then
   Rx(q2) Ry(q3) = Rot(a, −q1) Q gives q2 and q3 by atan2.

Every step is algebraic, so FK(IK(x)) = x to rounding (≈ 1e-15 m), with
any HipYawPitch. A target out of reach raises :class:`GaitParamsError`
naming the time and leg.

HipYawPitch in a straight walk
------------------------------
With the trunk upright and the foot un-yawed and un-rolled, HipYawPitch is 0
exactly while the foot is flat, but not while it is pitched (toe-off, heel
strike) on a leg that the hip's lateral sway has rolled: Rx(a) Ry(θ) Rx(b)
equals a pure pitch Ry(p ≠ 0) only if a = 0, so the five other joints cannot
give the foot its planned orientation alone. The exact solution then needs a
few hundredths of a rad of HipYawPitch (≈ 0.05 for the thesis gait), and the
two legs need different values. The real Nao drives both with one motor, and
SimSpark's Nao allows only −90°..1°. :func:`~gaitforge.kinematics.ik.legs_ik`
can therefore hold HipYawPitch (``hip_yaw_pitch="shared"``: both at the mean
of their free values; ``"zero"``; or an angle) and solve the rest in closed
form (:func:`held_leg_ik`): the ankle point and the sole's normal stay exact,
and the foot yaws slightly about its normal instead (≈ 0.02 rad shared,
0.05 rad zero, for the default gaits).
"""

from __future__ import annotations

import numpy as np

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.kinematics.fk import axis_rotation
from gaitforge.kinematics.leg_model import LegModel, leg_model
from gaitforge.kinematics.rotations import nearest_zero, transposed, wrap_angle
from gaitforge.robot.schema import Robot


def closed_leg_ik(
    robot: Robot,
    side: str,
    ankle: np.ndarray,
    foot_rot: np.ndarray,
    root_position: np.ndarray,
    root_rotation: np.ndarray | None = None,
    *,
    times: np.ndarray | None = None,
) -> np.ndarray:
    """Joint angles (n, 6) of one Nao-structure leg by the closed form (module docstring).

    Arguments as :func:`~gaitforge.kinematics.ik.leg_ik`; a chain without the
    Nao structure raises :class:`GaitforgeError` naming what it lacks.
    """
    model = leg_model(robot, side)
    if not model.closed_form:
        raise GaitforgeError(
            f"robot {robot.name!r}: the {side} leg does not fit the closed-form Nao-leg IK: {model.why_not}"
        )
    ankle = np.atleast_2d(np.asarray(ankle, dtype=float))
    n = ankle.shape[0]
    foot_rot = np.asarray(foot_rot, dtype=float).reshape(n, 3, 3)
    root_position = np.broadcast_to(np.asarray(root_position, dtype=float), (n, 3))
    # Target in the root frame: R (foot rotation), p (hip point → foot frame origin).
    if root_rotation is None:
        rot = foot_rot
        foot_origin = ankle - foot_rot @ model.ankle_point
        p = foot_origin - root_position - model.hip
    else:
        root_rotation = np.broadcast_to(np.asarray(root_rotation, dtype=float), (n, 3, 3))
        rot = transposed(root_rotation) @ foot_rot
        foot_origin = ankle - foot_rot @ model.ankle_point
        p = np.einsum("nji,nj->ni", root_rotation, foot_origin - root_position) - model.hip
    return _closed_form(robot, model, rot, p, times)


def _closed_form(robot: Robot, model: LegModel, rot: np.ndarray, p: np.ndarray, times) -> np.ndarray:
    """Steps 1–4 of the module docstring, on component arrays (n,) for speed."""
    r = [[np.ascontiguousarray(rot[:, i, j]) for j in range(3)] for i in range(3)]
    px, py, pz = p[:, 0], p[:, 1], p[:, 2]
    # h = Rᵀ p: hip → foot origin, in the foot frame.
    hx = r[0][0] * px + r[1][0] * py + r[2][0] * pz
    hy = r[0][1] * px + r[1][1] * py + r[2][1] * pz
    hz = r[0][2] * px + r[1][2] * py + r[2][2] * pz

    # 1. Ankle roll from the lateral component.
    d = model.knee[1] + model.ankle[1] + model.roll[1]
    rho = np.hypot(hy, hz)
    gamma = np.arctan2(hz, hy)
    ratio = d / np.maximum(rho, 1e-300)
    spread6 = np.arccos(np.clip(ratio, -1.0, 1.0))
    q6 = nearest_zero(wrap_angle(-gamma - spread6), wrap_angle(-gamma + spread6))
    c6, s6 = np.cos(q6), np.sin(q6)
    # U = Rx(q6) h − r (x and z parts), as complex z + i x.
    ux = hx - model.roll[0]
    uz = s6 * hy + c6 * hz - model.roll[2]

    # 2. Knee by the law of cosines.
    q4, kc, nc = _knee_angle(model, robot, uz, ux, ratio, times)

    # 3. Ankle pitch: U = e^{−i q5} V with V = e^{−i q4} K + N, so q5 = arg(V Ū).
    c4, s4 = np.cos(q4), np.sin(q4)
    vz = c4 * kc.real + s4 * kc.imag + nc.real  # e^{−i q4} K = (c4 − i s4)(K_z + i K_x)
    vx = c4 * kc.imag - s4 * kc.real + nc.imag
    q5 = np.arctan2(vx * uz - vz * ux, vz * uz + vx * ux)

    # 4. Hip: Q = R Rx(q6)ᵀ Ry(q4 + q5)ᵀ = Rot(a, q1) Rx(q2) Ry(q3). Rx(−q6) Ry(−θ),
    #    θ = q4 + q5, maps x, y, z to (cθ, s6 sθ, c6 sθ), (0, c6, −s6), (−sθ, s6 cθ, c6 cθ).
    theta = q4 + q5
    ct, st = np.cos(theta), np.sin(theta)
    side = [r[i][1] * s6 + r[i][2] * c6 for i in range(3)]
    qx = [r[i][0] * ct + side[i] * st for i in range(3)]  # Q e_x
    w = [r[i][1] * c6 - r[i][2] * s6 for i in range(3)]  # Q e_y
    qz = [side[i] * ct - r[i][0] * st for i in range(3)]  # Q e_z
    a = model.yaw_axis
    cc = a[0] * (w[0] * a[0] + w[1] * a[1] + w[2] * a[2])
    big_a = w[0] - cc
    big_b = a[2] * w[1] - a[1] * w[2]  # −(a × w)_x
    norm = np.hypot(big_a, big_b)
    beta = np.arctan2(big_b, big_a)
    spread = np.arccos(np.clip(-cc / np.maximum(norm, 1e-300), -1.0, 1.0))
    q1 = nearest_zero(wrap_angle(beta + spread), wrap_angle(beta - spread))
    # M = Rot(a, −q1) Q = Rx(q2) Ry(q3); rows of Rot(a, −q1) = I − sin q1 [a]× + (1 − cos q1) [a]×².
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    k2 = k @ k
    s1, v1 = np.sin(q1), 1.0 - np.cos(q1)

    def row(i: int, vec: list[np.ndarray]) -> np.ndarray:
        kv = sum(k[i, j] * vec[j] for j in range(3) if k[i, j] != 0.0)
        k2v = sum(k2[i, j] * vec[j] for j in range(3) if k2[i, j] != 0.0)
        return vec[i] - s1 * kv + v1 * k2v

    q2 = np.arctan2(row(2, w), row(1, w))
    q3 = np.arctan2(row(0, qz), row(0, qx))
    out = np.column_stack([q1, q2, q3, q4, q5, q6])
    out[:, 1:] *= model.signs
    return out


def _knee_angle(
    model: LegModel, robot: Robot, dz: np.ndarray, dx: np.ndarray, ratio: np.ndarray, times
) -> tuple[np.ndarray, complex, complex]:
    """Knee angle q4 for the knee-to-ankle chord (dz, dx) in the leg's sagittal plane, by the law of cosines.

    The thigh K and shank N are the complex offsets z + i·x of knee and ankle;
    |chord|² = |K|² + |N|² + 2|K||N| cos(q4 − δ) with δ = arg(K N̄). Returns
    (q4, K, N); raises via :func:`check_reach` when the chord is out of reach.
    """
    kc = complex(model.knee[2], model.knee[0])
    nc = complex(model.ankle[2], model.ankle[0])
    k_abs, n_abs = abs(kc), abs(nc)
    delta = float(np.angle(kc * np.conj(nc)))
    chord2 = dz * dz + dx * dx
    cos_knee = (chord2 - k_abs**2 - n_abs**2) / (2 * k_abs * n_abs)
    check_reach(model, robot, np.sqrt(chord2), cos_knee, np.abs(ratio), times)
    return delta + np.arccos(np.clip(cos_knee, -1.0, 1.0)), kc, nc


def check_reach(
    model: LegModel,
    robot: Robot,
    distance: np.ndarray,
    cos_knee: np.ndarray,
    lateral: np.ndarray,
    times: np.ndarray | None,
) -> None:
    """A :class:`GaitParamsError` naming the first sample whose hip–ankle chord the leg cannot reach (|cos q4| > 1,
    or the sideways part beyond the leg), with its time; nothing when every sample is in reach."""
    bad = (np.abs(cos_knee) > 1.0 + 1e-9) | (lateral > 1.0 + 1e-9) | ~np.isfinite(cos_knee)
    if not bad.any():
        return
    i = int(np.flatnonzero(bad)[0])
    shortest, longest = model.reach
    when = f" at t = {times[i]:.3f} s" if times is not None else f" at sample {i}"
    raise GaitParamsError(
        f"{robot.name}: the {model.side} leg cannot reach its foot target{when}: hip to ankle roll point "
        f"{distance[i]:.4f} m, the leg reaches {shortest:.4f}..{longest:.4f} m"
    )


def held_leg_ik(
    robot: Robot,
    side: str,
    ankle: np.ndarray,
    foot_rot: np.ndarray,
    root_position: np.ndarray,
    hip_yaw_pitch: np.ndarray | float,
    root_rotation: np.ndarray | None = None,
    *,
    times: np.ndarray | None = None,
) -> np.ndarray:
    """One leg's angles (n, 6) with HipYawPitch held at ``hip_yaw_pitch``, closed form.

    Five joints are left for five conditions: the ankle point (3) and the
    sole's normal n = R e_z (2). In the frame after the first joint
    (p′, n′: the ankle point from the hip and the normal), with r = (r_x, 0, r_z)::

        Rx(q2)ᵀ n′ = (c6 sθ, −s6, c6 cθ),   θ = q3 + q4 + q5
        [Rx(q2)ᵀ p′]_y = k_y + n_y + r_z s6

    so c2 (p′_y + r_z n′_y) + s2 (p′_z + r_z n′_z) = k_y + n_y fixes the hip
    roll q2 (root nearest 0), then s6, θ follow from the normal, and the x–z
    part is the two-link problem G = e^{i q3} (K + e^{i q4} N) with
    G = Rx(q2)ᵀ p′ − Ry(θ) (0, ·, r_z (1 − c6)), solved by the law of cosines.
    For the real Nao, whose two HipYawPitch joints are one motor, hold both
    legs at one value; for SimSpark's, whose range is −90°..1°, hold 0.
    """
    model = leg_model(robot, side)
    if not model.closed_form or abs(model.roll[1]) > 1e-12:
        why = model.why_not or f"its ankle roll joint is offset sideways ({model.roll[1]} m)"
        raise GaitforgeError(f"robot {robot.name!r}: HipYawPitch can only be held on Nao-structure legs; {why}")
    ankle = np.atleast_2d(np.asarray(ankle, dtype=float))
    n = ankle.shape[0]
    foot_rot = np.asarray(foot_rot, dtype=float).reshape(n, 3, 3)
    q1 = np.broadcast_to(np.asarray(hip_yaw_pitch, dtype=float), (n,)).copy()
    root_position = np.broadcast_to(np.asarray(root_position, dtype=float), (n, 3))
    normal = foot_rot[:, :, 2]
    rel = ankle - root_position
    if root_rotation is not None:
        root_rotation = np.broadcast_to(np.asarray(root_rotation, dtype=float), (n, 3, 3))
        rel = np.einsum("nji,nj->ni", root_rotation, rel)
        normal = np.einsum("nji,nj->ni", root_rotation, normal)
    rel = rel - model.hip
    first = axis_rotation(model.yaw_axis, q1)
    pp = np.einsum("nji,nj->ni", first, rel)  # A1ᵀ p
    nn = np.einsum("nji,nj->ni", first, normal)
    rz = model.roll[2]
    d = model.knee[1] + model.ankle[1]
    ay, az = pp[:, 1] + rz * nn[:, 1], pp[:, 2] + rz * nn[:, 2]
    rho = np.hypot(ay, az)
    gamma = np.arctan2(az, ay)
    ratio = d / np.maximum(rho, 1e-300)
    spread = np.arccos(np.clip(ratio, -1.0, 1.0))
    # c2 ay + s2 az = rho cos(q2 − γ) = d → q2 = γ ± acos(d/ρ); take the root nearest 0.
    q2 = nearest_zero(wrap_angle(gamma + spread), wrap_angle(gamma - spread))
    c2, s2 = np.cos(q2), np.sin(q2)
    mx = nn[:, 0]
    my = c2 * nn[:, 1] + s2 * nn[:, 2]
    mz = -s2 * nn[:, 1] + c2 * nn[:, 2]
    s6 = np.clip(-my, -1.0, 1.0)
    c6 = np.sqrt(1.0 - s6 * s6)
    q6 = np.arctan2(s6, c6)
    theta = np.arctan2(mx, mz)
    # In-plane target G (complex z + i x) = Rx(q2)ᵀ p′ (x, z) − Ry(θ) (0, 0, r_z (1 − c6)) − (r_x, ·, 0) terms.
    px = pp[:, 0]
    pz = -s2 * pp[:, 1] + c2 * pp[:, 2]
    wz = rz * (1.0 - c6)
    gz = pz - np.cos(theta) * wz
    gx = px - np.sin(theta) * wz
    q4, kc, nc = _knee_angle(model, robot, gz, gx, ratio, times)
    # K + e^{i q4} N, then q3 = arg G − arg(K + e^{i q4} N).
    c4, s4 = np.cos(q4), np.sin(q4)
    bz = kc.real + c4 * nc.real - s4 * nc.imag
    bx = kc.imag + s4 * nc.real + c4 * nc.imag
    q3 = np.arctan2(gx * bz - gz * bx, gz * bz + gx * bx)
    q5 = wrap_angle(theta - q3 - q4)
    out = np.column_stack([q1, q2, q3, q4, q5, q6])
    out[:, 1:] *= model.signs
    return out
