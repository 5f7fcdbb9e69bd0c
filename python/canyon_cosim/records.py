"""records.h5 and dataset files (docs/dataset.md) as numpy arrays, and as a PyTorch Dataset when
torch is importable.

    from canyon_cosim import records
    trajs = records.load("runs/default/records.h5")      # list of Trajectory
    t = trajs[0]
    t.truth["true_xy_m"]            # (T, 2)
    t.true_paths["delay_s"]         # (T, 4, P), NaN-padded; t.true_paths["mask"] (T, 4, P) bool
    t.estimates["z"]                # (T, 4, N, 6); t.estimates["z_detected"] (T, 4, N) bool
    ds = records.StepDataset("runs/dataset.h5", split="train")   # torch Dataset or numpy one
"""

import importlib.util

import numpy as np

FORMAT = "canyon-cosim trajectories"

TRUTH_KEYS = ("true_xy_m", "true_heading_rad", "true_speed_mps", "true_clock_error_s", "los")
ESTIMATE_KEYS = ("z", "z_detected", "selected_array", "compensation_heading_rad", "wls_valid",
                 "wls_xy_m", "wls_clock_error_s", "ekf_valid", "ekf_xy_m", "ukf_valid", "ukf_xy_m",
                 "vpchat_valid", "vpchat_xy_m", "vochat_valid", "vochat_heading_rad",
                 "odometry_speed_mps", "odometry_yaw_rate_rps", "fused_valid", "fused_xy_m",
                 "fused_heading_rad")
_BOOL = {"los", "z_detected", "wls_valid", "ekf_valid", "ukf_valid", "vpchat_valid",
         "vochat_valid", "fused_valid"}


def _s(v):
    return v.decode() if isinstance(v, bytes) else str(v)


class Trajectory:
    """One trajectory group: attrs (dict), step, time_s, truth, true_paths, estimates, crlb,
    mcrb (dicts of numpy arrays)."""

    def __init__(self, group):
        self.attrs = {k: (_s(v) if isinstance(v, (bytes, str)) else v.item() if hasattr(v, "item") else v)
                      for k, v in group.attrs.items()}
        self.name = group.name
        self.step = group["step"][:]
        self.time_s = group["time_s"][:]
        self.truth = {k: self._read(group, k) for k in TRUTH_KEYS}
        tp = group["true_paths"]
        count = tp["count"][:]
        self.true_paths = {k: tp[k][:] for k in ("delay_s", "aod_az_rad", "aod_el_rad",
                                                 "aoa_az_rad", "aoa_el_rad", "order")}
        self.true_paths["gain"] = tp["gain_re"][:] + 1j * tp["gain_im"][:]
        self.true_paths["count"] = count
        P = self.true_paths["delay_s"].shape[-1]
        self.true_paths["mask"] = np.arange(P)[None, None, :] < count[:, :, None]
        if "interaction_kinds" in tp:
            self.true_paths["interaction_kinds"] = tp["interaction_kinds"][:]
        self.estimates = {k: self._read(group, k) for k in ESTIMATE_KEYS if k in group}
        self.crlb = {k: v[:] for k, v in group["crlb"].items()} if "crlb" in group else {}
        # The misspecified bound (metrics.mcrb_every_steps), NaN off its computed steps.
        self.mcrb = {k: v[:] for k, v in group["mcrb"].items()} if "mcrb" in group else {}

    @staticmethod
    def _read(group, key):
        a = group[key][:]
        return a.astype(bool) if key in _BOOL else a

    @property
    def split(self):
        return self.attrs.get("split", "")

    @property
    def num_steps(self):
        return len(self.step)

    def __repr__(self):
        return "Trajectory(%s, %d steps, split=%r)" % (self.name, self.num_steps, self.split)


def load(path, split=None):
    """Every trajectory of a records.h5 or a `cosim dataset` file (optionally one split), in
    file order. Raises ValueError naming the file when it is not such a file."""
    import h5py
    with h5py.File(path, "r") as f:
        if _s(f.attrs.get("format", "")) != FORMAT:
            raise ValueError("%s: not a canyon-cosim trajectory file (format attribute %r)"
                             % (path, _s(f.attrs.get("format", ""))))
        if int(f.attrs.get("format_version", -1)) != 1:
            raise ValueError("%s: format_version %r, this reader knows 1"
                             % (path, f.attrs.get("format_version")))
        out = [Trajectory(g) for _, g in sorted(f["trajectories"].items())]
    if split is not None:
        out = [t for t in out if t.split == split]
    return out


