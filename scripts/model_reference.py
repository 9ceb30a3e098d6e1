"""PyTorch reference for the priboot-model crate (run in the venv of scripts/setup_torch.sh).

The PRIBOOT network built from torchvision's efficientnet_b0 (or the efficientnet-lite-pytorch
Lite0) with the authors' module names, so its state_dict keys are the ones the Rust crate uses.

  parity OUT_DIR [--backbone b0|lite0] [--seed N] [--batch N] [--size PX]
      writes config.json + model.safetensors (random weights, randomised BN statistics),
      backbone.pth (the backbone's state_dict, torch.save zip format),
      io.safetensors (inputs, eval outputs, one AdamW training step's loss and the eval
      outputs after it) and after_step.safetensors (all weights after that step).
  imagenet LITE0_PTH
      classifies scikit-image's `chelsea` with the Lite0 ImageNet weights; prints JSON with
      the PNG path and the top-5 (class, probability).
"""
import argparse
import os
import json
import sys

import torch
from torch import nn
import torch.nn.functional as F


def build_backbone(kind, dropout, sd):
    if kind == "b0":
        from torchvision.models import efficientnet_b0
        return efficientnet_b0(weights=None, dropout=dropout, stochastic_depth_prob=sd)
    from efficientnet_lite_pytorch import EfficientNet
    return EfficientNet.from_name("efficientnet-lite0", dropout_rate=dropout, drop_connect_rate=sd)


class ImageEncoder(nn.Module):
    def __init__(self, backbone, feat):
        super().__init__()
        self.encoder = backbone
        self.linear = nn.Sequential(nn.Linear(1000, feat), nn.LayerNorm(feat), nn.Tanh())

    def forward(self, x):
        return self.linear(self.encoder(x))


