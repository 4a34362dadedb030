"""The PyTorch twin against the C++ network: parity of log P, the exporter's round trip, the loss, and a
few training steps on a tiny synthetic set."""
import numpy as np
import pytest
import torch

from sptrain.data import rotation
from sptrain.export import export_model, read_safetensors
from sptrain.model import (ModelDims, StickyPillarsNet, mutual_matches, nll_loss, pose_loss, soft_kabsch,
                           tolerant_nll_loss)


def random_net(dims, seed=0):
    torch.manual_seed(seed)
    net = StickyPillarsNet(dims)
    for m in net.modules():  # non-trivial BatchNorm statistics, so that folding is exercised
        if isinstance(m, torch.nn.BatchNorm1d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5)
            m.bias.data.uniform_(-0.2, 0.2)
    with torch.no_grad():
        net.bin_score.fill_(0.7)
    return net.eval()


def torch_log_p(net, kp_a, pa, kp_b, pb, iterations):
    t = lambda x: torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))[None]
    with torch.no_grad():
        return net(t(kp_a), t(pa), t(kp_b), t(pb), iterations)[0].numpy()


@pytest.mark.parametrize("message_mlp,pointnet_pillars", [(False, False), (True, False), (False, True), (True, True)])
def test_parity_on_random_inputs(c, tmp_path, message_mlp, pointnet_pillars):
    dims = ModelDims(points_per_pillar=16, message_mlp=message_mlp, pointnet_pillars=pointnet_pillars)
    net = random_net(dims, 1)
    path = str(tmp_path / "w.safetensors")
    export_model(net, path)
    rng = np.random.default_rng(3)
    kp_a = rng.uniform(-30, 30, (120, 3)).astype(np.float32)
    kp_b = rng.uniform(-30, 30, (90, 3)).astype(np.float32)
    pa = rng.normal(0, 2, (120, 16 * 11)).astype(np.float32)
    pb = rng.normal(0, 2, (90, 16 * 11)).astype(np.float32)
    pa[1, -2 * 11:] = 0  # zero padding: a pillar of 14 points ...
    pb[2] = 0            # ... and an empty one
    ref = torch_log_p(net, kp_a, pa, kp_b, pb, 100)
    assert ref.shape == (121, 91)
    for log_domain in (True, False):
        got = c.log_assignment(path, kp_a, pa, kp_b, pb, 100, log_domain)
        assert np.abs(got - ref).max() < 1e-4


def test_parity_on_a_real_scan(c, tmp_path, shared_kitti):
    """The paper's dimensions on the C++ key-points and pillars of real KITTI scans 0 and 1."""
    net = random_net(ModelDims(), 2)
    path = str(tmp_path / "w.safetensors")
    export_model(net, path)
    fa = c.describe(c.read_bin(f"{shared_kitti}/sequences/00/velodyne/000000.bin"))
    fb = c.describe(c.read_bin(f"{shared_kitti}/sequences/00/velodyne/000001.bin"))
    assert fa["keypoints"].shape == (500, 3) and fa["pillars"].shape == (500, 128 * 11)
    ref = torch_log_p(net, fa["keypoints"], fa["pillars"], fb["keypoints"], fb["pillars"], 100)
    got = c.log_assignment(path, fa["keypoints"], fa["pillars"], fb["keypoints"], fb["pillars"], 100, True)
    assert np.abs(got - ref).max() < 1e-4


