"""The traversability network in PyTorch (the paper's architecture; see
docs/model.md).  The C forward pass (lib/cnn*.c) computes the same function
from the exported TRVW file (libtrav.weights).

    net = TravNet(speed_mean=1.38, speed_std=0.756)
    y = net(patches, speeds_mps)        # patches (n, 64, 32), speeds (n,) -> (n, 3)
    export(net, "w.trvw", meta={...})   # TRVW file for trav_cnn_load / trav sweep

Decisions the paper leaves open (docs/model.md): 'same' padding (1) in the
3x3 convolutions; the speed is normalised inside the model as
(v - speed_mean) / speed_std with constants stored in the weights file and
appended after the fc layer (index 256 of the head input; trav-cnn-2 may
narrow the fc layer and the heads, "arch.fc" / "arch.head_fc"); PyTorch's
default initialisation (Kaiming-uniform weights, uniform biases in
+-1/sqrt(fan_in)); dropout 0.1 before each of the two head layers, active
only in training.
"""

from __future__ import annotations

import torch
from torch import nn

from . import weights as W

HEADS = W.HEADS


class Head(nn.Module):
    """[dropout, fc 256, ReLU] x 2, then fc 1 (linear)."""

    def __init__(self, n_in: int = 257, n_hidden: int = 256, dropout: float = 0.1):
        super().__init__()
        self.drop1 = nn.Dropout(dropout)
        self.fc1 = nn.Linear(n_in, n_hidden)
        self.drop2 = nn.Dropout(dropout)
        self.fc2 = nn.Linear(n_hidden, n_hidden)
        self.out = nn.Linear(n_hidden, 1)

    def forward(self, x):
        x = torch.relu(self.fc1(self.drop1(x)))
        x = torch.relu(self.fc2(self.drop2(x)))
        return self.out(x)


class TravNet(nn.Module):
    """Input: patches (n, 64, 32) or (n, 1, 64, 32) float32 metres (trav/patch.h
    layout) and target speeds (n,) in m/s.  Output: (n, 3) = L, E, A (raw)."""

    def __init__(self, speed_mean: float = 1.38, speed_std: float = 0.756,
                 speed_min: float = 0.07, speed_max: float = 2.69, dropout: float = 0.1,
                 arch: str = W.ARCH, fc: int = 256, head_fc: int = 256):
        super().__init__()
        spec = W.arch_spec(arch)
        W.tensor_shapes(arch, fc, head_fc)  # checks the widths
        self.arch = arch
        self.widths = (int(fc), int(head_fc))
        k, pad = spec["kernels"], spec["padding"]
        self.zero_sum = bool(spec["meta"].get("arch.conv1_zero_sum"))
        self.conv1 = nn.Conv2d(1, 10, k[0], padding=pad)
        self.conv2 = nn.Conv2d(10, 10, k[1], padding=pad)
        self.conv3 = nn.Conv2d(10, 10, k[2], padding=pad)
        self.pool = nn.MaxPool2d(2, 2)
        self.fc = nn.Linear(W.n_features(arch), fc)
        self.L = Head(fc + 1, head_fc, dropout)
        self.E = Head(fc + 1, head_fc, dropout)
        self.A = Head(fc + 1, head_fc, dropout)
        # The convolutions' weights are kept channels-last (NHWC): oneDNN's
        # kernels for these 10-channel layers and the pooling then run about
        # 1.8x faster (forward and backward) than in the default layout.  The
        # values are the same; the layout is only memory order (tensors()
        # exports them contiguous).
        for c in (self.conv1, self.conv2, self.conv3):
            c.to(memory_format=torch.channels_last)
        self.register_buffer("speed_mean", torch.tensor(float(speed_mean), dtype=torch.float32))
        self.register_buffer("speed_std", torch.tensor(float(speed_std), dtype=torch.float32))
        self.speed_range = (float(speed_min), float(speed_max))

    def conv1_weight(self):
        """The first kernel as the model uses it: for trav-cnn-2 projected to
        zero sum, so the output ignores the patch's height offset (a dense
        sweep need not subtract each pose's height)."""
        w = self.conv1.weight
        return w - w.mean(dim=(1, 2, 3), keepdim=True) if self.zero_sum else w

    def trunk(self, patches):
        x = patches.reshape(-1, 1, 64, 32)
        x = torch.nn.functional.conv2d(x, self.conv1_weight(), self.conv1.bias,
                                       padding=self.conv1.padding)
        # ReLU after the pooling: max and ReLU commute (ReLU is monotonic), so
        # this is the same function on a quarter of the values
        x = torch.relu(self.pool(x))
        x = torch.relu(self.pool(self.conv2(x)))
        x = torch.relu(self.pool(self.conv3(x)))
        return torch.relu(self.fc(x.flatten(1)))

    def forward(self, patches, speeds_mps):
        f = self.trunk(patches)
        vn = (speeds_mps.reshape(-1, 1).to(f.dtype) - self.speed_mean) / self.speed_std
        h = torch.cat([f, vn], dim=1)
        return torch.cat([self.L(h), self.E(h), self.A(h)], dim=1)

    # -- conversion to and from the TRVW tensors ---------------------------
    def tensors(self) -> dict:
        """The TRVW tensors (float32 numpy) of this model."""
        names = W.tensor_shapes(self.arch, *self.widths)
        sd = dict(self.state_dict())
        sd["conv1.weight"] = self.conv1_weight()
        out = {k: sd[k].detach().cpu().float().contiguous().numpy() for k in names}
        if self.zero_sum:  # exactly zero-mean in float64, then rounded
            w = out["conv1.weight"].astype("float64")
            out["conv1.weight"] = (w - w.mean(axis=(1, 2, 3), keepdims=True)).astype("float32")
        return out

    def load_tensors(self, tensors: dict) -> "TravNet":
        sd = {k: torch.from_numpy(v.copy()) for k, v in tensors.items()}
        sd["speed_mean"] = self.speed_mean.clone()
        sd["speed_std"] = self.speed_std.clone()
        self.load_state_dict(sd)
        return self

    def speed_meta(self) -> dict:
        return {"arch": self.arch, "arch.fc": self.widths[0], "arch.head_fc": self.widths[1],
                "speed.mean_mps": float(self.speed_mean), "speed.std_mps": float(self.speed_std),
                "speed.min_mps": self.speed_range[0], "speed.max_mps": self.speed_range[1]}


def export(net: TravNet, path: str, meta: dict | None = None) -> None:
    """Write the model to a TRVW file (through libtrav.weights, the one writer)."""
    W.write_weights(path, net.tensors(), {**net.speed_meta(), **(meta or {})})


def load(path: str) -> TravNet:
    """A TravNet from a TRVW file (eval mode)."""
    meta, tensors = W.read_weights(path)
    net = TravNet(meta["speed.mean_mps"], meta["speed.std_mps"], meta["speed.min_mps"],
                  meta["speed.max_mps"], arch=meta.get("arch", W.ARCH),
                  fc=W.widths(meta)[0], head_fc=W.widths(meta)[1])
    net.load_tensors(tensors)
    return net.eval()
