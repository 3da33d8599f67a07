"""The `demo-2d` preset written the numpy way, as a researcher would without this tool: the paper's
law (eqs. 8-9) on four point masses and three sinusoidal leaders, vectorised over followers, RK4
at dt = 1 ms. It is an independent implementation (`python/tests` checks that it reaches the
core's state) and the baseline of the per-run cost in the README:

    python python/reference/demo2d_numpy.py [T_END]

prints the wall time of one run here and of the same run through `containment.run`.
"""

import sys
import time

import numpy as np

# demo-2d (src/sim/presets.rs): leaders on a rotating triangle, a path graph F1-F2-F3-F4,
# L1->F1, L2->F3, L3->F4, unit weights.
MASS = np.array([0.8, 1.0, 1.2, 1.5])
Q0 = np.array([[3.0, 3.0], [-3.0, 2.5], [-2.5, -3.0], [3.5, -2.0]])
PHASES = 2.0 * np.pi * np.arange(3) / 3.0
K_S, CHI, ALPHA1, ALPHA2 = 5.0, 0.5, 1.0, 1.0
A_F = np.zeros((4, 4))
for i, j in [(0, 1), (1, 2), (2, 3)]:
    A_F[i, j] = A_F[j, i] = 1.0
A_L = np.zeros((4, 3))  # a_il: leader l informs follower i
A_L[0, 0] = A_L[2, 1] = A_L[3, 2] = 1.0
L_B = np.diag(A_F.sum(1) + A_L.sum(1)) - A_F  # L_F + B


def leaders(t):
    """Leader positions and velocities at t, each (3, 2)."""
    ph = np.stack([PHASES + np.pi / 2.0, PHASES], axis=1)
    return 2.0 * np.sin(0.2 * t + ph), 0.4 * np.cos(0.2 * t + ph)


def disturbance(t):
    """d(t), the same for every follower (the preset's sinusoids)."""
    return np.array([0.3 * np.sin(t), 0.2 * np.sin(0.7 * t + 0.5)])


def rhs(t, q, qd, nu):
    ql, qld = leaders(t)
    e1 = L_B @ q - A_L @ ql  # sum_j a_ij (q_i - q_j) + sum_l a_il (q_i - q_l)
    e1d = L_B @ qd - A_L @ qld
    e2 = e1d + ALPHA1 * e1
    s = (K_S + 1.0) * e2
    p = ALPHA2 * s + CHI * np.sign(e2)
    tau = -(L_B @ s) + nu  # eq. (8)
    nud = -(L_B @ p)  # eq. (9)
    qdd = (tau - disturbance(t)) / MASS[:, None]
    return qd, qdd, nud


def simulate(t_end=30.0, dt=1e-3):
    """Final (q, qd, nu) and the containment error norm ||E1|| at t_end."""
    q, qd, nu = Q0.copy(), np.zeros((4, 2)), np.zeros((4, 2))
    steps = int(round(t_end / dt))
    for n in range(steps):
        t = n * dt
        k1 = rhs(t, q, qd, nu)
        h = 0.5 * dt
        k2 = rhs(t + h, q + h * k1[0], qd + h * k1[1], nu + h * k1[2])
        k3 = rhs(t + h, q + h * k2[0], qd + h * k2[1], nu + h * k2[2])
        k4 = rhs(t + dt, q + dt * k3[0], qd + dt * k3[1], nu + dt * k3[2])
        q = q + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        qd = qd + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        nu = nu + dt / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    ql, _ = leaders(steps * dt)
    e1 = L_B @ q - A_L @ ql
    return q, qd, nu, float(np.linalg.norm(e1))


if __name__ == "__main__":
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 30.0
    t0 = time.perf_counter()
    q, _, _, e1 = simulate(t_end)
    numpy_secs = time.perf_counter() - t0
    print(f"numpy:       {numpy_secs:8.3f} s   ||E1||(t_end) = {e1:.6e}")
    try:
        import containment
    except ImportError:
        sys.exit(0)
    s = containment.Scenario.from_preset("demo-2d")
    t0 = time.perf_counter()
    r = containment.run(s, t_end=t_end)
    core_secs = time.perf_counter() - t0
    print(f"containment: {core_secs:8.3f} s   ||E1||(t_end) = {r['e1_norm'][-1]:.6e}")
    print(f"max |q_numpy - q_core| = {np.abs(q - r['q'][-1]).max():.3e}")
    print(f"ratio: {numpy_secs / core_secs:.0f}x")
