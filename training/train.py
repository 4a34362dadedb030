#!/usr/bin/env python3
"""Trains StickyPillars on the simulated KITTI-like set; resumable; exports safetensors.

    /usr/bin/python3 training/train.py --root build/sim_kitti --out build/training --hours 1.7
    /usr/bin/python3 training/train.py --out build/training --resume      # continues from checkpoint.pt

Writes into --out: checkpoint.pt (every validation), log.jsonl (one line a step group / validation),
latest.safetensors and best.safetensors (best validation: success, then translation error), config.json.
"""
import argparse
import json
import math
import os
import random
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from sptrain import core  # noqa: E402
from sptrain.data import AugmentConfig, PairSource, gt_tensors, stack  # noqa: E402
from sptrain.export import export_model  # noqa: E402
from sptrain.metrics import pair_metrics, summarise  # noqa: E402
from sptrain.model import ModelDims, StickyPillarsNet, nll_loss  # noqa: E402


def parse():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--root", default="build/sim_kitti", help="dataset root (sequences/, poses/)")
    p.add_argument("--train", default="00,01,02,03,04,05,06")
    p.add_argument("--val", default="07,08,09,10")
    p.add_argument("--out", default="build/training")
    p.add_argument("--hours", type=float, default=1.7,
                   help="training time in all (a resumed run continues until this total)")
    p.add_argument("--steps", type=int, default=0, help="stop after this many steps in total (0: time only)")
    p.add_argument("--batch", type=int, default=2, help="pairs a step")
    p.add_argument("--lr", type=float, default=1e-3, help="peak learning rate (cosine decay to --min-lr)")
    p.add_argument("--min-lr", type=float, default=1e-4, help="the paper's rate, reached at the end")
    p.add_argument("--sinkhorn-iterations", type=int, default=20, help="while training (inference: 100)")
    p.add_argument("--min-delta", type=int, default=1)
    p.add_argument("--max-delta", type=int, default=10)
    p.add_argument("--val-every", type=float, default=600, help="seconds between validations")
    p.add_argument("--val-pairs", type=int, default=40)
    p.add_argument("--val-min-confidence", type=float, default=0.1,
                   help="matches kept at P >= this in validation (the matcher's default, matcher_config.hpp)")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--config", default="", help="matcher YAML (key-points, pillars); default: built-in")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--pointnet-pillars", action="store_true",
                   help="pillar encoder shared over a pillar's points + max-pool (metadata pointnet_pillars = 1)")
    p.add_argument("--message-mlp", action="store_true",
                   help="SuperGlue's message MLP in every graph layer (metadata message_mlp = 1)")
    p.add_argument("--init", default="",
                   help="start from the model of this checkpoint.pt (fine-tuning: fresh optimiser and schedule)")
    p.add_argument("--max-yaw-deg", type=float, default=AugmentConfig.max_yaw_deg,
                   help="random yaw of the whole pair (the sensor frame's orientation), up to +-this")
    p.add_argument("--max-relative-yaw-deg", type=float, default=AugmentConfig.max_relative_yaw_deg,
                   help="extra random yaw of each scan, up to +-this")
    p.add_argument("--no-augment", action="store_true")
    return p.parse_args()


def validation_set(src, count, seed=0):
    rng = random.Random(seed)
    pairs = []
    for k in range(count):
        delta = src.min_delta + k % (src.max_delta - src.min_delta + 1)
        seq = k % len(src.seqs)
        i = rng.randrange(len(src.seqs[seq]) - delta)
        pairs.append(src.pair(seq, i, delta))
    return pairs


@torch.no_grad()
def validate(net, c, pairs, device, min_confidence, iterations=100):
    net.eval()
    rows = []
    for p in pairs:
        kp_a, pa, kp_b, pb = (t.to(device) for t in stack([p]))
        log_p = net(kp_a, pa, kp_b, pb, iterations)[0].cpu()
        rows.append(pair_metrics(c, log_p, p, min_confidence))
    net.train()
    return summarise(rows)


def load_model(net, state, path):
    """A checkpoint of another network (other --message-mlp / --pointnet-pillars) is named, not a traceback."""
    try:
        net.load_state_dict(state)
    except RuntimeError as e:
        raise SystemExit(f"{path}: not a checkpoint of this network ({net.dims.metadata()}): "
                         f"{str(e).splitlines()[0]}")


