"""A simple receiver in Python: LOS-only least squares with the beams steered at the last fix.

Every step it measures each array with beams pointed along the line of sight of its predicted
position (the last fix moved by the odometer speed along its heading), and fits the vehicle
position whose LOS directions best explain the measured energy of every precoder / combiner
pair: for a single path the energy of pair m is proportional to ||W_m^H a_r||^2 ||F_m^H a_t||^2
(whitened combiners, steering vectors of the LOS at both ends). The fit is a coarse-to-fine
search of that match over candidate positions (the energy profile projected on its model, the
gain free). Without a fix it acquires over the BS sector. It uses what the loop gives every
receiver (measurements, odometry, the static facts): no truth. docs/python.md.
"""

import math

import numpy as np


def _steer(n, v):
    """[a(v)]_k = exp(-j pi k v), k = 0..n-1, for spatial frequencies v (shape C): n x C."""
    return np.exp(-1j * math.pi * np.arange(n)[:, None] * np.asarray(v)[None, :])


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


class LosLeastSquares:
    name = "los_ls"
    num_paths = 1

    def __init__(self, search_halfwidth_m=1.0):
        self.half = search_halfwidth_m
        self.fix = None  # last position fix (x, y), m
        self.heading = None  # heading used for the arrays, rad
        self.last_time = None

    def start(self, facts):
        self.f = facts
        bs = facts["base_stations"][0]
        self.bs_pos = np.array(bs["position_world_m"])
        self.bs_az = bs["boresight_az_world_rad"]
        self.bs_shape = (bs["columns"], bs["rows"])
        self.ego_shape = (facts["ego_array_columns"], facts["ego_array_rows"])
        self.offsets = np.array([a["offset_vehicle_m"] for a in facts["ego_arrays"]])
        self.yaws = np.array([a["boresight_yaw_vehicle_rad"] for a in facts["ego_arrays"]])
        self.height = facts["ego_array_height_m"]
        self.heading = facts["road_direction_rad"]
        self.dt = facts["dt_s"]
        return None  # initial access on every array, windows by coarse synchronisation

    def _los_local(self, centres, a):
        """LOS directions of array a, local at both ends, for candidate centres (C x 2)."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        off = self.offsets[a]
        pos = centres + np.array([c * off[0] - s * off[1], s * off[0] + c * off[1]])
        d = np.column_stack([pos[:, 0] - self.bs_pos[0], pos[:, 1] - self.bs_pos[1],
                             np.full(len(pos), self.height - self.bs_pos[2])])
        r = np.linalg.norm(d, axis=1)
        dod_az = _wrap(np.arctan2(d[:, 1], d[:, 0]) - self.bs_az)
        dod_el = np.arcsin(d[:, 2] / r)
        doa_az = _wrap(np.arctan2(-d[:, 1], -d[:, 0]) - self.heading - self.yaws[a])
        doa_el = -dod_el
        return dod_az, dod_el, doa_az, doa_el

    def _score(self, meas, centres):
        """Sum over arrays of the energy profile's match with the LOS model at each centre."""
        total = np.zeros(len(centres))
        for a, am in enumerate(meas.arrays):
            M, ns, q = am.num_measurements, am.num_streams, am.num_pilots
            if M == 0 or am.combiners_horizontal.size == 0:
                continue
            # Column m Q + q of y_whitened is breve y_m[q]: (N_s, Q, M) in Fortran order.
            y = np.asarray(am.y_whitened).reshape(ns, q, M, order="F")
            energy = np.sum(np.abs(y) ** 2, axis=(0, 1))  # per pair m
            energy = np.maximum(energy - ns * q * meas.noise_variance_w, 0.0)
            dod_az, dod_el, doa_az, doa_el = self._los_local(centres, a)
            bx, by = self.bs_shape
            ex, ey = self.ego_shape
            at_h = _steer(bx, np.cos(dod_el) * np.sin(dod_az))
            at_v = _steer(by, np.sin(dod_el))
            ar_h = _steer(ex, np.cos(doa_el) * np.sin(doa_az))
            ar_v = _steer(ey, np.sin(doa_el))
            # F^H a_t and W^H a_r by the beams' Kronecker factors (columns m * N_s + n).
            fa = (am.precoders_horizontal.conj().T @ at_h) * (am.precoders_vertical.conj().T @ at_v)
            wa = (am.combiners_horizontal.conj().T @ ar_h) * (
                am.combiners_vertical.conj().T @ ar_v)
            # Whitening: L_m^{-1} (W_m^H a_r); column m N_s + j of `whitening`: [i, j, m].
            linv = np.asarray(am.whitening).reshape(ns, ns, M, order="F")
            wa = np.einsum("ijm,mjc->mic", linv, wa.reshape(M, ns, -1))
            g = np.sum(np.abs(wa) ** 2, axis=1) * np.sum(np.abs(fa.reshape(M, ns, -1)) ** 2, axis=1)
            norm = np.linalg.norm(g, axis=0)
            total += (energy @ g) / np.where(norm > 0, norm, 1.0)
        return total

    def _search(self, meas, centre, half, step):
        xs = np.arange(-half, half + 1e-9, step)
        gx, gy = np.meshgrid(xs, xs)
        cand = centre + np.column_stack([gx.ravel(), gy.ravel()])
        return cand[int(np.argmax(self._score(meas, cand)))]

    def _acquire(self, meas):
        # Polar grid over the BS sector (+-70 deg, 4..60 m), then finer around the best.
        r = np.arange(4.0, 60.0, 1.5)
        az = np.radians(np.arange(-70.0, 70.1, 2.0)) + self.bs_az
        R, A = np.meshgrid(r, az)
        cand = self.bs_pos[:2] + np.column_stack([(R * np.cos(A)).ravel(),
                                                  (R * np.sin(A)).ravel()])
        best = cand[int(np.argmax(self._score(meas, cand)))]
        best = self._search(meas, best, 2.0, 0.25)
        return self._search(meas, best, 0.3, 0.05)

    def step(self, inp):
        meas = inp.measurements
        if inp.odometry_yaw_rate_radps is not None and self.last_time is not None:
            self.heading += inp.odometry_yaw_rate_radps * (inp.time_s - self.last_time)
        self.last_time = inp.time_s
        if self.fix is None:
            fix = self._acquire(meas)
        else:
            fix = self._search(meas, self.fix, self.half, 0.1)
            fix = self._search(meas, fix, 0.1, 0.02)
        self.fix = fix
        # Steer the next step's beams at the predicted LOS of every array.
        speed = inp.odometry_speed_mps or 0.0
        pred = fix + speed * self.dt * np.array([math.cos(self.heading), math.sin(self.heading)])
        beams = []
        for a in range(4):
            dod_az, dod_el, doa_az, doa_el = self._los_local(pred[None, :], a)
            beams.append(np.array([[dod_az[0], dod_el[0], doa_az[0], doa_el[0]]]))
        estimates = {"position_m": fix, "heading_rad": self.heading}
        return estimates, {"beams": beams, "windows": None}
