"""The StickyPillars network in PyTorch, name for name the C++ model (matcher/model.hpp):

    f'  = ReLU(BN(W_f f))                    pillar encoder, D = z * 11 -> D'        (paper Eq. 4)
    pi' = MLP_pi(pi / position_scale)         3 -> 32, 64, 128, 256 -> D'             (Eq. 5)
    n0  = pi' + f'                                                                    (Eq. 6)
    l = 0..5: even self, odd cross attention, n <- n + W_0[head_1 || .. || head_h]    (Eq. 8-11)
    m   = W_m n;  S = m_A^T m_B / sqrt(D')                                            (Eq. 12-13)
    log P = Sinkhorn(S, dustbin a), log domain                                        (Eq. 14)

Two options, each a metadata flag of the weight file that the C++ model reads too: message_mlp (SuperGlue's
update MLP in every graph layer) and pointnet_pillars (the pillar encoder on every point, then the maximum
over the pillar, instead of one layer over the flattened stack of Eq. 4).

Heads are SuperGlue's interleaved split (head j owns channels j, j + h, ...), logits / sqrt(D'/h). The
parameter names are the safetensors names the C++ loader expects (export.py writes them).
"""
import math
from dataclasses import dataclass, field
from typing import List

import torch
from torch import nn


@dataclass
class ModelDims:
    points_per_pillar: int = 128       # z
    point_features: int = 11           # matcher/pillars.hpp
    feature_dim: int = 32              # D'
    positional_widths: List[int] = field(default_factory=lambda: [32, 64, 128, 256])
    layers: int = 6                    # l_max
    heads: int = 8                     # h
    bn_eps: float = 1e-5
    position_scale: float = 20.0       # key-point coordinates (m) / this before the positional MLP
    message_mlp: bool = False          # SuperGlue's update MLP([2D', 2D', D']) on [n, message] (see Attention)
    pointnet_pillars: bool = False     # pillar encoder shared over the points + max-pool instead of Eq. 4

    def metadata(self):
        return {"format": "stickypillars", "points_per_pillar": str(self.points_per_pillar),
                "point_features": str(self.point_features), "feature_dim": str(self.feature_dim),
                "positional_widths": ",".join(str(w) for w in self.positional_widths),
                "layers": str(self.layers), "heads": str(self.heads), "bn_eps": repr(self.bn_eps),
                "position_scale": repr(self.position_scale), "message_mlp": str(int(self.message_mlp)),
                "pointnet_pillars": str(int(self.pointnet_pillars))}


class LinearBN(nn.Module):
    """Shared linear layer + BatchNorm over the channel axis (+ ReLU in forward); BN folds at C++ load."""

    def __init__(self, inp, out, eps):
        super().__init__()
        self.linear = nn.Linear(inp, out)
        self.bn = nn.BatchNorm1d(out, eps=eps)

    def forward(self, x):  # x: (B, n, inp)
        y = self.linear(x)
        return torch.relu(self.bn(y.flatten(0, 1)).view_as(y))


class Bare(nn.Module):
    """The last layer of an MLP: linear only (named `<i>.linear` like the others)."""

    def __init__(self, inp, out):
        super().__init__()
        self.linear = nn.Linear(inp, out)

    def forward(self, x):
        return self.linear(x)


class Attention(nn.Module):
    """One graph layer. The paper's update is the attention output itself, n <- n + W_0[heads] (Eq. 8, 10);
    with message_mlp (SuperGlue's) it is n <- n + MLP([n || W_0[heads]]), 2D' -> 2D' (BN, ReLU) -> D'."""

    def __init__(self, dim, heads, message_mlp=False, eps=1e-5):
        super().__init__()
        self.heads = heads
        self.query, self.key, self.value, self.merge = (nn.Linear(dim, dim) for _ in range(4))
        self.mlp = None
        if message_mlp:
            self.mlp = nn.ModuleList([LinearBN(2 * dim, 2 * dim, eps), Bare(2 * dim, dim)])
            nn.init.constant_(self.mlp[1].linear.bias, 0.0)  # SuperGlue: the update starts near zero

    def forward(self, x, source):  # (B, n, F), (B, m, F) -> the residual delta (B, n, F)
        B, n, F = x.shape
        h, d = self.heads, F // self.heads

        def split(t):  # channel c * h + j -> head j, offset c
            return t.view(B, t.shape[1], d, h).permute(0, 3, 1, 2)  # (B, h, n, d)

        q, k, v = split(self.query(x)), split(self.key(source)), split(self.value(source))
        # 1 / sqrt(d) applied to q (n x d values) rather than to the n x m logits: the same function, and
        # on a CPU the division over the logits was a sixth of a training step.
        a = torch.softmax((q / math.sqrt(d)) @ k.transpose(-1, -2), dim=-1)
        heads = (a @ v).permute(0, 2, 3, 1).reshape(B, n, F)  # back to channel c * h + j
        message = self.merge(heads)
        if self.mlp is None:
            return message
        return self.mlp[1](self.mlp[0](torch.cat([x, message], -1)))


