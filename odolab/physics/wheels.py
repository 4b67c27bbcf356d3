"""Friction-limited wheel/floor contacts, solved for every wheel of a world at once.

A wheel seen from above is a contact point on a pymunk body with a rolling
direction.  Its axle is horizontal, so the wheel's *spin* is not a degree of
freedom of the 2D space: the solver keeps each wheel's spin rate ω (rad/s) and
angle φ (rad) itself, with the spin inertia I_w (kg·m²) of wheel, gearbox and
motor, and couples them to the body through the contact impulse.

Each step, before pymunk integrates, the solver finds for every wheel

* a **motor impulse** that drives ω toward the motor's reference ω_ref,
  bounded by the motor's torque limit τ_max·dt (a velocity-controlled motor);
  a stepper also tracks the integrated reference angle φ_ref with a position
  gain, and loses steps (φ_ref is dragged along) when it lags more than
  :data:`MAX_LAG`;
  a free wheel uses the same row with ω_ref = 0 and τ_max equal to its
  rolling-resistance torque;
* a **contact impulse** (longitudinal P_l along the rolling direction, lateral
  P_t across it) that removes the difference between the rim speed ω·r and the
  ground speed of the contact point, and the sideways speed of the contact,
  with the pair bounded by the friction circle √(P_l² + P_t²) ≤ μ·N·dt.
  A tyre with a cornering stiffness C_α (N/rad) gives sideways as a real tyre does:
  below the friction circle its sideways force is C_α times its slip angle,
  F_t = −C_α·v_t/|v_l| (the slip-angle law, with |v_l| no slower than
  :data:`SLIP_SPEED`), a soft row (constraint-force mixing); a wheel without one
  (C_α = ∞) holds its sideways speed at zero.  Two rigid sideways rows on one rigid
  chassis (a car's four tyres) leave internal forces undetermined, which a warm-started
  solver keeps: the front tyres would squeeze each other at rest; soft rows have one solution.

This is Coulomb friction at velocity level, solved by projected Jacobi
iterations with *mass splitting* (Tonge, Benevolenski & Voroshilov, "Mass
splitting for jitter-free parallel rigid body simulation", SIGGRAPH 2012): a
body with n wheels is shared among them, each wheel's row sees a body n times
lighter, and the rows' impulses are summed.  Warm started from the previous
step, this converges to the same impulses as Chipmunk's own Gauss–Seidel
sweeps, and all wheels of a world are solved at once, vectorised with numpy
(one sweep of every wheel costs what one Gauss–Seidel slot did).  When the
floor can hold it, the wheels roll without slipping; when the motors ask for
more than μ·N (hard acceleration, a slippery patch, a fast curve), the impulse
saturates and the wheel spins or skids: slip emerges from the contact model,
it is never prescribed.

Seen from above, 2D vectors are complex numbers here where that is shorter:
a body's rotation is e^{iθ}, a contact offset r rotates as e^{iθ}·r.

Bodies are read and written with :mod:`pymunk.batch`, one call each per step.
"""
from __future__ import annotations

import numpy as np

from odolab.physics.bodies import batch_order
from odolab.physics.contacts import friction_circle, friction_force

SLIP_SPEED = 0.1
"""Slowest rolling speed (m/s) in a tyre's slip-angle law F_t = −C_α·v_t/|v_l|: below it the tyre
acts as a sideways damper C_α/SLIP_SPEED (N·s/m), so a tyre at rest is stiff but not rigid."""
MAX_LAG = 0.02
"""Largest lag (rad at the wheel) of a position-tracking motor before it loses steps."""


