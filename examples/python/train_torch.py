"""A small PyTorch model trained on a generated dataset: F-MOMP's Z of the four arrays (the
receiver's view) -> the vehicle position relative to the BS. Not VO-ChAT / VP-ChAT, just the
loader in use.

    cosim dataset --config scenarios/urban_canyon/default.ini --out runs/ds.h5 --trajectories 8
    PYTHONPATH=build/release/python python3 examples/python/train_torch.py runs/ds.h5 [EPOCHS]
"""
import sys

import numpy as np
import torch

from canyon_cosim import records

path = sys.argv[1]
epochs = int(sys.argv[2]) if len(sys.argv) > 2 else 30
torch.manual_seed(0)
if records.load(path, split="test"):
    train = records.StepDataset(path, split="train")
    test = records.StepDataset(path, split="test")
else:  # a run's records.h5: hold out the last quarter of its steps
    every = records.StepDataset(path)
    n = len(every)
    train, test = (torch.utils.data.Subset(every, range(0, 3 * n // 4)),
                   torch.utils.data.Subset(every, range(3 * n // 4, n)))
print("train %d steps, test %d steps" % (len(train), len(test)))


def batch(samples):
    x = torch.stack([torch.cat([s[0]["z"].flatten(), s[0]["z_detected"].flatten()])
                     for s in samples])
    y = torch.stack([s[1]["true_xy_m"] for s in samples])
    return x, y


xs, ys = batch([train[i] for i in range(len(train))])
xt, yt = batch([test[i] for i in range(len(test))])
# Scale: delays in ns, positions relative to the mean of the training targets.
scale = xs.abs().amax(dim=0).clamp(min=1e-12)
mean = ys.mean(dim=0)
model = torch.nn.Sequential(torch.nn.Linear(xs.shape[1], 64), torch.nn.ReLU(),
                            torch.nn.Linear(64, 64), torch.nn.ReLU(), torch.nn.Linear(64, 2))
opt = torch.optim.Adam(model.parameters(), lr=3e-3)
loader = torch.utils.data.DataLoader(torch.utils.data.TensorDataset(xs / scale, ys - mean),
                                     batch_size=64, shuffle=True)
for epoch in range(epochs):
    for xb, yb in loader:
        opt.zero_grad()
        loss = torch.nn.functional.mse_loss(model(xb), yb)
        loss.backward()
        opt.step()
    if epoch % 10 == 0 or epoch == epochs - 1:
        with torch.no_grad():
            err = (model(xt / scale) + mean - yt).norm(dim=1).numpy()
        print("epoch %3d  train loss %.3f  test position error p50 %.2f m  p95 %.2f m"
              % (epoch, loss.item(), np.median(err), np.percentile(err, 95)))