class VMEncoder(nn.Module):
    def __init__(self, n, h):
        super().__init__()
        self.encoder = nn.Sequential(nn.Linear(n, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU())

    def forward(self, x):
        return self.encoder(x)


class Priboot(nn.Module):
    """Same computation as crates/model/src/net.rs (facts §4.3)."""

    def __init__(self, cfg, backbone):
        super().__init__()
        self.cfg = cfg
        feat, hid = cfg["image_features"], cfg["gru_hidden"]
        self.image_encoder = ImageEncoder(backbone, feat)
        self.vm_encoder = VMEncoder(cfg["measurements"], cfg["measurement_hidden"])
        t = cfg["trajectory_hidden"]
        self.trajectory_branch = nn.Sequential(
            nn.Linear(feat + cfg["measurement_hidden"], t), nn.ReLU(),
            nn.Linear(t, t), nn.ReLU(), nn.Linear(t, hid), nn.ReLU())
        s = cfg["speed_hidden"]
        self.speed_branch = nn.Sequential(
            nn.Linear(feat, s), nn.ReLU(), nn.Linear(s, s), nn.Dropout(cfg["speed_dropout"]),
            nn.ReLU(), nn.Linear(s, 1))
        self.decoder_traj = nn.GRUCell(4, hid)
        self.output_traj = nn.Linear(hid, 2)

    def forward(self, image, vm):
        f_img = self.image_encoder(image)
        speed = self.speed_branch(f_img)
        h = self.trajectory_branch(torch.cat([f_img, self.vm_encoder(vm)], 1))
        i = self.cfg["target_point_index"]
        tp = vm[:, i:i + 2]
        x = torch.zeros(vm.shape[0], 2, dtype=vm.dtype)
        out = []
        for _ in range(self.cfg["num_waypoints"]):
            h = self.decoder_traj(torch.cat([x, tp], 1), h)
            x = x + self.output_traj(h)
            out.append(x)
        return torch.stack(out, 1), speed


def parity(args):
    from safetensors.torch import save_file
    torch.manual_seed(args.seed)
    cfg = {
        "backbone": "efficientnet_b0" if args.backbone == "b0" else "efficientnet_lite0",
        "in_channels": 3, "crop_size": args.size, "resize_size": args.size,
        "backbone_out": 1000, "image_features": 256, "measurements": 11,
        "measurement_hidden": 32, "trajectory_hidden": 256, "gru_hidden": 128,
        "speed_hidden": 64, "num_waypoints": 4, "target_point_index": 3,
        # Randomness off so the training step is comparable draw for draw.
        "classifier_dropout": 0.0, "stochastic_depth": 0.0, "speed_dropout": 0.0,
    }
    model = Priboot(cfg, build_backbone(args.backbone, 0.0, 0.0))
    with torch.no_grad():  # non-trivial BN statistics, so eval mode differs from train mode
        for m in model.modules():
            if isinstance(m, nn.BatchNorm2d):
                m.running_mean.uniform_(-0.2, 0.2)
                m.running_var.uniform_(0.5, 1.5)
                m.weight.uniform_(0.5, 1.5)
                m.bias.uniform_(-0.2, 0.2)
    n = args.batch
    image = torch.randn(n, 3, args.size, args.size)
    vm = torch.rand(n, 11)
    vm[:, 3] = torch.rand(n) * 40.0
    vm[:, 4] = torch.randn(n) * 5.0
    target_wp = torch.cumsum(torch.rand(n, 4, 2), 1)
    target_speed = torch.rand(n, 1)

    def state():
        return {k: v.detach().clone().contiguous() for k, v in model.state_dict().items()
                if v.is_floating_point()}

    save_file(state(), f"{args.out}/model.safetensors")
    # The backbone alone as torch.save writes it (zip .pth, torchvision/lite key names).
    torch.save(model.image_encoder.encoder.state_dict(), f"{args.out}/backbone.pth")
    with open(f"{args.out}/config.json", "w") as f:
        json.dump(cfg, f, indent=2)
    model.eval()
    with torch.no_grad():
        eval_wp, eval_speed = model(image, vm)
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=0.01)
    wp, sp = model(image, vm)
    loss = F.l1_loss(wp, target_wp) + 0.05 * F.l1_loss(sp, target_speed)
    opt.zero_grad()
    loss.backward()
    opt.step()
    model.eval()
    with torch.no_grad():
        after_wp, after_speed = model(image, vm)
    save_file(state(), f"{args.out}/after_step.safetensors")
    save_file({
        "image": image, "vm": vm, "target_wp": target_wp, "target_speed": target_speed,
        "eval_wp": eval_wp, "eval_speed": eval_speed, "train_wp": wp.detach(),
        "loss": loss.detach().reshape(1), "after_wp": after_wp, "after_speed": after_speed,
        "lr": torch.tensor([args.lr]),
    }, f"{args.out}/io.safetensors")


def imagenet(args):
    import skimage
    from efficientnet_lite_pytorch import EfficientNet
    from torchvision.transforms import InterpolationMode
    from torchvision.transforms._presets import ImageClassification
    png = os.path.join(os.path.dirname(skimage.data.__file__), "chelsea.png")
    img = torch.from_numpy(skimage.io.imread(png)).permute(2, 0, 1).float().div(255.0)
    # The torchvision preset, on a float tensor: exactly what the Rust side computes.
    x = ImageClassification(crop_size=224, resize_size=256,
                            interpolation=InterpolationMode.BICUBIC)(img).unsqueeze(0)
    model = EfficientNet.from_name("efficientnet-lite0")
    model.load_state_dict(torch.load(args.weights, map_location="cpu"))
    model.eval()
    with torch.no_grad():
        p = model(x).softmax(1)[0]
    top = p.topk(5)
    print(json.dumps({"png": png, "top5": [[int(i), float(v)] for v, i in zip(top.values, top.indices)]}))


def main():
    torch.set_num_threads(int(os.environ.get("PRIBOOT_TORCH_THREADS", "2")))
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("parity")
    p.add_argument("out")
    p.add_argument("--backbone", choices=["b0", "lite0"], default="b0")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batch", type=int, default=2)
    p.add_argument("--size", type=int, default=224)
    p.add_argument("--lr", type=float, default=1e-4)
    q = sub.add_parser("imagenet")
    q.add_argument("weights")
    args = ap.parse_args()
    parity(args) if args.cmd == "parity" else imagenet(args)


if __name__ == "__main__":
    sys.exit(main())
