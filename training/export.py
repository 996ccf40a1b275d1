"""ONNX export that OpenCV 4.6's dnn module loads, and the check that it does.

torch 1.13 exports weights shared by several BatchNorm-folded convolutions
as Identity nodes on an initializer; OpenCV 4.6 refuses Identity nodes
without a computed input. Each such node is replaced by a copy of the
initializer under the node's output name.
"""
import cv2
import numpy as np
import onnx
import torch
from onnx import numpy_helper


def _inline_identities(model):
    graph = model.graph
    inits = {i.name: i for i in graph.initializer}
    keep = []
    for node in graph.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            t = numpy_helper.to_array(inits[node.input[0]])
            graph.initializer.append(numpy_helper.from_array(t, node.output[0]))
        else:
            keep.append(node)
    del graph.node[:]
    graph.node.extend(keep)
    return model


def export_onnx(model, path, width, height, opset=11):
    model = model.eval()
    x = torch.zeros(1, 3, height, width)
    torch.onnx.export(model, x, path, opset_version=opset, input_names=["image"], output_names=["logits"],
                      do_constant_folding=True)
    m = _inline_identities(onnx.load(path))
    onnx.checker.check_model(m)
    onnx.save(m, path)


def check_opencv_matches(model, path, width, height, seed=0, images=4):
    """Max |torch - OpenCV dnn| over random inputs; raises when OpenCV cannot
    load the file."""
    net = cv2.dnn.readNetFromONNX(path)
    g = torch.Generator().manual_seed(seed)
    worst = 0.0
    model = model.eval()
    with torch.no_grad():
        for _ in range(images):
            x = torch.rand(1, 3, height, width, generator=g) * 2 - 1
            net.setInput(x.numpy())
            out = net.forward()
            ref = model(x).numpy()
            if out.shape != ref.shape:
                raise RuntimeError(f"{path}: OpenCV output {out.shape} != torch {ref.shape}")
            worst = max(worst, float(np.abs(out - ref).max()))
    return worst
