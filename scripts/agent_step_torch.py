"""PyTorch side of the agent step benchmark (docs/benchmarks.md, "Agent step"): the full
PRIBOOT network (scripts/model_reference.py) with the lite0 and b0 backbones, forward at
batch 1, 224 px, on PRIBOOT_TORCH_THREADS (default 2) threads, in the variants the Rust
example `agent_step` times:
  eager       eval mode under no_grad (the usual PyTorch inference)
  folded      torch.jit.freeze of the traced eval model (folds BatchNorm into the
              convolutions), under inference_mode
  folded+cl   the same, traced and run channels-last
Calls are interleaved (one of each per round) so machine load hits all alike. Prints p50 /
p90 wall and p50 process CPU time (all threads) over N rounds after 5 warm-up rounds.

Usage: python scripts/agent_step_torch.py [N] [lite0] [b0]"""
import os
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model_bench import CFG  # noqa: E402
from model_reference import Priboot, build_backbone  # noqa: E402


def q(v, p):
    v = sorted(v)
    return v[int(round((len(v) - 1) * p))]


def variants(kind, image, vm):
    torch.manual_seed(0)
    net = Priboot(CFG, build_backbone(kind, 0.2, 0.2)).eval()
    with torch.no_grad():
        ref = net(image, vm)[0]
        frozen = torch.jit.freeze(torch.jit.trace(net, (image, vm)).eval())
        net_cl = Priboot(CFG, build_backbone(kind, 0.2, 0.2)).eval()
        net_cl.load_state_dict(net.state_dict())
        net_cl = net_cl.to(memory_format=torch.channels_last)
        image_cl = image.contiguous(memory_format=torch.channels_last)
        frozen_cl = torch.jit.freeze(torch.jit.trace(net_cl, (image_cl, vm)).eval())

    def eager():
        with torch.no_grad():
            return net(image, vm)[0]

    def folded():
        with torch.inference_mode():
            return frozen(image, vm)[0]

    def folded_cl():
        with torch.inference_mode():
            return frozen_cl(image_cl, vm)[0]

    return ref, [("eager (no_grad)", eager), ("folded", folded), ("folded+cl", folded_cl)]


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    kinds = sys.argv[2:] or ["lite0", "b0"]
    threads = int(os.environ.get("PRIBOOT_TORCH_THREADS", "2"))
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    image, vm = torch.randn(1, 3, 224, 224), torch.rand(1, 11)
    for kind in kinds:
        ref, vs = variants(kind, image, vm)
        wall = [[] for _ in vs]
        cpu = [[] for _ in vs]
        diff = [0.0 for _ in vs]
        for r in range(n + 5):
            for k, (_, f) in enumerate(vs):
                s, sc = time.perf_counter(), time.process_time()
                out = f()
                w, c = (time.perf_counter() - s) * 1e3, (time.process_time() - sc) * 1e3
                diff[k] = max(diff[k], (out - ref).abs().max().item())
                if r >= 5:
                    wall[k].append(w)
                    cpu[k].append(c)
        print(f"torch PRIBOOT network {kind}, batch 1, {threads} threads, {n} interleaved calls"
              f" (load average {os.getloadavg()[0]:.1f}):")
        for k, (name, _) in enumerate(vs):
            print(f"  {name:<22} wall p50 {q(wall[k], 0.5):7.2f}  p90 {q(wall[k], 0.9):7.2f}"
                  f"  CPU p50 {q(cpu[k], 0.5):7.2f} ms   max |dwaypoint| vs eager {diff[k]:.1e} m",
                  flush=True)


if __name__ == "__main__":
    main()
