#!/usr/bin/python3
"""Writes two tiny segmentation networks in ONNX for the tests of the
`onnx` ground segmentation backend (src/popslam/segment/onnx_segmenter.h).

  tiny_seg2.onnx: 1x3xHxW -> 1x2xHxW class scores, a fixed 1x1 convolution:
                  class 0 = 4*(R - B), class 1 = 4*(B - R) on the (normalised)
                  RGB input, so "ground" (class 1) is where blue exceeds red.
  tiny_seg1.onnx: 1x3xHxW -> 1x1xHxW ground logit 4*(B - R), then an average
                  pool 2x2 stride 2 (output at half resolution, to exercise
                  resizing back to the image).

Deterministic (fixed weights). Usage: make_tiny_onnx.py OUTPUT_DIR
Needs Debian's python3-onnx (and numpy).
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def model(name, out_channels, pool):
    # Input channel order RGB (the backend's swap_rb = true).
    if out_channels == 2:
        w = np.array([[4.0, 0.0, -4.0], [-4.0, 0.0, 4.0]], dtype=np.float32)
    else:
        w = np.array([[-4.0, 0.0, 4.0]], dtype=np.float32)
    w = w.reshape(out_channels, 3, 1, 1)
    b = np.zeros(out_channels, dtype=np.float32)
    nodes = [helper.make_node("Conv", ["input", "w", "b"], ["conv"], kernel_shape=[1, 1])]
    last = "conv"
    if pool:
        nodes.append(helper.make_node("AveragePool", ["conv"], ["pool"], kernel_shape=[2, 2], strides=[2, 2]))
        last = "pool"
    nodes.append(helper.make_node("Identity", [last], ["output"]))
    h, wd = 64, 80
    oh, ow = (h // 2, wd // 2) if pool else (h, wd)
    graph = helper.make_graph(
        nodes,
        name,
        [helper.make_tensor_value_info("input", TensorProto.FLOAT, [1, 3, h, wd])],
        [helper.make_tensor_value_info("output", TensorProto.FLOAT, [1, out_channels, oh, ow])],
        initializer=[numpy_helper.from_array(w, "w"), numpy_helper.from_array(b, "b")],
    )
    m = helper.make_model(graph, producer_name="popslam-make_tiny_onnx", opset_imports=[helper.make_opsetid("", 11)])
    m.ir_version = 7  # readable by OpenCV 4.6's ONNX importer
    onnx.checker.check_model(m)
    return m


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_tiny_onnx.py OUTPUT_DIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    onnx.save(model("tiny_seg2", 2, False), os.path.join(out, "tiny_seg2.onnx"))
    onnx.save(model("tiny_seg1", 1, True), os.path.join(out, "tiny_seg1.onnx"))


if __name__ == "__main__":
    main()