def test_export_round_trip(c, tmp_path):
    dims = ModelDims(points_per_pillar=8, feature_dim=16, heads=4, layers=2, positional_widths=[8, 16])
    net = random_net(dims, 4)
    path = str(tmp_path / "w.safetensors")
    export_model(net, path, {"trained_steps": 7})
    tensors, meta = read_safetensors(path)
    assert meta["format"] == "stickypillars" and meta["feature_dim"] == "16" and meta["trained_steps"] == "7"
    assert meta["positional_widths"] == "8,16" and float(meta["position_scale"]) == dims.position_scale
    state = {k: v for k, v in net.state_dict().items() if not k.endswith("num_batches_tracked")}
    assert set(tensors) == set(state)
    for k, v in state.items():
        expect = (v / net.pillar_scale[None, :]) if k == "pillar_encoder.linear.weight" else v
        assert np.allclose(tensors[k], expect.numpy().reshape(tensors[k].shape), rtol=1e-6, atol=0)
    # The C++ loader accepts it (every name, shape and dtype is checked there).
    kp = np.zeros((5, 3), np.float32)
    out = c.log_assignment(path, kp, np.zeros((5, 88), np.float32), kp, np.zeros((5, 88), np.float32), 10, False)
    assert out.shape == (6, 6)
    # ... and rejects the same file with a tensor missing, naming it.
    from sptrain.export import write_safetensors
    del tensors["graph.1.merge.bias"]
    write_safetensors(path, tensors, meta)
    with pytest.raises(ValueError, match="graph.1.merge.bias"):
        c.log_assignment(path, kp, np.zeros((5, 88), np.float32), kp, np.zeros((5, 88), np.float32), 10, False)


def test_sinkhorn_marginals():
    net = random_net(ModelDims(points_per_pillar=4, feature_dim=8, heads=2, layers=2, positional_widths=[8]), 5)
    kp = torch.randn(1, 30, 3) * 10
    lp = net(kp, torch.randn(1, 30, 44), kp[:, :20], torch.randn(1, 20, 44), 100)[0]
    P = lp.exp()
    assert torch.allclose(P[:-1].sum(1), torch.ones(30), atol=1e-3)
    assert torch.allclose(P[:, :-1].sum(0), torch.ones(20), atol=1e-3)
    # The dustbin row takes the m = 20 units of B, the dustbin column the n = 30 of A (SuperGlue).
    assert abs(P[-1].sum().item() - 20) < 1e-2 and abs(P[:, -1].sum().item() - 30) < 1e-2


def test_nll_loss_is_balanced():
    lp = torch.log(torch.full((4, 4), 0.5))
    lp[0, 0] = np.log(0.25)
    loss = nll_loss(lp, torch.tensor([[0, 0]]), torch.tensor([1, 2]), torch.tensor([1]))
    # 0.5 * -log 0.25 + 0.5 * mean(-log 0.5 x 3)
    assert abs(loss.item() - (0.5 * np.log(4) + 0.5 * np.log(2))) < 1e-6


def test_a_few_training_steps_reduce_the_loss():
    """A tiny model learns to match a permuted, rotated copy of a synthetic key-point set."""
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    dims = ModelDims(points_per_pillar=4, feature_dim=16, heads=4, layers=2, positional_widths=[16, 32])
    net = StickyPillarsNet(dims)
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)
    n = 40
    pairs = []
    for _ in range(4):
        kp_a = rng.uniform(-20, 20, (n, 3)).astype(np.float32)
        feat = rng.normal(0, 1, (n, 44)).astype(np.float32)
        perm = rng.permutation(n)
        R = rotation(rng.uniform(-0.1, 0.1), 0, 0).astype(np.float32)
        kp_b = kp_a[perm] @ R.T + rng.normal(0, 0.02, (n, 3)).astype(np.float32)
        fb = feat[perm] + rng.normal(0, 0.05, (n, 44)).astype(np.float32)
        matches = torch.tensor(np.stack([perm[: n - 8], np.arange(n - 8)], 1))  # 8 of B are "new"
        fb[n - 8:] = rng.normal(0, 1, (8, 44))
        kp_b[n - 8:] = rng.uniform(-20, 20, (8, 3))
        unmatched_a = torch.tensor(perm[n - 8:])
        pairs.append((torch.from_numpy(kp_a)[None], torch.from_numpy(feat)[None], torch.from_numpy(kp_b)[None],
                      torch.from_numpy(fb)[None], matches, unmatched_a, torch.arange(n - 8, n)))
    losses = []
    for step in range(60):
        kp_a, fa, kp_b, fb, m, ua, ub = pairs[step % len(pairs)]
        loss = nll_loss(net(kp_a, fa, kp_b, fb, 20)[0], m, ua, ub)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    assert np.mean(losses[-8:]) < 0.6 * np.mean(losses[:8])
    net.eval()
    kp_a, fa, kp_b, fb, m, _, _ = pairs[0]
    with torch.no_grad():
        idx, _ = mutual_matches(net(kp_a, fa, kp_b, fb, 100)[0], 0.2)
    truth = {tuple(r) for r in m.tolist()}
    assert sum(tuple(r) in truth for r in idx.tolist()) >= 0.8 * len(idx) > 0


