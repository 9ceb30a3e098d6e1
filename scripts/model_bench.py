"""PyTorch eager side of scripts/bench_model.sh: the same PRIBOOT network (B0, 224 px),
shapes, thread count and timing rule (median after one warm-up) as
crates/model/benches/speed.rs."""
import os
import sys
import time

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model_reference import Priboot, build_backbone  # noqa: E402

CFG = {"image_features": 256, "measurements": 11, "measurement_hidden": 32,
       "trajectory_hidden": 256, "gru_hidden": 128, "speed_hidden": 64, "num_waypoints": 4,
       "target_point_index": 3, "speed_dropout": 0.5}


def median_ms(n, f):
    f()
    ts = []
    for _ in range(n):
        s = time.perf_counter()
        f()
        ts.append((time.perf_counter() - s) * 1e3)
    return sorted(ts)[len(ts) // 2]


def main():
    torch.set_num_threads(int(os.environ.get("PRIBOOT_TORCH_THREADS", "2")))
    torch.manual_seed(0)
    model = Priboot(CFG, build_backbone("b0", 0.2, 0.2))
    model.eval()
    for b, n in [(1, 10), (32, 3)]:
        image, vm = torch.randn(b, 3, 224, 224), torch.rand(b, 11)

        def fwd():
            with torch.no_grad():
                model(image, vm)
        ms = median_ms(n, fwd)
        print(f"torch  forward b={b:<2}   {ms:9.1f} ms  ({ms / b:.1f} ms/sample)")
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4, weight_decay=0.01)
    image, vm = torch.randn(16, 3, 224, 224), torch.rand(16, 11)
    wp_t, sp_t = torch.rand(16, 4, 2), torch.rand(16, 1)

    def step():
        wp, sp = model(image, vm)
        loss = F.l1_loss(wp, wp_t) + 0.05 * F.l1_loss(sp, sp_t)
        opt.zero_grad()
        loss.backward()
        opt.step()
    ms = median_ms(3, step)
    print(f"torch  train  b=16   {ms:9.1f} ms  ({ms / 16:.1f} ms/sample)")


if __name__ == "__main__":
    main()
