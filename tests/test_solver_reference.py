"""The fast contact solvers against plain, readable references: one contact at a time.

The wheel and paw solvers of :mod:`odolab.physics` are vectorised (complex numbers,
batched rows, sums per body with ``reduceat``).  Here each is re-written the way a
textbook writes projected Jacobi with mass splitting — a loop over contacts, 2D
vectors as pairs, cross products spelled out — and both are run from the same
random state.  They must agree to 1e-9.
"""
import math

import numpy as np
import pymunk
import pytest

from odolab.physics.wheels import SLIP_SPEED
from odolab.physics.world import World
from odolab.robots.carlike import CarLikeRobot
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.robots.quadruped import Quadruped


def _rot(angle, v):
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _clip_circle(p, limit):
    size = math.hypot(*p)
    return p if size <= limit else (p[0] * limit / size, p[1] * limit / size)


def _wheel_reference(w, states, inv_mass, inv_moment, dt):
    """One step of the wheel solver, contact by contact (Jacobi: every row sees the same velocities)."""
    n = len(w["body"])
    u = {b: list(states[b, 3:6]) for b in range(len(states))}
    share = {b: int(np.sum(w["body"] == b)) for b in set(w["body"])}
    rows = []
    for i in range(n):
        b, a = w["body"][i], w["axis_body"][i]
        r = _rot(states[b, 0], w["anchor"][i])                  # contact offset, world frame
        nrm = _rot(states[a, 0], w["axis"][i])                  # rolling direction
        side = (-nrm[1], nrm[0])
        arm_l, arm_t = _cross(r, nrm), _cross(r, side)          # ω's lever on each row
        m_split, i_split = inv_mass[b] * share[b], inv_moment[b] * share[b]
        k_l, k_t = m_split + i_split * arm_l**2, m_split + i_split * arm_t**2
        v = states[b, 3:6]                                      # the slip-angle law's soft row:
        rolling = abs(v[0] * nrm[0] + v[1] * nrm[1] + v[2] * arm_l)
        gamma = max(rolling, SLIP_SPEED) * w["compliance"][i] / dt   # γ = |v_l| / (C_α dt)
        k_t += gamma
        k_free = k_l + w["radius"][i] ** 2 * w["inv_spin"][i]
        limit, motor_limit = w["mu"] * w["load"][i] * dt, w["tau_max"][i] * dt
        omega_ref = w["omega_ref"][i] + w["position_gain"][i] * (w["phi_ref"][i] - w["phi"][i])
        omega = w["omega"][i] + w["torque"][i] * dt * w["inv_spin"][i]
        p_m = min(max(w["warm_motor"][i], -motor_limit), motor_limit)
        p = _clip_circle(tuple(w["warm_contact"][i]), limit)
        rows.append(dict(b=b, r=r, nrm=nrm, side=side, arm=(arm_l, arm_t), k=(k_l, k_t), k_free=k_free,
                         limit=limit, motor_limit=motor_limit, omega_ref=omega_ref, omega=omega, p_m=p_m, p=p,
                         gamma=gamma))

    def push(row, dp):                                          # Δu = M⁻¹ Jᵀ Δp on the row's body
        b = row["b"]
        fx = dp[0] * row["nrm"][0] + dp[1] * row["side"][0]
        fy = dp[0] * row["nrm"][1] + dp[1] * row["side"][1]
        u[b][0] += fx * inv_mass[b]
        u[b][1] += fy * inv_mass[b]
        u[b][2] += (dp[0] * row["arm"][0] + dp[1] * row["arm"][1]) * inv_moment[b]

    for row in rows:                                            # warm start
        i = rows.index(row)
        row["omega"] += (row["p_m"] - row["p"][0] * w["radius"][i]) * w["inv_spin"][i]
        push(row, row["p"])
    speeds = []
    for row in rows:                                            # all rows from the same velocities
        v = u[row["b"]]
        speeds.append(tuple(v[0] * d[0] + v[1] * d[1] + v[2] * arm
                            for d, arm in ((row["nrm"], row["arm"][0]), (row["side"], row["arm"][1]))))
    out = []
    for i, (row, speed) in enumerate(zip(rows, speeds, strict=True)):
        rad, inv_spin = w["radius"][i], w["inv_spin"][i]
        held = _clip_circle((row["p"][0] - (speed[0] - rad * row["omega_ref"]) / row["k"][0],
                             row["p"][1] - (speed[1] + row["gamma"] * row["p"][1]) / row["k"][1]), row["limit"])
        pm = row["p_m"] + (row["omega_ref"] - row["omega"]) / inv_spin + rad * (held[0] - row["p"][0])
        pm_c = min(max(pm, -row["motor_limit"]), row["motor_limit"])
        if pm_c != pm:                                          # the motor saturates: the wheel turns freely
            rim = rad * (row["omega"] + (pm_c - row["p_m"]) * inv_spin)
            new = _clip_circle((row["p"][0] - (speed[0] - rim) / row["k_free"],
                                row["p"][1] - (speed[1] + row["gamma"] * row["p"][1]) / row["k"][1]), row["limit"])
        else:
            new = held
        dp = (new[0] - row["p"][0], new[1] - row["p"][1])
        omega = row["omega"] + (pm_c - row["p_m"]) * inv_spin - dp[0] * rad * inv_spin
        out.append((dp, new, pm_c, omega))
    for row, (dp, *_) in zip(rows, out, strict=True):
        push(row, dp)
    for i, row in enumerate(rows):                              # a steered wheel moves onto its kingpin
        b, a = row["b"], w["axis_body"][i]
        if a != b:
            v = u[b]
            gap = (states[b, 1] + row["r"][0] - states[a, 1], states[b, 2] + row["r"][1] - states[a, 2])
            u[a][0] = v[0] - v[2] * row["r"][1] + gap[0] / dt    # v_k + (x_k − x_w)/dt
            u[a][1] = v[1] + v[2] * row["r"][0] + gap[1] / dt
    return (np.array([u[b] for b in range(len(states))]), np.array([o[3] for o in out]),
            np.array([o[1] for o in out]), np.array([o[2] for o in out]))