def _pair_with_duplicates():
    """A's key-points, and B = A moved by a known pose, every second key-point of B with a near-duplicate
    0.15 m beside it (two picks along one pole): (kp_a, kp_b, T_a_b, index of each B point's true A point)."""
    rng = np.random.default_rng(5)
    kp_a = torch.from_numpy(rng.uniform(-20, 20, (30, 3))).float()
    R = torch.from_numpy(rotation(0.3, 0.02, -0.01)).float()
    t = torch.tensor([2.0, -1.0, 0.1])
    T = torch.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    # b = R^T (a - t): T maps B into A.
    base = (kp_a - t) @ R
    dup = base[::2] + torch.tensor([0.0, 0.0, 0.15]) @ R
    kp_b = torch.cat([base, dup])
    source = torch.cat([torch.arange(30), torch.arange(0, 30, 2)])
    return kp_a, kp_b, T, source


def test_tolerant_nll_rewards_mass_on_any_near_duplicate():
    kp_a, kp_b, T, source = _pair_with_duplicates()
    n, m = len(kp_a), len(kp_b)
    none = torch.tensor([], dtype=torch.int64)

    def log_p_with(partner):  # each row of A puts 0.9 on one partner column, the rest spread thin
        P = torch.full((n + 1, m + 1), 0.1 / m)
        for i, j in enumerate(partner):
            P[i, j] = 0.9
        return P.log()

    first = log_p_with(list(range(n)))  # the original points
    second = log_p_with([n + i // 2 if i % 2 == 0 else i for i in range(n)])  # the duplicates where they exist
    loss = lambda lp, r: tolerant_nll_loss(lp, kp_a, kp_b, T, r, none, none).item()
    # At 0.3 m both partners are right: the same loss whichever duplicate carries the mass.
    assert abs(loss(first, 0.3) - loss(second, 0.3)) < 1e-5
    # At 0.1 m only the original points count: mass on the duplicates is punished.
    assert loss(second, 0.1) > loss(first, 0.1) + 0.5
    # Without the duplicates every term is -log of the one partner's 0.9.
    rows_only = tolerant_nll_loss(first[:, :n + 1].contiguous(), kp_a, kp_b[:n], T, 0.3, none, none)
    assert abs(rows_only.item() - (-np.log(0.9))) < 1e-4


def test_pose_loss_is_zero_at_the_true_assignment_and_has_gradients():
    kp_a, kp_b, T, source = _pair_with_duplicates()
    n, m = len(kp_a), len(kp_b)
    logits = torch.full((n + 1, m + 1), -30.0)
    for j, i in enumerate(source.tolist()):
        if j < n:
            logits[i, j] = 0.0
    logits.requires_grad_(True)
    right = pose_loss(torch.log_softmax(logits, 1), kp_a, kp_b, T)
    assert right.item() < 1e-3
    R, t = soft_kabsch(torch.log_softmax(logits, 1).detach(), kp_a, kp_b)
    assert torch.allclose(R.float(), T[:3, :3], atol=1e-4) and torch.allclose(t.float(), T[:3, 3], atol=1e-3)
    shuffled = torch.full((n + 1, m + 1), -30.0)
    shuffled[torch.arange(n), torch.roll(torch.arange(n), 1)] = 0.0
    shuffled.requires_grad_(True)
    wrong = pose_loss(torch.log_softmax(shuffled, 1), kp_a, kp_b, T)
    assert wrong.item() > 1.0  # metres: the shuffled pairs give a pose far from the truth
    wrong.backward()
    assert torch.isfinite(shuffled.grad).all() and shuffled.grad.abs().sum() > 0
    # Fewer than three mutual partners give no pose: the loss is 0 and its gradient finite.
    few = torch.full((n + 1, m + 1), -30.0)
    few[:2, :2] = torch.eye(2) * 30
    few.requires_grad_(True)
    none = pose_loss(torch.log_softmax(few, 1), kp_a, kp_b, T)
    none.backward()
    assert none.item() == 0 and torch.isfinite(few.grad).all()