def stack_steps(trajectories):
    """All steps of `trajectories` as one dict of arrays (first axis: steps); true paths padded
    to the largest P of them. Adds "trajectory" (the group index of each step)."""
    P = max(t.true_paths["delay_s"].shape[-1] for t in trajectories)
    out = {}

    def pad(a, fill):
        w = [(0, 0)] * a.ndim
        w[2] = (0, P - a.shape[2])
        return np.pad(a, w, constant_values=fill)

    for t in trajectories:
        parts = dict(t.truth)
        parts.update(t.estimates)
        for k, v in t.true_paths.items():
            if k == "count":
                parts["true_paths/count"] = v
            elif k == "mask":
                parts["true_paths/mask"] = pad(v, False)
            elif k == "order":
                parts["true_paths/order"] = pad(v, -1)
            elif k != "interaction_kinds":
                parts["true_paths/" + k] = pad(v, np.nan)
        parts["trajectory"] = np.full(t.num_steps, t.attrs.get("index", 0), dtype=np.int32)
        parts["time_s"] = t.time_s
        for k, v in parts.items():
            out.setdefault(k, []).append(v)
    return {k: np.concatenate(v, axis=0) for k, v in out.items()}


class NumpyStepDataset:
    """The steps of a file as (inputs, targets) samples, numpy: inputs = the receiver's view
    (z with undetected rows zeroed, z_detected, odometry), targets = the truth (pose)."""

    def __init__(self, path, split=None, inputs=("z", "z_detected"),
                 targets=("true_xy_m", "true_heading_rad")):
        trajs = load(path, split)
        if not trajs:
            raise ValueError("%s: no trajectories%s" % (path, "" if split is None
                                                         else " of split %r" % split))
        self.arrays = stack_steps(trajs)
        self.inputs, self.targets = tuple(inputs), tuple(targets)
        z = self.arrays["z"]
        self.arrays["z"] = np.where(self.arrays["z_detected"][..., None], np.nan_to_num(z), 0.0)

    def __len__(self):
        return len(self.arrays["step"]) if "step" in self.arrays else len(self.arrays["time_s"])

    def __getitem__(self, i):
        return ({k: self.arrays[k][i] for k in self.inputs},
                {k: self.arrays[k][i] for k in self.targets})


HAVE_TORCH = importlib.util.find_spec("torch") is not None
_torch_dataset_class = None


def _torch_dataset():
    """TorchStepDataset, defined on first use (importing torch takes seconds)."""
    global _torch_dataset_class
    if _torch_dataset_class is None:
        import torch

        class TorchStepDataset(torch.utils.data.Dataset):
            """NumpyStepDataset's samples as float32 tensors (a torch.utils.data.Dataset)."""

            def __init__(self, path, split=None, inputs=("z", "z_detected"),
                         targets=("true_xy_m", "true_heading_rad")):
                self.numpy = NumpyStepDataset(path, split, inputs, targets)

            def __len__(self):
                return len(self.numpy)

            def __getitem__(self, i):
                x, y = self.numpy[i]

                def conv(d):
                    return {k: torch.as_tensor(np.asarray(v, dtype=np.float32))
                            for k, v in d.items()}

                return conv(x), conv(y)

        _torch_dataset_class = TorchStepDataset
    return _torch_dataset_class


def StepDataset(path, split=None, inputs=("z", "z_detected"),
                targets=("true_xy_m", "true_heading_rad")):
    """The steps of a trajectory file as (inputs, targets) samples: a torch.utils.data.Dataset
    of float32 tensors when torch is importable (HAVE_TORCH), else a NumpyStepDataset."""
    if HAVE_TORCH:
        return _torch_dataset()(path, split, inputs, targets)
    return NumpyStepDataset(path, split, inputs, targets)
