"""The project's floor / wall / ceiling network (models/README.md).

A small encoder-decoder at 160x120: a strided stem and 3x3 convolution
blocks down to 1/8 resolution, dilated blocks there for context (a receptive
field of most of the image: whether a plane is floor or wall depends on where
it meets the others), and a decoder that adds back the 1/4 and 1/2 features
for sharp boundaries. Plain 3x3 convolutions rather than depthwise-separable
ones: as fast in OpenCV dnn at this size (7 ms each measured) and 2.5x
faster to train on the CPU. Only operators that OpenCV 4.6's ONNX
importer takes at opset 11: Conv (with dilation), BatchNorm (folded at
export), ReLU, Add, Concat, Resize (bilinear, scale 2).
"""
import torch
import torch.nn as nn
import torch.nn.functional as F

CLASSES = ("other", "floor", "wall", "ceiling")
INPUT_W, INPUT_H = 160, 120


def conv_bn(cin, cout, k=3, s=1, d=1, groups=1):
    return nn.Sequential(
        nn.Conv2d(cin, cout, k, s, padding=d * (k // 2), dilation=d, groups=groups, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class Block(nn.Module):
    """3x3 convolution (optionally strided or dilated), with a residual
    connection when the shape is kept."""

    def __init__(self, cin, cout, s=1, d=1):
        super().__init__()
        self.conv = conv_bn(cin, cout, 3, s, d)
        self.residual = s == 1 and cin == cout

    def forward(self, x):
        y = self.conv(x)
        return x + y if self.residual else y


class SegNetFWC(nn.Module):
    def __init__(self, width=0.5):
        super().__init__()
        c = [max(8, int(round(w * width))) for w in (16, 32, 64, 96)]
        self.stem = conv_bn(3, c[0], 3, 2)  # 1/2
        self.enc1 = nn.Sequential(Block(c[0], c[1], 2), Block(c[1], c[1]))  # 1/4
        self.enc2 = nn.Sequential(Block(c[1], c[2], 2), Block(c[2], c[2]))  # 1/8
        self.context = nn.Sequential(
            Block(c[2], c[3]), Block(c[3], c[3], d=2), Block(c[3], c[3], d=4), Block(c[3], c[3], d=8)
        )
        self.dec1 = conv_bn(c[3] + c[1], c[2], 1)
        self.dec1b = Block(c[2], c[2])
        self.dec2 = conv_bn(c[2] + c[0], c[1], 1)
        self.dec2b = Block(c[1], c[1])
        self.head = nn.Conv2d(c[1], len(CLASSES), 1)

    @staticmethod
    def up(x):
        return F.interpolate(x, scale_factor=2.0, mode="bilinear", align_corners=False)

    def forward(self, x):
        s2 = self.stem(x)
        s4 = self.enc1(s2)
        s8 = self.context(self.enc2(s4))
        y = self.dec1b(self.dec1(torch.cat([self.up(s8), s4], 1)))
        y = self.dec2b(self.dec2(torch.cat([self.up(y), s2], 1)))
        return self.up(self.head(y))


def parameter_count(model):
    return sum(p.numel() for p in model.parameters())
