#!/usr/bin/env python3
"""Trains StickyPillars on sequences with ground truth; resumable; exports safetensors.

    /usr/bin/python3 training/train.py --root build/sim_kitti --out build/training --hours 1.7
    /usr/bin/python3 training/train.py --out build/training --resume      # continues from checkpoint.pt
    torchrun --nproc_per_node 2 training/train.py ...                     # data-parallel (gloo / NCCL)
    /usr/bin/python3 training/train.py --processes 2 ...                  # the same, launched by itself

Data-parallel under torchrun: every process draws its own pairs (--batch a process), gradients are averaged
(DistributedDataParallel), process 0 validates, logs and writes the checkpoint; the same script runs on
CPU (gloo) and GPUs (NCCL, one a process). --processes N starts the N local workers itself with torchrun's
environment (RANK, WORLD_SIZE, ...): Debian 12's torchrun fails before starting any worker (torch 1.13
under Python 3.11, whose enums break its --redirects parsing).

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
from sptrain.data import AugmentConfig, PairingConfig, PairSource, gt_tensors, pair_loader, stack  # noqa: E402
from sptrain.export import export_model, load_into, read_safetensors  # noqa: E402
from sptrain.metrics import by_displacement, pair_metrics, summarise  # noqa: E402
from sptrain.model import ModelDims, StickyPillarsNet, nll_loss, pose_loss, tolerant_nll_loss  # noqa: E402


def parse():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--root", default="build/sim_kitti", help="dataset root (sequences/, poses/)")
    p.add_argument("--train", default="00,01,02,03,04,05,06", help="sequences: a list, ranges allowed (20-43)")
    p.add_argument("--val", default="07,08,09,10", help="validation sequences (hold out whole worlds)")
    p.add_argument("--out", default="build/training")
    p.add_argument("--hours", type=float, default=1.7,
                   help="training time in all (a resumed run continues until this total)")
    p.add_argument("--steps", type=int, default=0, help="stop after this many steps in total (0: time only)")
    p.add_argument("--batch", type=int, default=2, help="pairs a step")
    p.add_argument("--lr", type=float, default=1e-3, help="peak learning rate (cosine decay to --min-lr)")
    p.add_argument("--min-lr", type=float, default=1e-4, help="the paper's rate, reached at the end")
    p.add_argument("--sinkhorn-iterations", type=int, default=20, help="while training (inference: 100)")
    p.add_argument("--pairing", choices=("delta", "displacement"), default=PairingConfig.mode,
                   help="draw pairs by frame delta or by the distance between the scans (data.PairingConfig)")
    p.add_argument("--min-delta", type=int, default=PairingConfig.min_delta)
    p.add_argument("--max-delta", type=int, default=PairingConfig.max_delta)
    p.add_argument("--min-displacement", type=float, default=PairingConfig.min_displacement_m, help="m")
    p.add_argument("--max-displacement", type=float, default=PairingConfig.max_displacement_m, help="m")
    p.add_argument("--max-turn-deg", type=float, default=PairingConfig.max_turn_deg,
                   help="displacement pairing: largest heading change between the two scans")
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
                   help="start from the model of this checkpoint.pt or weight file (.safetensors, e.g. the "
                        "shipped models/stickypillars.safetensors): fine-tuning, fresh optimiser and schedule")
    p.add_argument("--label-radius", type=float, default=0.0,
                   help="m; > 0: a key-point is rewarded for its probability on any partner within this radius of "
                        "its true position (model.tolerant_nll_loss) instead of the paper's one mutual-nearest "
                        "label; 0: the paper's labels")
    p.add_argument("--pose-loss-weight", type=float, default=0.0,
                   help="> 0: add this times the pose error of the soft assignment's weighted SVD "
                        "(model.pose_loss) to the NLL")
    p.add_argument("--max-yaw-deg", type=float, default=AugmentConfig.max_yaw_deg,
                   help="random yaw of the whole pair (the sensor frame's orientation), up to +-this")
    p.add_argument("--max-relative-yaw-deg", type=float, default=AugmentConfig.max_relative_yaw_deg,
                   help="extra random yaw of each scan, up to +-this")
    p.add_argument("--no-augment", action="store_true")
    p.add_argument("--loader-workers", type=int, default=0,
                   help="background processes drawing training pairs (0: drawn in the training loop); on a GPU "
                        "the C++ features of the pairs are the bottleneck")
    p.add_argument("--processes", type=int, default=1,
                   help="data-parallel processes on this machine, started by this script (torchrun sets its own)")
    p.add_argument("--port", type=int, default=29511, help="with --processes: the local rendezvous port")
    p.add_argument("--profile-steps", type=int, default=0,
                   help="run this many steps under torch.profiler, print the costliest operators, exit")
    a = p.parse_args()
    for flag in ("label_radius", "pose_loss_weight"):
        if getattr(a, flag) < 0:
            p.error(f"--{flag.replace('_', '-')} must be >= 0, not {getattr(a, flag)}")
    return a


def sequence_list(text):
    """'00,02,20-23' -> ['00', '02', '20', '21', '22', '23'] (a range keeps its first bound's width)."""
    out = []
    for tok in (t.strip() for t in text.split(",") if t.strip()):
        if "-" in tok:
            lo, hi = tok.split("-", 1)
            if not (lo.isdigit() and hi.isdigit()) or int(hi) < int(lo):
                raise SystemExit(f"sequence range '{tok}': expected FIRST-LAST with FIRST <= LAST")
            out += [str(k).zfill(len(lo)) for k in range(int(lo), int(hi) + 1)]
        else:
            out.append(tok)
    return out


def pairing(a):
    try:
        return PairingConfig(a.pairing, a.min_delta, a.max_delta, a.min_displacement, a.max_displacement,
                             a.max_turn_deg)
    except ValueError as e:
        raise SystemExit(str(e))


def validation_set(src, count, seed=0, bin_width=2.0):
    """Fixed pairs spread evenly over the deltas, or over displacement bins of bin_width metres (the
    benchmark's bins), cycling through the sequences."""
    rng = random.Random(seed)
    pc = src.pairing
    bins = max(1, math.ceil((pc.max_displacement_m - pc.min_displacement_m) / bin_width))
    pairs = []
    for k in range(count):
        seq = k % len(src.seqs)
        if pc.mode == "delta":
            delta = pc.min_delta + k % (pc.max_delta - pc.min_delta + 1)
            i = rng.randrange(len(src.seqs[seq]) - delta)
            pairs.append(src.pair(seq, i, delta))
            continue
        lo = pc.min_displacement_m + (k % bins) * bin_width
        hi = min(pc.max_displacement_m, lo + bin_width)
        for _ in range(200):
            drawn = src.draw(rng, seq, rng.uniform(lo, hi))
            if drawn is not None:
                break
        else:
            raise SystemExit(f"validation: no pair {lo:g}-{hi:g} m apart in sequence {src.names[seq]}")
        _, i, j = drawn
        pairs.append(src.pair(seq, i, j - i))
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
    out = summarise(rows)
    if any("displacement_m" in r for r in rows):
        out["by_displacement"] = by_displacement(rows)
    return out


class Distributed:
    """torchrun's environment (RANK, WORLD_SIZE, LOCAL_RANK), or a single process without it."""

    def __init__(self):
        self.rank = int(os.environ.get("RANK", 0))
        self.world = int(os.environ.get("WORLD_SIZE", 1))
        local = int(os.environ.get("LOCAL_RANK", 0))
        cuda = torch.cuda.is_available()
        self.device = torch.device(f"cuda:{local}" if cuda else "cpu")
        if cuda:
            torch.cuda.set_device(self.device)
        if self.world > 1:
            torch.distributed.init_process_group("nccl" if cuda else "gloo")

    @property
    def main(self):
        return self.rank == 0

    def agree(self, values):
        """Process 0's values (floats) for every process: stop and validation decisions and the learning
        rate follow one clock, so that no process waits for a gradient the others never send."""
        if self.world == 1:
            return values
        t = torch.tensor(values, dtype=torch.float64)
        torch.distributed.broadcast(t, 0)
        return t.tolist()

    def barrier(self):
        if self.world > 1:
            torch.distributed.barrier()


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
    dist = Distributed()
    device = dist.device
    os.makedirs(a.out, exist_ok=True)
    c = core()
    dims = ModelDims(message_mlp=a.message_mlp, pointnet_pillars=a.pointnet_pillars)
    pc = pairing(a)
    train_args = {"root": a.root, "sequences": sequence_list(a.train), "points_per_pillar": dims.points_per_pillar,
                  "config": a.config, "pairing": pc}
    train = PairSource(**train_args)
    val = PairSource(a.root, sequence_list(a.val), points_per_pillar=dims.points_per_pillar, config=a.config,
                     pairing=pc)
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
        if a.init.endswith(".safetensors"):
            check_weights_match(net, a.init)
            load_into(net, a.init)
        else:
            load_model(net, torch.load(a.init, map_location=device)["model"], a.init)
        print(f"initialised from {a.init}", file=sys.stderr)
    augment = AugmentConfig(max_yaw_deg=a.max_yaw_deg, max_relative_yaw_deg=a.max_relative_yaw_deg)
    with open(os.path.join(a.out, "config.json"), "w") as f:
        json.dump({**vars(a), "dims": dims.metadata(), "augment": vars(augment)}, f, indent=1)
    rng = random.Random()
    rng.setstate(state["rng"])
    if dist.rank:  # every process its own pairs
        rng.seed(f"{a.seed}:{dist.rank}:{state['step']}")
    aug = None if a.no_augment else augment
    if a.loader_workers > 0:  # pairs from background processes instead of the loop's own draws
        stream = pair_loader(train_args, f"{a.seed}:{dist.rank}:{state['step']}", aug, a.loader_workers)
        draw = lambda: next(stream)  # noqa: E731
    else:
        draw = lambda: train.random_pair(rng, aug)  # noqa: E731
    model = net
    if dist.world > 1:
        model = torch.nn.parallel.DistributedDataParallel(net, device_ids=[device.index] if device.type == "cuda" else None)
    if a.profile_steps:
        return profile(a, model, draw, device, dist)
    if dist.main:
        print(f"validation set: {a.val_pairs} pairs of {a.val} ({pc.mode} pairing)", file=sys.stderr)
    val_pairs = validation_set(val, a.val_pairs) if dist.main else []
    log = open(os.path.join(a.out, "log.jsonl"), "a") if dist.main else open(os.devnull, "w")

    def save(summary):
        if not dist.main:
            return
        key = lambda v: (v["success"], -v["trans_err_m"] if math.isfinite(v["trans_err_m"]) else -1e9)
        better = state["best"] is None or key(summary) > key(state["best"])
        # keypoint_selector: the C++ matcher's "auto" selects what the weights were trained on.
        meta = {"trained_steps": state["step"], "trained_hours": f"{state['elapsed'] / 3600:.3f}",
                "keypoint_selector": c.keypoint_selector(a.config), "loss": loss_name(a)}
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
        stop, frac, validate_now = dist.agree([
            float(run_time >= budget or bool(a.steps and state["step"] >= a.steps)),
            min(1.0, (elapsed0 + run_time) / (a.hours * 3600)),
            float(time.time() - last_val >= a.val_every)])
        if stop:
            break
        for g in opt.param_groups:
            g["lr"] = a.min_lr + 0.5 * (a.lr - a.min_lr) * (1 + math.cos(math.pi * frac))
        loss = train_step(a, model, opt, draw, device)
        state["step"] += 1
        state["elapsed"] = elapsed0 + time.time() - start
        window.append(loss.item())
        if state["step"] % 20 == 0:
            rate = (time.time() - window_start) / max(1, len(window))
            pairs_per_s = a.batch * dist.world / rate
            log.write(json.dumps({"step": state["step"], "hours": state["elapsed"] / 3600,
                                  "loss": float(np.mean(window)), "pairs_per_s": pairs_per_s,
                                  "processes": dist.world}) + "\n")
            log.flush()
            eta = max(0, budget - (time.time() - start))
            if dist.main:
                print(f"\rstep {state['step']:6d}  loss {np.mean(window):.4f}  {rate:.2f} s/step  "
                      f"{pairs_per_s:.2f} pairs/s  left {eta / 60:5.1f} min", end="", file=sys.stderr, flush=True)
            window, window_start = [], time.time()
        if validate_now:
            if dist.main:
                s = validate(net, c, val_pairs, device, a.val_min_confidence)
                log.write(json.dumps({"step": state["step"], "hours": state["elapsed"] / 3600, "validation": s}) + "\n")
                log.flush()
                print(f"\nvalidation at step {state['step']}: " + json.dumps(s), file=sys.stderr, flush=True)
                save(s)
            dist.barrier()
            last_val = time.time()
    if dist.main:
        s = validate(net, c, val_pairs, device, a.val_min_confidence)
        log.write(json.dumps({"step": state["step"], "hours": state["elapsed"] / 3600, "validation": s,
                              "final": True}) + "\n")
        log.flush()
        print(f"\nfinal validation at step {state['step']}: " + json.dumps(s), file=sys.stderr)
        save(s)
    dist.barrier()


def train_step(a, model, opt, draw, device):
    """One optimiser step on --batch pairs of this process from draw() (gradients averaged over processes
    by DistributedDataParallel); returns the loss."""
    pairs = [draw() for _ in range(a.batch)]
    kp_a, pa, kp_b, pb = (t.to(device) for t in stack(pairs))
    log_p = model(kp_a, pa, kp_b, pb, a.sinkhorn_iterations)
    loss = sum(pair_loss(a, log_p[k], p, device) for k, p in enumerate(pairs)) / len(pairs)
    opt.zero_grad()
    loss.backward()
    opt.step()
    return loss


def pair_loss(a, log_p, p, device):
    """The loss of one pair: the paper's balanced NLL, or its near-duplicate tolerant form (--label-radius),
    plus the weighted-SVD pose loss (--pose-loss-weight)."""
    matches, unmatched_a, unmatched_b = (g.to(device) for g in gt_tensors(p))
    if a.label_radius > 0 or a.pose_loss_weight > 0:  # both need the key-points and the true pose
        kp_a, kp_b, T_a_b = (torch.as_tensor(np.asarray(p[k]), dtype=torch.float32, device=device)
                             for k in ("kp_a", "kp_b", "T_a_b"))
    if a.label_radius > 0:
        loss = tolerant_nll_loss(log_p, kp_a, kp_b, T_a_b, a.label_radius, unmatched_a, unmatched_b)
    else:
        loss = nll_loss(log_p, matches, unmatched_a, unmatched_b)
    if a.pose_loss_weight > 0:
        loss = loss + a.pose_loss_weight * pose_loss(log_p, kp_a, kp_b, T_a_b)
    return loss


def loss_name(a):
    """The loss as the weight file's metadata names it (the C++ matcher ignores it)."""
    name = f"tolerant_nll r={a.label_radius:g} m" if a.label_radius > 0 else "nll"
    return name + (f" + {a.pose_loss_weight:g} pose" if a.pose_loss_weight > 0 else "")


def check_weights_match(net, path):
    """A weight file of other dimensions or options is named, not a traceback."""
    _, meta = read_safetensors(path)
    want = net.dims.metadata()
    differ = {k: (meta.get(k), v) for k, v in want.items() if k in meta and str(meta[k]) != str(v)}
    if differ:
        raise SystemExit(f"--init {path}: not weights of this network: " +
                         ", ".join(f"{k} is {got}, this run {v}" for k, (got, v) in differ.items()))


def profile(a, model, draw, device, dist):
    """--profile-steps: where a training step's time goes (pair drawing in C++ included), by operator."""
    from torch.profiler import ProfilerActivity, profile as torch_profile, record_function
    opt = torch.optim.Adam(model.parameters(), lr=a.lr)
    train_step(a, model, opt, draw, device)  # warm-up
    activities = [ProfilerActivity.CPU] + ([ProfilerActivity.CUDA] if device.type == "cuda" else [])
    t0 = time.time()
    with torch_profile(activities=activities) as prof:
        for _ in range(a.profile_steps):
            with record_function("train_step"):
                train_step(a, model, opt, draw, device)
    seconds = (time.time() - t0) / a.profile_steps
    if dist.main:
        print(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=15))
        print(f"{seconds:.3f} s a step, {a.batch * dist.world / seconds:.2f} pairs/s "
              f"({dist.world} process(es), batch {a.batch} each, {a.threads} thread(s))")
    dist.barrier()


def worker(rank, world, port):
    """One of --processes N local workers: torchrun's environment, then the ordinary entry point."""
    os.environ.update({"RANK": str(rank), "LOCAL_RANK": str(rank), "WORLD_SIZE": str(world),
                       "LOCAL_WORLD_SIZE": str(world), "MASTER_ADDR": "127.0.0.1", "MASTER_PORT": str(port)})
    main()


if __name__ == "__main__":
    args = parse()
    if args.processes > 1 and "WORLD_SIZE" not in os.environ:
        torch.multiprocessing.spawn(worker, args=(args.processes, args.port), nprocs=args.processes)
    else:
        main()