def log_sinkhorn(scores, bin_score, iterations):
    """SuperGlue's log-domain optimal transport with a dustbin row and column (matcher/sinkhorn.hpp)."""
    B, n, m = scores.shape
    bins_col = bin_score.expand(B, n, 1)
    bins_row = bin_score.expand(B, 1, m + 1)
    Z = torch.cat([torch.cat([scores, bins_col], -1), bins_row], 1)
    norm = -math.log(n + m)
    log_mu = torch.cat([torch.full((n,), norm), torch.tensor([math.log(m) + norm])]).to(scores)
    log_nu = torch.cat([torch.full((m,), norm), torch.tensor([math.log(n) + norm])]).to(scores)
    u = torch.zeros(B, n + 1, dtype=scores.dtype)
    v = torch.zeros(B, m + 1, dtype=scores.dtype)
    for _ in range(iterations):
        u = log_mu - torch.logsumexp(Z + v.unsqueeze(1), dim=2)
        v = log_nu - torch.logsumexp(Z + u.unsqueeze(2), dim=1)
    return Z + u.unsqueeze(2) + v.unsqueeze(1) - norm


# Typical magnitudes of the 11 pillar features (matcher/pillars.hpp): x, y, z [m], intensity, offset to the
# pillar's centre (x, y, z), range [m], offset to the key-point (x, y, z). Training divides the input by
# them, so that the local shape (offsets of ~0.3 m) is not drowned by the absolute coordinates (~10 m) at
# the first layer; the exporter folds the division into that layer's weights, so the C++ model and the
# weight format are unchanged.
PILLAR_FEATURE_SCALE = [10.0, 10.0, 10.0, 0.3, 0.3, 0.3, 1.0, 10.0, 0.3, 0.3, 1.0]


class StickyPillarsNet(nn.Module):
    def __init__(self, dims: ModelDims = ModelDims()):
        super().__init__()
        self.dims = dims
        F, eps = dims.feature_dim, dims.bn_eps
        scale = torch.tensor(PILLAR_FEATURE_SCALE[: dims.point_features]).repeat(dims.points_per_pillar)
        self.register_buffer("pillar_scale", scale, persistent=False)
        pillar_in = dims.point_features if dims.pointnet_pillars else dims.points_per_pillar * dims.point_features
        self.pillar_encoder = LinearBN(pillar_in, F, eps)
        widths = [3] + list(dims.positional_widths)
        self.positional_encoder = nn.ModuleList(
            [LinearBN(widths[i], widths[i + 1], eps) for i in range(len(widths) - 1)] + [Bare(widths[-1], F)])
        self.graph = nn.ModuleList([Attention(F, dims.heads, dims.message_mlp, eps) for _ in range(dims.layers)])
        self.final_projection = nn.Linear(F, F)
        self.bin_score = nn.Parameter(torch.tensor(1.0))

    def encode(self, kp, pillars):  # (B, n, 3), (B, n, D) -> (B, n, F)
        p = kp / self.dims.position_scale
        for layer in self.positional_encoder:
            p = layer(p)
        f = pillars / self.pillar_scale
        if not self.dims.pointnet_pillars:
            return self.pillar_encoder(f) + p
        B, n = f.shape[:2]
        pts = f.view(B, n * self.dims.points_per_pillar, self.dims.point_features)
        real = (pillars.view_as(pts) != 0).any(-1, keepdim=True)  # zero padding is no point
        h = self.pillar_encoder(pts) * real  # ReLU output >= 0: padding contributes 0 to the max
        return h.view(B, n, self.dims.points_per_pillar, -1).amax(2) + p

    def scores(self, kp_a, pillars_a, kp_b, pillars_b):
        a, b = self.encode(kp_a, pillars_a), self.encode(kp_b, pillars_b)
        for l, layer in enumerate(self.graph):
            cross = l % 2 == 1  # Eq. 9
            da = layer(a, b if cross else a)
            db = layer(b, a if cross else b)
            a, b = a + da, b + db  # both from the previous states
        ma, mb = self.final_projection(a), self.final_projection(b)
        return ma @ mb.transpose(1, 2) / math.sqrt(self.dims.feature_dim)

    def forward(self, kp_a, pillars_a, kp_b, pillars_b, iterations=100):
        """log P: (B, n+1, m+1), dustbins last."""
        return log_sinkhorn(self.scores(kp_a, pillars_a, kp_b, pillars_b), self.bin_score, iterations)


def nll_loss(log_p, matches, unmatched_a, unmatched_b):
    """Balanced negative log-likelihood (one pair): 0.5 * mean over ground-truth matches of -log P_ij +
    0.5 * mean over unmatched key-points of -log P_(i, dustbin) / -log P_(dustbin, j).

    Balanced rather than the paper's plain sum: a pair has ~100-180 matches but ~150-200 unmatched points
    and, at larger deltas, the dustbin terms would dominate the plain sum and teach "match nothing"."""
    match_nll = -log_p[matches[:, 0], matches[:, 1]] if len(matches) else None
    return balanced(log_p, match_nll, unmatched_a, unmatched_b)


