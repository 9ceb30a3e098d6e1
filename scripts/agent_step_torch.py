"""PyTorch side of the agent step benchmark (docs/benchmarks.md, "Agent step"): the full
PRIBOOT network (scripts/model_reference.py) with the b0 and lite0 backbones, and the bare
torchvision efficientnet_b0, forward at batch 1, 224 px, eval mode without autograd, on
PRIBOOT_TORCH_THREADS (default 2) threads. Prints p50 / p90 over N calls after a warm-up."""
import os
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model_bench import CFG  # noqa: E402
from model_reference import Priboot, build_backbone  # noqa: E402


def stats(f, n, warmup=5):
    for _ in range(warmup):
        f()
    ts = []
    for _ in range(n):
        s = time.perf_counter()
        f()
        ts.append((time.perf_counter() - s) * 1e3)
    ts.sort()
    return ts[len(ts) // 2], ts[int(round((len(ts) - 1) * 0.9))]


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    torch.set_num_threads(int(os.environ.get("PRIBOOT_TORCH_THREADS", "2")))
    torch.manual_seed(0)
    image, vm = torch.randn(1, 3, 224, 224), torch.rand(1, 11)
    nets = [("bare torchvision efficientnet_b0", build_backbone("b0", 0.2, 0.2), False)]
    for kind in ["b0", "lite0"]:
        nets.append((f"PRIBOOT network {kind}", Priboot(CFG, build_backbone(kind, 0.2, 0.2)), True))
    for name, net, full in nets:
        net.eval()

        def fwd():
            with torch.no_grad():
                net(image, vm) if full else net(image)
        p50, p90 = stats(fwd, n)
        print(f"torch {name:<34} b=1 p50 {p50:7.2f} ms  p90 {p90:7.2f} ms  ({n} calls)")


if __name__ == "__main__":
    main()