def _random_wheel_world(seed):
    rng = np.random.default_rng(seed)
    world = World(dt=0.005, mu=rng.uniform(0.2, 1.0), seed=seed)
    DiffDriveRobot(world, heading=rng.uniform(-3, 3), caster_angle=rng.uniform(-3, 3))
    DiffDriveRobot(world, position=(3.0, 0.0), heading=rng.uniform(-3, 3))
    car = CarLikeRobot(world, position=(0.0, 6.0), heading=rng.uniform(-3, 3))
    car.steer(rng.uniform(-1, 1))
    for body in world.space.bodies:
        body.velocity = tuple(rng.normal(0.0, 0.5, 2))
        body.angular_velocity = rng.normal(0.0, 1.0)
    world.space.step(1e-4)                                      # let the servo joints settle the bodies
    s = world.wheels
    s.body_states()                                             # builds the solver's arrays
    n = len(s.omega)
    s.omega[:] = rng.normal(0.0, 10.0, n)
    s.omega_ref[:] = rng.normal(0.0, 10.0, n)
    s.phi_ref[:] = s.phi + rng.uniform(-0.02, 0.02, n)
    s.torque[:] = rng.normal(0.0, 0.2, n)
    s._warm_contact[:] = rng.normal(0.0, 0.05, (n, 2))
    s._warm_motor[:] = rng.normal(0.0, 0.02, n)
    return world


@pytest.mark.parametrize("seed", range(6))
def test_wheel_solver_agrees_with_the_per_contact_reference(seed):
    world = _random_wheel_world(seed)
    s = world.wheels
    states = s.body_states()
    w = dict(body=s._body, axis_body=s._axis_body, anchor=s._anchor, axis=s._axis, radius=s._radius,
             inv_spin=s._inv_spin, load=s._load, tau_max=s._tau_max, position_gain=s._position_gain,
             compliance=s._compliance,
             omega=s.omega.copy(), omega_ref=s.omega_ref.copy(), phi=s.phi.copy(), phi_ref=s.phi_ref.copy(),
             torque=s.torque.copy(), warm_contact=s._warm_contact.copy(), warm_motor=s._warm_motor.copy(),
             mu=world.mu)
    u_ref, omega_ref, p_ref, pm_ref = _wheel_reference(w, states, s._inv_mass, s._inv_moment, world.dt)
    s.apply(world.dt)
    u = world.bodies.read()[:, 3:6]
    scale = max(1.0, np.abs(u_ref).max())
    assert np.abs(u - u_ref).max() < 1e-9 * scale
    assert np.abs(s.omega - omega_ref).max() < 1e-9 * max(1.0, np.abs(omega_ref).max())
    assert np.abs(s._warm_contact - p_ref).max() < 1e-9
    assert np.abs(s._warm_motor - pm_ref).max() < 1e-9