def main():
    a = parse()
    torch.set_num_threads(a.threads)
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    os.makedirs(a.out, exist_ok=True)
    c = core()
    dims = ModelDims(message_mlp=a.message_mlp, pointnet_pillars=a.pointnet_pillars)
    train = PairSource(a.root, a.train.split(","), a.min_delta, a.max_delta, dims.points_per_pillar, a.config)
    val = PairSource(a.root, a.val.split(","), a.min_delta, a.max_delta, dims.points_per_pillar, a.config)
    net = StickyPillarsNet(dims).to(device)
    opt = torch.optim.Adam(net.parameters(), lr=a.lr)
    state = {"step": 0, "elapsed": 0.0, "best": None, "rng": random.Random(a.seed).getstate()}
    ckpt = os.path.join(a.out, "checkpoint.pt")
    if a.resume and os.path.exists(ckpt):
        saved = torch.load(ckpt, map_location=device)
        load_model(net, saved["model"], ckpt)
        opt.load_state_dict(saved["optimizer"])
        state = saved["state"]
        print(f"resumed at step {state['step']} ({state['elapsed'] / 3600:.2f} h trained)", file=sys.stderr)
    elif a.resume:
        print(f"no checkpoint at {ckpt}: starting fresh", file=sys.stderr)
    if a.init and not (a.resume and os.path.exists(ckpt)):
        if not os.path.exists(a.init):
            raise SystemExit(f"--init {a.init}: no such checkpoint")
        load_model(net, torch.load(a.init, map_location=device)["model"], a.init)
        print(f"initialised from {a.init}", file=sys.stderr)
    augment = AugmentConfig(max_yaw_deg=a.max_yaw_deg, max_relative_yaw_deg=a.max_relative_yaw_deg)
    with open(os.path.join(a.out, "config.json"), "w") as f:
        json.dump({**vars(a), "dims": dims.metadata(), "augment": vars(augment)}, f, indent=1)
    rng = random.Random()
    rng.setstate(state["rng"])
    aug = None if a.no_augment else augment
    print(f"validation set: {a.val_pairs} pairs of {a.val}", file=sys.stderr)
    val_pairs = validation_set(val, a.val_pairs)
    log = open(os.path.join(a.out, "log.jsonl"), "a")

    def save(summary):
        key = lambda v: (v["success"], -v["trans_err_m"] if math.isfinite(v["trans_err_m"]) else -1e9)
        better = state["best"] is None or key(summary) > key(state["best"])
        meta = {"trained_steps": state["step"], "trained_hours": f"{state['elapsed'] / 3600:.3f}"}
        export_model(net.cpu(), os.path.join(a.out, "latest.safetensors"), meta)
        if better:
            state["best"] = {**summary, "step": state["step"]}
            export_model(net, os.path.join(a.out, "best.safetensors"), meta)
        net.to(device)
        state["rng"] = rng.getstate()
        torch.save({"model": net.state_dict(), "optimizer": opt.state_dict(), "state": state}, ckpt + ".tmp")
        os.replace(ckpt + ".tmp", ckpt)

    start = time.time()
    elapsed0 = state["elapsed"]
    last_val = time.time()
    window, window_start = [], time.time()
    budget = a.hours * 3600 - elapsed0  # this run's share of the total
    while True:
        run_time = time.time() - start
        if run_time >= budget or (a.steps and state["step"] >= a.steps):
            break
        frac = min(1.0, (elapsed0 + run_time) / (a.hours * 3600))
        for g in opt.param_groups:
            g["lr"] = a.min_lr + 0.5 * (a.lr - a.min_lr) * (1 + math.cos(math.pi * frac))
        pairs = [train.random_pair(rng, aug) for _ in range(a.batch)]
        kp_a, pa, kp_b, pb = (t.to(device) for t in stack(pairs))
        log_p = net(kp_a, pa, kp_b, pb, a.sinkhorn_iterations)
        loss = sum(nll_loss(log_p[k], *(g.to(device) for g in gt_tensors(p))) for k, p in enumerate(pairs)) / len(pairs)
        opt.zero_grad()
        loss.backward()
        opt.step()
        state["step"] += 1
        state["elapsed"] = elapsed0 + time.time() - start
        window.append(loss.item())
        if state["step"] % 20 == 0:
            rate = (time.time() - window_start) / max(1, len(window))
            log.write(json.dumps({"step": state["step"], "hours": state["elapsed"] / 3600,
                                  "loss": float(np.mean(window))}) + "\n")
            log.flush()
            eta = max(0, budget - (time.time() - start))
            print(f"\rstep {state['step']:6d}  loss {np.mean(window):.4f}  {rate:.2f} s/step  "
                  f"left {eta / 60:5.1f} min", end="", file=sys.stderr, flush=True)
            window, window_start = [], time.time()
        if time.time() - last_val >= a.val_every:
            s = validate(net, c, val_pairs, device, a.val_min_confidence)
            log.write(json.dumps({"step": state["step"], "hours": state["elapsed"] / 3600, "validation": s}) + "\n")
            log.flush()
            print(f"\nvalidation at step {state['step']}: " + json.dumps(s), file=sys.stderr, flush=True)
            save(s)
            last_val = time.time()
    s = validate(net, c, val_pairs, device, a.val_min_confidence)
    log.write(json.dumps({"step": state["step"], "hours": state["elapsed"] / 3600, "validation": s, "final": True}) + "\n")
    log.flush()
    print(f"\nfinal validation at step {state['step']}: " + json.dumps(s), file=sys.stderr)
    save(s)


if __name__ == "__main__":
    main()