class WheelSolver:
    """Every wheel/floor contact of one :class:`~odolab.physics.world.World`.

    Wheels are added with :meth:`add_wheel`; a robot sets :attr:`omega_ref`
    for its motors and reads :attr:`phi` (wheel angles, rad) through its encoders.
    """

    def __init__(self, world):
        self.world = world
        self._wheel_bodies = []
        self._axis_bodies = []
        self.torque = np.zeros(0)
        """Drive torque on each wheel from outside the solver (N·m), e.g. an open differential's."""
        self._fields = {name: [] for name in (
            "anchor", "axis", "radius", "inv_spin", "load", "tau_max", "position_gain", "compliance")}
        self.omega_ref = np.zeros(0)
        self.omega = np.zeros(0)
        self.phi = np.zeros(0)
        self.phi_ref = np.zeros(0)
        self._warm_contact = np.zeros((0, 2))    # last step's (rolling, sideways) impulses (N·s)
        self._warm_motor = np.zeros(0)
        self.last_limit = np.zeros(0)
        """The last step's friction limits μ·N·dt (N·s) of every wheel."""
        self._dirty = False

    def add_wheel(self, body, anchor, axis, radius, spin_inertia, load, tau_max, position_gain=0.0,
                  axis_body=None, cornering_stiffness=np.inf):
        """Add a wheel and return its index in the solver's arrays.

        Parameters
        ----------
        body : pymunk.Body
            The body the wheel's axle is fixed to (already in the space).
        anchor : (float, float)
            Contact point in the body's frame (m).
        axis : (float, float)
            Rolling direction in the body's frame (unit vector).
        radius : float
            True rolling radius (m).
        spin_inertia : float
            Spin inertia of wheel, gearbox and rotor about the axle (kg·m²).
        load : float
            Normal load on the floor (N).
        tau_max : float
            Torque limit of the motor (N·m); for a free wheel, its rolling
            resistance torque.
        position_gain : float
            Gain (1/s) with which the motor tracks its reference angle (a
            stepper); 0 for a pure velocity servo or a free wheel.
        axis_body : pymunk.Body, optional
            A steered wheel's own body: ``axis`` is then in its frame, so the
            rolling direction turns with it, while the contact impulse acts on
            ``body`` (the light wheel passes its tyre force to the chassis).
        cornering_stiffness : float
            The tyre's C_α (N/rad): sideways force per radian of slip angle, below the
            friction circle; ``inf`` (the default) for a wheel that does not slip sideways.
        """
        if not cornering_stiffness > 0:
            raise ValueError(f"cornering_stiffness must be > 0 N/rad, got {cornering_stiffness!r}")
        axis = np.asarray(axis, dtype=float)
        axis = axis / np.hypot(*axis)
        values = dict(anchor=np.asarray(anchor, dtype=float), axis=axis, radius=radius,
                      inv_spin=1.0 / spin_inertia, load=load, tau_max=tau_max,
                      position_gain=position_gain, compliance=1.0 / cornering_stiffness)
        for name, value in values.items():
            self._fields[name].append(value)
        self._wheel_bodies.append(body)
        self._axis_bodies.append(body if axis_body is None else axis_body)
        self.torque = np.append(self.torque, 0.0)
        self.omega_ref = np.append(self.omega_ref, 0.0)
        self.omega = np.append(self.omega, 0.0)
        self.phi = np.append(self.phi, 0.0)
        self.phi_ref = np.append(self.phi_ref, 0.0)
        self._warm_contact = np.vstack([self._warm_contact, np.zeros((1, 2))])
        self._warm_motor = np.append(self._warm_motor, 0.0)
        self._dirty = True
        return len(self._wheel_bodies) - 1

    def _build(self):
        """Map wheels to batch records and freeze the per-wheel arrays."""
        order = batch_order(self.world.space)
        self._index = order
        bodies = list(self.world.space.bodies)
        self._n_bodies = len(order)
        by_index = {order[b.id]: b for b in bodies}
        self._inv_mass = np.array([1.0 / by_index[i].mass for i in range(self._n_bodies)])
        self._inv_moment = np.array([1.0 / by_index[i].moment for i in range(self._n_bodies)])
        self._body = np.array([order[b.id] for b in self._wheel_bodies], dtype=np.intp)
        self._axis_body = np.array([order[b.id] for b in self._axis_bodies], dtype=np.intp)
        self._steered = np.flatnonzero(self._axis_body != self._body)
        for name, values in self._fields.items():
            setattr(self, "_" + name, np.array(values, dtype=float))
        self._inv_mass_3 = np.column_stack([self._inv_mass, self._inv_mass, self._inv_moment])
        self._share = np.bincount(self._body, minlength=self._n_bodies)[self._body].astype(float)
        self._r2_inv_spin = self._radius * (self._radius * self._inv_spin)
        self._static = _StaticRows(self)
        self._dirty = False

    def _read(self):
        return self.world.bodies.read()

    def apply(self, dt):
        """Solve the contact and motor impulses of one step and apply them."""
        if not self._wheel_bodies:
            return
        if self._dirty:
            self._build()
        rec = self._read()                       # columns: angle, x, y, vx, vy, w
        rows = _Rows(self._static, self, rec, dt)
        u = rec[:, 3:6].copy()
        rows.warm_start(u)
        for _ in range(self.world.sweeps):          # Jacobi sweeps, warm started
            rows.solve(u)
        self._carry_steered_wheels(rec, u, rows.offset, dt)
        self.omega[:] = rows.omega
        self._warm_contact, self._warm_motor = rows.p, rows.p_motor
        self.last_limit = rows.limit
        self.world.bodies.write(u)

    def body_states(self, rows=None):
        """States of every body — or of the rows ``rows`` — as an array (n, 6): angle, x, y, vx, vy, ω."""
        if self._dirty:
            self._build()
        return self._read().copy() if rows is None else self._read()[rows]

    def body_index(self, body):
        """Row of ``body`` in :meth:`body_states`."""
        if self._dirty:
            self._build()
        return self._index[body.id]

    def integrate(self, dt):
        """Advance the wheel angles φ and the motors' reference angles by one step."""
        self.phi += self.omega * dt
        self.phi_ref = self.phi + np.minimum(np.maximum(self.phi_ref + self.omega_ref * dt - self.phi, -MAX_LAG),
                                             MAX_LAG)

    def _carry_steered_wheels(self, rec, u, offset, dt):
        """Give each steered wheel's body the velocity that brings it onto its kingpin in this step.

        The tyre force acts on the chassis; the wheel's body only carries the servo.  It moves
        with its kingpin's velocity plus what closes the gap left to the kingpin (m/s):
        v_w = v_k + (x_k − x_w)/dt.  With the kingpin's velocity alone the gap would grow a
        little each step, as a chord leaves its arc, and the pivot joint, pulling it shut, would
        push the chassis toward a direction fixed by the car's start: its circles would drift
        (3.7 mm a turn at 1 m/s), whatever the step.  ``offset`` are the contacts' world-frame
        offsets from their bodies (complex, m; a steered wheel's contact is its kingpin).
        """
        steered = self._steered
        if steered.size:
            chassis, wheel = self._body[steered], self._axis_body[steered]
            kingpin = u[chassis, 0] + 1j * (u[chassis, 1] + u[chassis, 2] * offset[steered])   # v_k = v + ω × r
            gap = rec[chassis, 1] + 1j * rec[chassis, 2] + offset[steered] - (rec[wheel, 1] + 1j * rec[wheel, 2])
            u[wheel, :2] = (kingpin + gap / dt).view(float).reshape(-1, 2)