def test_the_reference_sees_a_wrong_solver():
    """The comparison has teeth: a sign flipped in the reference's lever arm is caught."""
    world = _random_wheel_world(1)
    s = world.wheels
    states = s.body_states()
    w = dict(body=s._body, axis_body=s._axis_body, anchor=-s._anchor, axis=s._axis, radius=s._radius,
             inv_spin=s._inv_spin, load=s._load, tau_max=s._tau_max, position_gain=s._position_gain,
             compliance=s._compliance,
             omega=s.omega.copy(), omega_ref=s.omega_ref.copy(), phi=s.phi.copy(), phi_ref=s.phi_ref.copy(),
             torque=s.torque.copy(), warm_contact=s._warm_contact.copy(), warm_motor=s._warm_motor.copy(),
             mu=world.mu)
    u_ref, *_ = _wheel_reference(w, states, s._inv_mass, s._inv_moment, world.dt)
    s.apply(world.dt)
    assert np.abs(world.bodies.read()[:, 3:6] - u_ref).max() > 1e-6


def _paw_reference(solver, body, r, u_world, dt, iterations):
    """The paws' projected Jacobi, robot by robot and paw by paw, with explicit 2 × 2 solves."""
    vel_out, om_out, impulse_out = [], [], []
    for k in range(len(body)):
        contact = solver.contact[k]
        n = contact.sum()
        inv_m, inv_i = solver._inv_mass[k], solver._inv_moment[k]
        vel, om = list(body[k, 3:5]), body[k, 5]
        limits, ks, impulse = [], [], []
        share = solver.share[k] * contact
        for leg in range(4):
            load = solver._weight[k] * share[leg] / share.sum()
            friction = solver.world.mu * load
            limits.append(min(friction, solver._force[k, 0]) * dt * contact[leg])
            rx, ry = r[k, leg]
            ks.append(np.array([[inv_m * n + inv_i * n * ry**2, -inv_i * n * rx * ry],
                                [-inv_i * n * rx * ry, inv_m * n + inv_i * n * rx**2]]))
            impulse.append(_clip_circle(tuple(solver._warm[k, leg] * contact[leg]), limits[-1]))

        def apply(dps, vel=vel, k=k, inv_m=inv_m, inv_i=inv_i):      # this robot's, bound now
            nonlocal om
            for leg, dp in enumerate(dps):
                vel[0] += dp[0] * inv_m
                vel[1] += dp[1] * inv_m
                om += _cross(r[k, leg], dp) * inv_i

        apply(impulse)
        for _ in range(iterations):
            dps = []
            for leg in range(4):
                rx, ry = r[k, leg]
                g = np.array([vel[0] - om * ry + u_world[k, leg, 0], vel[1] + om * rx + u_world[k, leg, 1]])
                new = _clip_circle(tuple(np.add(impulse[leg], -np.linalg.solve(ks[leg], g))), limits[leg])
                dps.append((new[0] - impulse[leg][0], new[1] - impulse[leg][1]))
                impulse[leg] = new
            apply(dps)
        vel_out.append(vel)
        om_out.append(om)
        impulse_out.append(impulse)
    return np.array(vel_out), np.array(om_out), np.array(impulse_out)


@pytest.mark.parametrize("seed", range(4))
def test_paw_solver_agrees_with_the_per_paw_reference(seed):
    from odolab.physics import paws
    rng = np.random.default_rng(seed)
    world = World(dt=0.004, mu=rng.uniform(0.2, 1.0), seed=seed)
    robots = [Quadruped(world, position=(3.0 * i, 0.0)) for i in range(3)]
    solver = robots[0].joints
    solver._build()
    solver.contact = rng.random((3, 4)) < 0.7
    solver.contact[:, 0] = True                                 # every robot stands on a paw
    solver.share = np.where(solver.contact, rng.uniform(0.05, 1.0, (3, 4)), 0.0)   # paws coming down carry less
    solver._warm = rng.normal(0.0, 0.02, (3, 4, 2))
    body = np.column_stack([rng.uniform(-3, 3, 3), rng.normal(0, 1, (3, 2)), rng.normal(0, 0.3, (3, 2)),
                            rng.normal(0, 1, 3)])
    r = rng.uniform(-0.1, 0.1, (3, 4, 2))
    u_world = rng.normal(0.0, 0.3, (3, 4, 2))
    reference = _paw_reference(solver, body, r, u_world, world.dt, paws._ITERATIONS)
    vel, om, _ = solver._solve(body, r, u_world, world.dt)
    assert np.abs(vel - reference[0]).max() < 1e-9
    assert np.abs(om - reference[1]).max() < 1e-9
    assert np.abs(solver._warm - reference[2]).max() < 1e-9


def test_a_pymunk_body_is_what_the_reference_assumes():
    """The references read inverse mass and moment as pymunk defines them."""
    body = pymunk.Body(2.0, 0.5)
    assert (1 / body.mass, 1 / body.moment) == (0.5, 2.0)
