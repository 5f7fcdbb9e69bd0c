"""The closed loop from Python: Simulation, Step, trace, side_by_side."""

import os
import tempfile

from . import _core


def resource_root():
    """Where the scenarios, models and the authors' data are (installed share dir or the source
    tree the module was built from)."""
    return _core.resource_root()


def _config_path(config):
    if config is None:
        return os.path.join(resource_root(), "scenarios", "urban_canyon", "default.ini")
    return os.fspath(config)


def config_text(config=None, set=None):
    """The effective configuration (config.ini) of `config` with the overrides `set`; raises
    ConfigError naming the file, key, value and allowed range as `cosim run` does."""
    return _core.config_text(_config_path(config), set)


def trace(x_m, y_m, heading_rad, config=None, set=None, order=-1):
    """The traced paths of the four ego arrays at one pose (`cosim trace --at`, no traffic):
    a dict of 4 x P arrays (gain, delay_s, aod/aoa az/el in rad, global frame, order), padded
    with NaN (order -1) where ``mask`` is False; ``count`` the paths per array."""
    return _core.trace(_config_path(config), set, x_m, y_m, heading_rad, order)


class Step:
    """One step of a Simulation: the truth (for metrics and training) and the receiver's
    estimates as numpy arrays. ``measurements`` is only available for the latest step."""

    def __init__(self, sim, index):
        self._sim = sim
        self.index = index
        self._truth = sim._core.record_truth(index)

    step = property(lambda self: self._truth["step"])
    time_s = property(lambda self: self._truth["time_s"])
    true_xy_m = property(lambda self: self._truth["true_xy_m"])
    true_heading_rad = property(lambda self: self._truth["true_heading_rad"])
    true_speed_mps = property(lambda self: self._truth["true_speed_mps"])
    true_clock_error_s = property(lambda self: self._truth["true_clock_error_s"])
    los = property(lambda self: self._truth["los"])

    @property
    def true_paths(self):
        """Padded 4 x P arrays of the step's true paths (see trace())."""
        return self._sim._core.record_paths(self.index)

    @property
    def estimates(self):
        """The primary receiver's estimates as records.h5 holds them: z (4 x N x 6), z_detected,
        wls/ekf/ukf/vpchat/fused _valid and _xy_m, headings, selected_array."""
        return self._sim._core.record_estimates(self.index)

    @property
    def measurements(self):
        """The step's measurements (views into the loop's buffers, no copies): only while this is
        the latest step; copy (numpy.array(x)) what you keep."""
        if self.index != self._sim._core.steps - 1:
            raise IndexError("measurements: only the latest step's are kept (step %d of %d)"
                             % (self.index, self._sim._core.steps))
        return self._sim._core.measurements()


class Simulation:
    """One closed-loop run of a scenario, stepped from Python.

    config: the scenario .ini (None: the default scenario); set: overrides as for
    ``cosim run --set`` (a dict {key: value} or a list of "key=value"); out: the run directory
    (None: a new temporary directory); overwrite: as --overwrite; receiver: None (ours), or a
    Python receiver object; beside: receivers run on the same measurements ("canyon" = ours);
    quiet: no progress line. The run directory gets the same files as ``cosim run`` when the
    run finishes (finish(), or the end of iteration)."""

    def __init__(self, config=None, set=None, out=None, overwrite=False, receiver=None,
                 beside=(), quiet=True):
        if out is None:
            out = tempfile.mkdtemp(prefix="canyon-cosim-")
        self.out = os.fspath(out)
        self._core = _core._Simulation(_config_path(config), set, self.out, overwrite, receiver,
                                       list(beside), quiet)
        self._summary = None
        #: the primary receiver's name ("canyon": ours), as in messages and side_by_side()
        self.receiver_name = ("canyon" if receiver is None or receiver == "canyon" else
                              str(getattr(receiver, "name", type(receiver).__name__)))

    def step(self):
        """Runs one step; returns its Step, or None when the run has ended."""
        if not self._core.step():
            return None
        return Step(self, self._core.steps - 1)

    def __iter__(self):
        while True:
            s = self.step()
            if s is None:
                break
            yield s
        self.finish()

    def run(self):
        """Runs to the end and returns the summary (summary.json as a dict)."""
        for _ in self:
            pass
        return self.finish()

    def finish(self):
        """Ends the run: writes records.h5, summary.json and commits the run directory (once);
        returns the summary as a dict."""
        if self._summary is None:
            self._summary = self._core.finish()
        return self._summary

    running = property(lambda self: self._core.running)
    steps = property(lambda self: self._core.steps)
    end = property(lambda self: self._core.end)
    end_message = property(lambda self: self._core.end_message)


def side_by_side(summary, primary="primary"):
    """A text table of the primary receiver's errors (column `primary`, e.g.
    Simulation.receiver_name) beside each receiver's of ``beside``."""
    cols = [(primary, summary)] + list(summary.get("beside", {}).items())
    rows = []

    def cell(s, *keys):
        for k in keys:
            if not isinstance(s, dict) or k not in s:
                return "-"
            s = s[k]
        return "%.3f" % s if isinstance(s, (int, float)) and s is not None else "-"

    for est in ("wls", "ekf", "ukf", "vpchat", "fused"):
        for p in ("p50", "p95"):
            rows.append(("position %s %s [m]" % (est, p),
                         [cell(s, "position_error_m", est, p) for _, s in cols]))
    for p in ("p50", "p95"):
        rows.append(("channel delay %s [ns]" % p,
                     [cell(s, "channel_error", "delay_ns", p) for _, s in cols]))
        rows.append(("channel aoa_az %s [deg]" % p,
                     [cell(s, "channel_error", "aoa_az_deg", p) for _, s in cols]))
    rows = [r for r in rows if any(c != "-" for c in r[1])]
    w = max(len(r[0]) for r in rows) if rows else 10
    lines = ["%-*s " % (w, "") + " ".join("%12s" % n[:12] for n, _ in cols)]
    for name, cells in rows:
        lines.append("%-*s " % (w, name) + " ".join("%12s" % c for c in cells))
    return "\n".join(lines)