class _StaticRows:
    """Per-wheel constants of the solver, gathered once per build."""

    def __init__(self, traction):
        t = traction
        self.body, self.axis_body = t._body, t._axis_body
        self.anchor, self.axis = (v.reshape(-1, 2) @ np.array([1, 1j]) for v in (t._anchor, t._axis))  # complex
        self.load = t._load
        self.inv_m = t._inv_mass_3[t._body]
        # the wheel's share of its body: inverse mass and inverse moment, n times larger
        self.split_inv_mass = t._inv_mass[t._body] * t._share
        self.split_inv_moment = t._inv_moment[t._body] * t._share
        # wheels grouped by body, to sum their impulses per body (np.add.reduceat)
        self.by_body = np.argsort(t._body, kind="stable")
        self.carriers, self.group_starts = np.unique(t._body[self.by_body], return_index=True)
        self.inv_spin = t._inv_spin
        self.spin = 1.0 / self.inv_spin
        self.radius = t._radius
        self.r_inv_spin = self.radius * self.inv_spin
        self.r2_inv_spin = t._r2_inv_spin
        self.tau_max = t._tau_max
        self.position_gain = t._position_gain
        self.compliance = t._compliance
        self.soft = bool(np.any(self.compliance > 0))


class _Rows:
    """The motor and contact rows of one step, for every wheel of the world.

    Each wheel has a motor row (impulse ``p_motor`` on its spin) and a contact
    with two rows, rolling and sideways (impulses ``p`` (n, 2)); ``jac`` (n, 2, 3)
    maps its body's velocity (vx, vy, ω) to the contact's rolling and sideways speed.
    """

    def __init__(self, static, traction, rec, dt):
        c = static
        world = traction.world
        self.static = c
        self.body, self.inv_m = c.body, c.inv_m
        self.spin, self.inv_spin = c.spin, c.inv_spin
        turn = np.exp(1j * rec[:, 0])                          # e^{iθ}: every body's rotation
        self.offset = turn[c.body] * c.anchor                 # r = e^{iθ}·anchor: contact − body (m)
        contact = ((rec[:, 1] + 1j * rec[:, 2])[c.body] + self.offset).view(float).reshape(-1, 2)  # (m)
        if world.texture is None:
            self.radius, self.r_inv_spin, r2_inv_spin = c.radius, c.r_inv_spin, c.r2_inv_spin
        else:                                                  # r_eff = r (1 + ε(x, y)): the floor's texture
            self.radius = c.radius * (1.0 + world.texture.at(contact))
            self.r_inv_spin = self.radius * c.inv_spin
            r2_inv_spin = self.radius * self.r_inv_spin
        rolling = turn[c.axis_body] * c.axis                  # n = e^{iθ}·axis: rolling direction
        moment = np.conj(self.offset) * rolling               # conj(r)·n = r·n + i (r×n)
        jac = np.empty((len(c.body), 2, 3))
        jac[:, 0, 0], jac[:, 0, 1], jac[:, 0, 2] = rolling.real, rolling.imag, moment.imag   # v·n + ω (r×n)
        jac[:, 1, 0], jac[:, 1, 1], jac[:, 1, 2] = -rolling.imag, rolling.real, moment.real  # v·(i n) + ω (r·n)
        self.jac = jac
        arm = moment.view(float).reshape(-1, 2)[:, ::-1]      # lever arms of the rolling, sideways rows
        k = c.split_inv_mass[:, None] + c.split_inv_moment[:, None] * arm * arm   # K = n_b/m + n_b·arm²/I
        if c.soft:                                             # the slip-angle law as a soft row:
            u = rec[c.body, 3:6]                               # γ = |v_l|/(C_α·dt), K_t + γ
            rolling_speed = np.abs(np.einsum("ij,ij->i", jac[:, 0, :], u))
            self.gamma = np.maximum(rolling_speed, SLIP_SPEED) * c.compliance / dt
            k[:, 1] += self.gamma
        self.inv_k_held = 1.0 / k                              # wheel held by its motor
        k[:, 0] += r2_inv_spin                                 # + r_w²/I_w: the wheel's spin too
        self.inv_k_free = 1.0 / k                              # wheel turning freely
        self.limit = friction_force(world, c.load, contact) * dt   # μ·N·dt
        self.motor_limit = c.tau_max * dt
        # ω_ref + k_p (φ_ref − φ): a stepper also tracks its reference angle
        self.omega_ref = traction.omega_ref + c.position_gain * (traction.phi_ref - traction.phi)
        self.omega = traction.omega + traction.torque * dt * self.inv_spin    # ω + τ·dt / I_w
        self.rim = np.zeros((len(c.body), 2))                  # target (rolling, sideways) speed
        # warm start: begin from last step's impulses, within this step's limits
        lim = self.motor_limit                                  # |P_m| ≤ τ_max·dt (np.clip, faster)
        self.p_motor = np.minimum(np.maximum(traction._warm_motor, -lim), lim)
        self.p = friction_circle(traction._warm_contact, self.limit)          # |P| ≤ μ·N·dt

    def warm_start(self, u):
        """Apply the warm-start impulses to the body velocities ``u`` and the spin rates."""
        self.omega += (self.p_motor - self.p[:, 0] * self.radius) * self.inv_spin   # Δω = (P_m − r_w P_l) / I_w
        self._push(u, self.p)

    def _push(self, u, impulse):
        """Add every wheel's contact impulses (n, 2) to its body's velocity in ``u``."""
        c = self.static
        du = (impulse[:, None, :] @ self.jac)[:, 0, :] * self.inv_m   # Δu = M⁻¹ Jᵀ P
        u[c.carriers] += np.add.reduceat(du[c.by_body], c.group_starts)

    def solve(self, u):
        """One projected Jacobi sweep over every row; updates ``u`` in place.

        Each wheel's motor and rolling contact form a stiff chain (a light
        wheel between a heavy chassis and a stiff motor), so they are solved as
        one block: first assuming the motor holds the wheel at its reference
        rate, then, where that would need more than the torque limit, with the
        motor's torque clamped and the wheel turning freely.
        """
        speed = (self.jac @ u[self.body][:, :, None])[:, :, 0]   # J u: contact speeds, rolling and sideways
        if self.static.soft:
            self.rim[:, 1] = -self.gamma * self.p[:, 1]        # soft row: J u + γ P → 0, so P_t = −v_t·dt·C_α/|v_l|
        self.rim[:, 0] = self.radius * self.omega_ref
        held = friction_circle(self.p - (speed - self.rim) * self.inv_k_held, self.limit)  # P − (Ju − rim)/K
        # P_m + I_w (ω_ref − ω) + r_w ΔP_l: the motor impulse that holds the wheel at ω_ref
        pm = self.p_motor + self.spin * (self.omega_ref - self.omega) + self.radius * (held[:, 0] - self.p[:, 0])
        pm_clamped = np.minimum(np.maximum(pm, -self.motor_limit), self.motor_limit)   # np.clip, faster
        self.rim[:, 0] = self.radius * (self.omega + (pm_clamped - self.p_motor) * self.inv_spin)
        free = friction_circle(self.p - (speed - self.rim) * self.inv_k_free, self.limit)
        p = np.where((pm_clamped != pm)[:, None], free, held)
        dp = p - self.p
        self._push(u, dp)
        self.omega = self.omega + (pm_clamped - self.p_motor) * self.inv_spin - dp[:, 0] * self.r_inv_spin
        self.p, self.p_motor = p, pm_clamped
