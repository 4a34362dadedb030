#!/usr/bin/env bash
# The GPU recipe: simulate many held-out-by-world training worlds, train StickyPillars on one GPU with
# pairs drawn by displacement, validate by displacement bin, export. Run it whenever a GPU machine is at
# hand; nothing else depends on it (training/train.py runs the same recipe on a CPU, slower).
#   bash scripts/train_gpu.sh [OUT]        (env: SP_BUILD_DIR=build, SP_WORLDS=build/worlds,
#                                            SP_TRAIN_HOURS=0.15, SP_BATCH=16, SP_LOADER_WORKERS=nproc-2)
# Training stops after SP_TRAIN_HOURS (0.15 h = 9 minutes; the worlds and the build come before it);
# OUT/latest.safetensors is the result (copy it to models/stickypillars.safetensors to ship it), and
# OUT/log.jsonl holds the loss, pairs/s and every validation by displacement bin.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build/training_gpu}
BUILD_DIR=${SP_BUILD_DIR:-build}
WORLDS=${SP_WORLDS:-build/worlds}
HOURS=${SP_TRAIN_HOURS:-0.15}
BATCH=${SP_BATCH:-16}
WORKERS=${SP_LOADER_WORKERS:-$(( $(nproc) > 3 ? $(nproc) - 2 : 1 ))}
start=$(date +%s)
bash scripts/setup.sh --with-python
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target _spcore sp_simulate
/usr/bin/python3 -c "import torch; assert torch.cuda.is_available(), 'no GPU visible to PyTorch'; print('GPU:', torch.cuda.get_device_name(0))"
echo "== build: $(( $(date +%s) - start )) s"
# 24 training + 6 validation worlds of 200 frames (~11 GB), half along real KITTI trajectories when
# ../shared/kitti/poses is there; resumable.
/usr/bin/python3 training/make_worlds.py --root "$WORLDS" --worlds 24 --val-worlds 6 --frames 200 --build "$BUILD_DIR"
echo "== worlds: $(( $(date +%s) - start )) s"
/usr/bin/python3 training/train.py --root "$WORLDS" --train 100-123 --val 500-505 --out "$OUT" \
  --pointnet-pillars --message-mlp --pairing displacement --max-displacement 15 --batch "$BATCH" \
  --loader-workers "$WORKERS" --threads 2 --hours "$HOURS" --val-every 180 --val-pairs 48 --resume
echo "== trained: $(( $(date +%s) - start )) s; weights: $OUT/latest.safetensors, log: $OUT/log.jsonl"
