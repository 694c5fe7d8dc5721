#!/usr/bin/env python3
"""Export a training checkpoint (last.pt of an epoch) as a TRVW file carrying
the main network's provenance: the members of a snapshot ensemble.

    scripts/export_snapshot.py MAIN.trvw CHECKPOINT.pt OUT.trvw

The network's layout comes from MAIN.trvw (same run, same architecture);
the metadata are MAIN's (sim.fingerprint, datasets, command) with the
train.* figures of the checkpoint's epoch and `train.snapshot_of` naming
MAIN.  Written to a temporary name, then renamed.
"""
import os
import sys

import torch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "python"))
from libtrav import model as M  # noqa: E402
from libtrav import weights as W  # noqa: E402


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    main_p, ck_p, out = argv
    meta, _ = W.read_weights(main_p)
    net = M.load(main_p)
    ck = torch.load(ck_p, weights_only=False, map_location="cpu")
    net.load_state_dict(ck["model"])
    net.eval()
    keep = {k: v for k, v in meta.items()
            if not k.startswith(("ensemble.", "train.val_", "train.train_", "train.best_", "train.stop_"))
            and k not in ("arch", "arch.fc", "arch.head_fc") and not k.startswith("speed.")}
    keep["train.snapshot_of"] = os.path.basename(main_p)
    keep["train.snapshot_epoch"] = int(ck.get("epoch", -1)) + 1
    tmp = out + ".tmp"
    M.export(net, tmp, keep)
    os.replace(tmp, out)
    print(f"export_snapshot: epoch {keep['train.snapshot_epoch']} of {main_p} -> {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