def balanced(log_p, match_nll, unmatched_a, unmatched_b):
    """0.5 * mean of the match terms (None: none) + 0.5 * mean of the dustbin terms of the unmatched
    key-points; either half alone when the other is empty, 0 (with a gradient) when both are."""
    n, m = log_p.shape[0] - 1, log_p.shape[1] - 1
    terms = [] if match_nll is None else [match_nll.mean()]
    dust = []
    if len(unmatched_a):
        dust.append(-log_p[unmatched_a, m])
    if len(unmatched_b):
        dust.append(-log_p[n, unmatched_b])
    if dust:
        terms.append(torch.cat(dust).mean())
    if not terms:
        return log_p.sum() * 0
    return sum(terms) / len(terms)


def tolerant_nll_loss(log_p, kp_a, kp_b, T_a_b, radius, unmatched_a, unmatched_b):
    """The balanced NLL with labels that tolerate near-duplicate key-points (one pair): a key-point of A
    whose true position in B has key-points of B within `radius` is rewarded for the probability mass it
    puts on any of them, -log sum_{j : d_ij < radius} P_ij, and likewise for B's key-points; the dustbin
    terms are nll_loss's (no key-point of the other scan within the unmatched distance).

    Why: structure key-points 0.1-0.3 m apart along one pole or edge make the paper's mutual-nearest
    labels at 0.1 m ambiguous (models/README.md); any of those partners moves the SVD pose by less than the
    radius, so the network need not guess which one the labeller picked."""
    n, m = log_p.shape[0] - 1, log_p.shape[1] - 1
    T = T_a_b.to(kp_b)
    b_in_a = kp_b @ T[:3, :3].T + T[:3, 3]
    near = torch.cdist(kp_a, b_in_a) < radius  # (n, m)
    inner = log_p[:n, :m].masked_fill(~near, float("-inf"))
    rows, cols = near.any(1), near.any(0)
    mass = None
    if rows.any() or cols.any():
        mass = -torch.cat([torch.logsumexp(inner[rows], 1), torch.logsumexp(inner[:, cols], 0)])
    return balanced(log_p, mass, unmatched_a, unmatched_b)


def soft_kabsch(log_p, kp_a, kp_b):
    """The pose (R, t) mapping B into A from the assignment (one pair), as the C++ matcher computes it but
    differentiable: the mutual best partners of the inner block (matcher/matches.hpp, without its
    threshold) weighted by their probability P_ij in the weighted Kabsch / Umeyama SVD
    (matcher/rigid_fit.hpp). Gradients reach the weights: confident wrong partners that pull the pose
    away are pushed down, right ones up. float64, so that the SVD's gradient stays finite. None with fewer
    than three mutual partners: no pose (and an SVD without a finite gradient)."""
    n, m = log_p.shape[0] - 1, log_p.shape[1] - 1
    inner = log_p[:n, :m]
    best_b, best_a = inner.argmax(1), inner.argmax(0)
    i = torch.nonzero(best_a[best_b] == torch.arange(n, device=inner.device)).squeeze(1)
    if len(i) < 3:
        return None
    j = best_b[i]
    w = inner[i, j].exp().double()
    a, b = kp_a[i].double(), kp_b[j].double()
    wn = w / w.sum().clamp_min(1e-12)
    ca, cb = wn @ a, wn @ b
    H = ((b - cb) * wn[:, None]).T @ (a - ca)  # sum_k w_k (b_k - cb)(a_k - ca)^T
    U, _, Vt = torch.linalg.svd(H)
    d = torch.sign(torch.linalg.det(Vt.T @ U.T))
    D = torch.diag(torch.stack([torch.ones_like(d), torch.ones_like(d), d]))
    R = Vt.T @ D @ U.T
    return R, ca - R @ cb


def pose_loss(log_p, kp_a, kp_b, T_a_b, delta=0.1):
    """Pose error of soft_kabsch against the truth, as the mean over B's key-points of the pseudo-Huber
    distance between where the estimate and the truth put them (metres, quadratic below `delta`, linear
    above it): it rewards assignments whose pose is right, whichever near-duplicate partner they pick, and
    punishes confidence in wrong partners in proportion to how far it pulls the pose."""
    fit = soft_kabsch(log_p, kp_a, kp_b)
    if fit is None:  # no pose: nothing to learn from this pair's pose
        return log_p.sum() * 0
    R, t = fit
    T = T_a_b.to(R)
    b = kp_b.double()
    err = (b @ (R - T[:3, :3]).T + (t - T[:3, 3])).norm(dim=1)
    return ((delta * delta + err * err).sqrt() - delta).mean().to(log_p.dtype)


def mutual_matches(log_p, min_confidence):
    """Mutual argmax over the inner block, confidence exp(log P) >= min_confidence (matcher/matches.hpp).
    Returns (indices (K, 2), confidences (K,))."""
    inner = log_p[:-1, :-1]
    best_b = inner.argmax(dim=1)
    best_a = inner.argmax(dim=0)
    i = torch.arange(inner.shape[0])
    mutual = best_a[best_b] == i
    conf = inner[i, best_b].exp()
    keep = mutual & (conf >= min_confidence)
    return torch.stack([i[keep], best_b[keep]], 1), conf[keep]
